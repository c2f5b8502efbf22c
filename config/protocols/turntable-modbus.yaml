# Holding-register map of the turntable controller, as gyrocal-sim serves it and the
# modbus-turntable driver reads it. Addresses are 0-based (mbpoll -0). Multi-word values are
# big-endian words ("ABCD"): the most significant word at the lowest address.
#
# Commands: write the command block (cmd_target_deg … cmd_trigger_id) in one function-16
# request with a new cmd_seq. A write that leaves cmd_seq different from command_ack executes
# the block once, as the registers then hold it, and sets command_result and command_ack =
# cmd_seq before it is answered; one that leaves cmd_seq = command_ack (a retry) executes
# nothing. A lone write of a new cmd_seq repeats the block's last command.
# Served: function 03 inside 0..227 (gaps read 0), 06 and 16 to the rw registers only (else
# exception 02), 23 as below; other functions answer 01.
# One round trip (docs/protocols.md "One round trip"): function 23 (read/write multiple
# registers) writes the command block 100..112 and then reads 0..30 in one request; the write
# acts exactly as function 16's, before the read, so the reply carries command_ack = cmd_seq,
# command_result and, for a latch (cmd_code 9), latch_trigger_id = cmd_trigger_id with its
# latch_position_deg and latch_time_s, and status and position_deg of the same instant. A
# controller without it answers exception 01 and the driver falls back to 16 then 03 of 0..30.
# status bit 2 (in position) is 0 whenever the table is outside its in-position window, a
# bounce after a move included; the host reads only after it has held 1 for the station's
# turntable.in_position_hold_ms (default 200 ms).
# TCP answers any unit id; RTU its own only, unit 0 a broadcast (writes executed,
# unanswered). docs/protocols.md "Protocols" answers the rest.
name: gyrocal-sim turntable
registers:
  - { name: status, address: 0, type: uint16, access: ro,
      description: "bit 0 ready, 1 moving, 2 in position, 3 fault, 4 e-stop, 5 remote, 6 re-pointing; 7-15 zero" }
  - { name: fault_code, address: 1, type: uint16, access: ro,
      description: "0 none, 1 drive fault, 2 emergency stop, 3 following error (stall)" }
  - { name: position_deg, address: 2, type: float64, order: big, unit: deg, access: ro,
      description: "reported angle relative to the last zero, unwrapped (no travel limits, no modulo 360)" }
  - { name: rate_deg_s, address: 6, type: float64, order: big, unit: deg/s, access: ro }
  - { name: target_deg, address: 10, type: float64, order: big, unit: deg, access: ro,
      description: "target of the last accepted move; 0 after a zero" }
  - { name: pointing, address: 14, type: uint16, access: ro,
      description: "axis pointing: 0 up, 1 north, 2 south, 3 east, 4 west" }
  - { name: command_result, address: 15, type: int16, access: ro,
      description: "0 ok, 1 invalid state, 2 fault, 3 not supported, 4 unknown command, 5 bad request" }
  - { name: command_ack, address: 16, type: uint16, access: ro,
      description: "cmd_seq of the last executed command; 0 at power-on" }
  - { name: latch_trigger_id, address: 17, type: uint32, order: big, access: ro,
      description: "0 until the first latch" }
  - { name: latch_position_deg, address: 19, type: float64, order: big, unit: deg, access: ro,
      description: "position latched at the trigger latch_trigger_id" }
  - { name: latch_time_s, address: 23, type: float64, order: big, unit: s, access: ro }
  - { name: time_s, address: 27, type: float64, order: big, unit: s, access: ro,
      description: "controller time of this position sample: seconds since its power-on, never reset" }
  - { name: max_rate_deg_s, address: 31, type: float32, order: big, unit: deg/s, access: ro }
  - { name: accel_deg_s2, address: 33, type: float32, order: big, unit: deg/s2, access: ro }
  - { name: position_mdeg, address: 35, type: int32, order: big, scale: 0.001, unit: deg,
      access: ro, description: "position_deg in millidegrees, modulo 2^32 (wraps past +-2147483.647 deg)" }
  - { name: cmd_target_deg, address: 100, type: float64, order: big, unit: deg, access: rw,
      description: "move_to target, or move_by increment" }
  - { name: cmd_rate_deg_s, address: 104, type: float64, order: big, unit: deg/s, access: rw }
  - { name: cmd_pointing, address: 108, type: uint16, access: rw }
  - { name: cmd_code, address: 109, type: uint16, access: rw,
      description: "1 move_to, 2 move_by, 3 spin, 4 stop, 5 e-stop, 6 clear fault, 7 zero, 8 set pointing, 9 latch position (trigger)" }
  - { name: cmd_seq, address: 110, type: uint16, access: rw,
      description: "a value other than command_ack executes the block once" }
  - { name: cmd_trigger_id, address: 111, type: uint32, order: big, access: rw }
  # The latch FIFO (docs/protocols.md "The latch FIFO"): every latch (the latch input's
  # trigger, or command 9) is kept with its position, time and status; entry 0 (118-128) is
  # the newest, entry k is at 118 + 11 k, k < latch_fifo_depth (10 here: 118-227). A host
  # reads 113 .. 117 + 11 depth in one function 03 at a reading window's end.
  - { name: latch_fifo_depth, address: 113, type: uint16, access: ro,
      description: "entries the latch FIFO holds; 0 (or exception 02 at 113) without one" }
  - { name: latch_fifo_time_s, address: 114, type: float64, order: big, unit: s, access: ro,
      description: "time_s at this read, the clock of the entries' latch_fifo_latch_time_s" }
  - { name: latch_fifo_trigger_id, address: 118, type: uint32, order: big, access: ro,
      description: "entry 0 (the newest latch): its trigger id; 0 while the entry is empty" }
  - { name: latch_fifo_position_deg, address: 120, type: float64, order: big, unit: deg,
      access: ro, description: "entry 0: the position latched at that trigger" }
  - { name: latch_fifo_latch_time_s, address: 124, type: float64, order: big, unit: s,
      access: ro, description: "entry 0: time_s of that latch" }
  - { name: latch_fifo_status, address: 128, type: uint16, access: ro,
      description: "entry 0: the status word at that latch (bit 2 in position, 3 fault, 4 e-stop)" }
