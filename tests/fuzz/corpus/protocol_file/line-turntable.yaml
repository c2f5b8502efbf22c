# The project's own turntable line protocol (docs/protocols.md "Turntable line protocol") as a
# protocol file for stream-turntable (gyrocal-protocol(5)): what the native serial-turntable
# driver speaks, said in the file's terms. The integration tests run the native driver's cases
# and the line peer's scenarios with this file as well (tests/integration/drivers,
# tests/peers/peer_test.py).
name: line-turntable
description: gyrocal line protocol, <payload>*XX CR LF, XX the XOR of the payload (as NMEA)
references:
  - docs/protocols.md "Turntable line protocol (pty)"
terminator:
  out: "\r\n"
  in: "\n"
checksum:
  type: xor
  format: "*%02X"
timeout_ms: 500
retries: 2
# "ERR <code> <text>": 1 invalid state, 2 fault, 3 not supported, 4 unknown command, 5 bad
# request, as the native driver maps them.
error_reply: "ERR {error:d} {text:rest}"
errors:
  1: {errc: invalid_state, text: invalid state}
  2: {errc: fault, text: fault}
  3: {errc: not_supported, text: not supported}
  4: {errc: not_supported, text: unknown command}
  5: {errc: invalid_argument, text: bad request}
# The Modbus status word's bits (docs/protocols.md): POS and STA carry it in hex.
status_bits:
  ready: 0x01
  moving: 0x02
  in_position: 0x04
  fault: 0x08
  estop: 0x10
  remote: 0x20
  pointing_busy: 0x40
operations:
  identify: {send: "IDN?", reply: "IDN {model:rest}"}
  status: {send: "STA?", reply: "STA {status:x} {fault_code:d} {_:s}"}
  pointing: {send: "STA?", reply: "STA {_:x} {_:d} {pointing:s}"}
  position: {send: "POS?", reply: "POS {position:f} {rate:f} {status:x} {time:f}"}
  move_to: {send: "MOV {target:%.9f} {rate:%.6f}", reply: "OK MOV"}
  # A relative move must not run twice: after a lost reply the target query tells.
  move_by: {send: "MVR {delta:%.9f} {rate:%.6f}", reply: "OK MVR", repeatable: false}
  target: {send: "TGT?", reply: "TGT {target:f}"}
  spin: {send: "SPN {rate:%.6f}", reply: "OK SPN"}
  stop: {send: "STP", reply: "OK STP"}
  emergency_stop: {send: "EST", reply: "OK EST"}
  clear_fault: {send: "CLR", reply: "OK CLR"}
  zero: {send: "ZER", reply: "OK ZER"}
  set_pointing: {send: "PNT {pointing:%s}", reply: "OK PNT"}
  # The reply echoes the id: a late "OK TRG <older id>" is not this trigger's answer.
  latch: {send: "TRG {trigger:%u}", reply: "OK TRG {trigger:d}", repeatable: false}
  latched: {send: "LAT?", reply: "LAT {trigger:d} {position:f} {time:f}"}
