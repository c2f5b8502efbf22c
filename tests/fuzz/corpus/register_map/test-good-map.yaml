name: gyrocal-sim turntable
description: a test map
registers:
  - { name: status, address: 0, type: uint16, access: ro, description: "bit 0 ready" }
  - name: position_deg
    address: 2
    type: float64
    order: little
    scale: 1.0
    unit: deg
  - { name: target_deg, address: 0x10, type: int32, scale: 0.001, access: rw, unit: deg }
  - { name: rate_deg_s, address: 6, type: float32 }

