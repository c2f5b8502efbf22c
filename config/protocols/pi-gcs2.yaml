# PI (Physik Instrumente) GCS 2.0 for one rotation axis, axis "1", as a protocol file for
# stream-turntable (gyrocal-protocol(5)); over TCP (a C-884 or C-863 on its Ethernet port,
# usually port 50000: `tcp: HOST:50000`) or a serial line (`device:` at the controller's baud).
#
# Written from PI's public documentation as its open-source clients carry it:
#  - PIPython (github.com/PI-PhysikInstrumente/PIPython), pipython/pidevice/gcs2/
#    gcs2commands.py: the command strings and their answers ("POS? 1" → "1=<pos>",
#    "ONT? 1" → "1=<0|1>", "ERR?" → "<code>"), and the single-character commands:
#    IsMoving sends chr(5) ("#5") and reads a hex bit mask of the moving axes (bit 0: axis 1);
#    IsControllerReady sends chr(7) ("#7") and reads one byte, 0xB1 ready or 0xB0 not;
#    StopAll sends chr(24) ("#24"), which the controller answers by setting error 10.
#  - Micro-Manager's PI_GCS and PI_GCS_2 device adapters (github.com/micro-manager/
#    micro-manager, DeviceAdapters/PI_GCS_2), whose PIControllerErrors.h lists the GCS error
#    codes and their texts, quoted below as PI words them.
# GCS answers a set command (MOV, MVR, SVO, VEL, HLT) with nothing: an error is read with
# ERR?, which also clears it; `check_error` steps ask it after the command. PIPython appends
# LF only to commands longer than one character: #5 and #24 go out as the single byte
# (`terminator: ""`). #7's answer is one byte outside ASCII (0xB1 ready, 0xB0 not), read as a
# byte field (`{status:c}`) whose bit 0 is the ready flag (status_bits); #5 gives motion. The
# servo's state needs no query of its own: a move with the servo off is refused with error 5,
# and a following error switches it off and is read as error 1024 (a fault). The file has no
# zero: GCS sets the zero by a reference move, and the table's zero is kept by the driver as
# an offset.
#
# The controller has no position latch: a reading's position is taken after the trigger, at
# rest (docs/connecting.md "Controllers without a latch").
name: pi-gcs2
description: PI GCS 2.0, one rotation axis (axis 1), LF terminated, no checksum
references:
  - PIPython, pipython/pidevice/gcs2/gcs2commands.py (IsMoving, IsControllerReady, StopAll)
  - Micro-Manager, DeviceAdapters/PI_GCS_2 (PIControllerErrors.h)
terminator:
  out: "\n"
  in: "\n"
checksum:
  type: none
timeout_ms: 500
retries: 2
error_query: {send: "ERR?", reply: "{error:d}"}
no_error: 0
errors:
  1: {errc: invalid_argument, text: Parameter syntax error}
  2: {errc: not_supported, text: Unknown command}
  3: {errc: invalid_argument, text: Command length out of limits or command buffer overrun}
  5: {errc: invalid_state, text: "Unallowable move attempted on unreferenced axis, or move attempted with servo off"}
  7: {errc: invalid_argument, text: Position out of limits}
  8: {errc: invalid_argument, text: Velocity out of limits}
  10: {errc: invalid_state, text: Controller was stopped by command}
  15: {errc: invalid_argument, text: Invalid axis identifier}
  17: {errc: invalid_argument, text: Parameter out of range}
  # The controller's code is 1024 (PI_CNTR_MOTION_ERROR); PI's DLL reports it as -1024.
  1024: {errc: fault, text: "Motion error: position error too large, servo is switched off automatically"}
  -1024: {errc: fault, text: "Motion error: position error too large, servo is switched off automatically"}
  93: {errc: invalid_state, text: This command is not allowed while the affected axis or its master is in motion}
default_errc: fault
# #7's byte: 0xB1 (1011 0001) ready, 0xB0 (1011 0000) busy, as PIPython's IsControllerReady
# compares it.
status_bits:
  ready: 0x01
operations:
  identify: {send: "*IDN?", reply: "{model:rest}"}
  # Motion from #5, on target from ONT?, the controller's readiness from #7, and the error,
  # which also turns a following error mid-move (-1024) into a fault with PI's text.
  status:
    - {send: "\x05", terminator: "", reply: "{moving:x}"}
    - {send: "ONT? 1", reply: "1={in_position:d}"}
    - {send: "\x07", terminator: "", reply: "{status:c}"}
    - {send: "ERR?", reply: "{error:d}"}
  position: {send: "POS? 1", reply: "1={position:f}"}
  # One ERR? after both: GCS keeps the last error until it is read, so a VEL refused shows
  # there too, and each move costs one round trip less.
  move_to:
    - {send: "VEL 1 {rate:%.6f}"}
    - {send: "MOV 1 {target:%.6f}", check_error: true}
  # MVR has no answer to lose; repeatable: false keeps the driver from ever sending it twice,
  # and MOV? (the commanded target) tells after a hang-up whether it was taken.
  move_by:
    - {send: "VEL 1 {rate:%.6f}"}
    - {send: "MVR 1 {delta:%.6f}", check_error: true, repeatable: false}
  target: {send: "MOV? 1", reply: "1={target:f}"}
  # HLT sets error 10 by design: read (and so cleared) at once, not reported as a fault.
  stop:
    - {send: "HLT 1"}
    - {send: "ERR?", reply: "{_:d}"}
  emergency_stop:
    - {send: "\x18", terminator: ""}
    - {send: "ERR?", reply: "{_:d}"}
  # After a motion error the servo is off: the error is read (cleared) and the servo switched on.
  clear_fault:
    - {send: "ERR?", reply: "{_:d}"}
    - {send: "SVO 1 1", check_error: true}
# Servo on, then a reference move (FRF), waited for until #5 says the axis is at rest.
init:
  - {send: "SVO 1 1", check_error: true}
  - {send: "FRF 1", check_error: true, until: at_rest, timeout_ms: 120000}
