# Holding-register map of the turntable controller, as gyrocal-sim serves it and the
# modbus-turntable driver reads it. Addresses are 0-based (mbpoll -0). Multi-word values are
# big-endian words ("ABCD"): the most significant word at the lowest address.
#
# Commands: write the command block (cmd_target_deg … cmd_trigger_id) in one request with a
# new cmd_seq; the controller executes cmd_code once per new sequence number (a retried write
# with the same cmd_seq is not executed twice), then sets command_ack = cmd_seq and
# command_result.
name: gyrocal-sim turntable
registers:
  - { name: status, address: 0, type: uint16, access: ro,
      description: "bit 0 ready, 1 moving, 2 in position, 3 fault, 4 e-stop, 5 remote, 6 re-pointing" }
  - { name: fault_code, address: 1, type: uint16, access: ro,
      description: "0 none, 1 drive fault, 2 emergency stop, 3 following error (stall)" }
  - { name: position_deg, address: 2, type: float64, order: big, unit: deg, access: ro,
      description: "reported angle relative to the last zero" }
  - { name: rate_deg_s, address: 6, type: float64, order: big, unit: deg/s, access: ro }
  - { name: target_deg, address: 10, type: float64, order: big, unit: deg, access: ro,
      description: "target of the last accepted move" }
  - { name: pointing, address: 14, type: uint16, access: ro,
      description: "axis pointing: 0 up, 1 north, 2 south, 3 east, 4 west" }
  - { name: command_result, address: 15, type: int16, access: ro,
      description: "0 ok, 1 invalid state, 2 fault, 3 not supported, 4 unknown command" }
  - { name: command_ack, address: 16, type: uint16, access: ro,
      description: "cmd_seq of the last executed command" }
  - { name: latch_trigger_id, address: 17, type: uint32, order: big, access: ro }
  - { name: latch_position_deg, address: 19, type: float64, order: big, unit: deg, access: ro,
      description: "position latched at the trigger latch_trigger_id" }
  - { name: latch_time_s, address: 23, type: float64, order: big, unit: s, access: ro }
  - { name: time_s, address: 27, type: float64, order: big, unit: s, access: ro,
      description: "controller time of this position sample" }
  - { name: max_rate_deg_s, address: 31, type: float32, order: big, unit: deg/s, access: ro }
  - { name: accel_deg_s2, address: 33, type: float32, order: big, unit: deg/s2, access: ro }
  - { name: position_mdeg, address: 35, type: int32, order: big, scale: 0.001, unit: deg,
      access: ro, description: "the position again as an integer, in millidegrees" }
  - { name: cmd_target_deg, address: 100, type: float64, order: big, unit: deg, access: rw,
      description: "move_to target, or move_by increment" }
  - { name: cmd_rate_deg_s, address: 104, type: float64, order: big, unit: deg/s, access: rw }
  - { name: cmd_pointing, address: 108, type: uint16, access: rw }
  - { name: cmd_code, address: 109, type: uint16, access: rw,
      description: "1 move_to, 2 move_by, 3 spin, 4 stop, 5 e-stop, 6 clear fault, 7 zero, 8 set pointing, 9 latch position (trigger)" }
  - { name: cmd_seq, address: 110, type: uint16, access: rw }
  - { name: cmd_trigger_id, address: 111, type: uint32, order: big, access: rw }
