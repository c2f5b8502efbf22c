name: bad map
registers:
  - name: a
    address: 0
    type: int8
  - name: b
    address: -1
    type: uint16
  - name: c
    address: 1.5
    type: uint16
  - name: d
    address: 65533
    type: float64
  - name: e
    address: 3
    type: uint16
    scale: 0
  - name: f
    address: 4
    type: uint16
    order: middle
    access: wo
    colour: red
  - address: 5
    type: uint16
  - name: g
    type: uint16
  - name: h
    address: 7
  - name: i
    address: 8
    type: uint16
    scale: .inf
  - name: j
    address: 0x
    type: uint16

