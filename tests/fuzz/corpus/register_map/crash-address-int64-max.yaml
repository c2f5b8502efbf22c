name: m
registers:
  - { name: a, address: 0x7FFFFFFFFFFFFFFF, type: float64 }
