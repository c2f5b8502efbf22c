# Newport SMC100CC / SMC100PP single-axis controller with a rotation stage (URS, RV), address 1,
# as a protocol file for stream-turntable (gyrocal-protocol(5)), over its RS-232 port
# (`device:`, 57600 baud, 8N1, XON/XOFF off on a USB adapter).
#
# Written from Newport's "SMC100CC & SMC100PP Single-Axis DC or Stepper Motion Controller
# User's Manual" (section 2, "Command set"; the TS command's tables of positioner errors and
# controller states): plain ASCII, "<address><command><value>", CR LF both ways, no checksum.
#   PA/PR  move absolute / relative (no answer)      TP  current position → "1TP<pos>"
#   TH     set-point (target) position → "1TH<pos>"  VA  velocity
#   TS     → "1TS<EEEE><SS>": EEEE the positioner error bits in hex, SS the state
#   TE     last command error → "1TE<letter>", "@" none  OR  home search (reference)
#   ST     stop                                      MM1 leave DISABLE for READY
# The state and error tables below are the manual's.
#
# The controller has no position latch: a reading's position is taken after the trigger, at
# rest (docs/connecting.md "Controllers without a latch").
name: newport-smc100
description: Newport SMC100, address 1, plain ASCII, CR LF, no checksum
references:
  - Newport SMC100CC & SMC100PP User's Manual, section 2 Command set (TS, TE, TP, TH, PA, PR, VA, OR, ST, MM)
terminator:
  out: "\r\n"
  in: "\r\n"
checksum:
  type: none
timeout_ms: 500
retries: 2
error_query: {send: "1TE", reply: "1TE{error:1s}"}
no_error: "@"
errors:
  A: {errc: not_supported, text: Unknown message code or floating point controller address}
  B: {errc: protocol, text: Controller address not correct}
  C: {errc: invalid_argument, text: Parameter missing or out of range}
  D: {errc: invalid_state, text: Command not allowed}
  E: {errc: invalid_state, text: Home sequence already started}
  G: {errc: invalid_argument, text: Displacement out of limits}
  H: {errc: invalid_state, text: Command not allowed in NOT REFERENCED state}
  I: {errc: invalid_state, text: Command not allowed in CONFIGURATION state}
  J: {errc: invalid_state, text: Command not allowed in DISABLE state}
  K: {errc: invalid_state, text: Command not allowed in READY state}
  L: {errc: invalid_state, text: Command not allowed in HOMING state}
  M: {errc: invalid_state, text: Command not allowed in MOVING state}
  N: {errc: fault, text: Current position out of software limit}
  S: {errc: protocol, text: Communication Time Out}
  U: {errc: fault, text: Error during EEPROM access}
  V: {errc: fault, text: Error during command execution}
  W: {errc: not_supported, text: Command not allowed for PP version}
  X: {errc: not_supported, text: Command not allowed for CC version}
fault_bits:
  0x0200: 80W output power exceeded
  0x0100: DC voltage too low
  0x0080: Wrong ESP stage
  0x0040: Homing time out
  0x0020: Following error
  0x0010: Short circuit detection
  0x0008: RMS current limit
  0x0004: Peak current limit
  0x0002: Positive end of run
  0x0001: Negative end of run
states:
  "0A": {flags: [], text: NOT REFERENCED from reset}
  "0B": {flags: [], text: NOT REFERENCED from HOMING}
  "0C": {flags: [], text: NOT REFERENCED from CONFIGURATION}
  "0D": {flags: [], text: NOT REFERENCED from DISABLE}
  "0E": {flags: [], text: NOT REFERENCED from READY}
  "0F": {flags: [], text: NOT REFERENCED from MOVING}
  "10": {flags: [], text: NOT REFERENCED ESP stage error}
  "11": {flags: [], text: NOT REFERENCED from JOGGING}
  "14": {flags: [], text: CONFIGURATION}
  "1E": {flags: [moving], text: HOMING commanded from RS-232-C}
  "1F": {flags: [moving], text: HOMING commanded by SMC-RC}
  "28": {flags: [ready, moving, remote], text: MOVING}
  "32": {flags: [ready, in_position, remote], text: READY from HOMING}
  "33": {flags: [ready, in_position, remote], text: READY from MOVING}
  "34": {flags: [ready, in_position, remote], text: READY from DISABLE}
  "35": {flags: [ready, in_position, remote], text: READY from JOGGING}
  "3C": {flags: [fault], text: DISABLE from READY}
  "3D": {flags: [fault], text: DISABLE from MOVING}
  "3E": {flags: [fault], text: DISABLE from JOGGING}
  "46": {flags: [moving], text: JOGGING from READY}
  "47": {flags: [moving], text: JOGGING from DISABLE}
operations:
  identify: {send: "1ID?", reply: "1ID{model:rest}"}
  # A following error mid-move sets bit 0x0020 and leaves the controller in DISABLE: status
  # fails with "Following error", the manual's words.
  status: {send: "1TS", reply: "1TS{faults:4x}{state:2s}"}
  position: {send: "1TP", reply: "1TP{position:f}"}
  # One TE after both: the SMC100 memorises an error until TE reads it, so a VA refused shows
  # there too, and each move costs one round trip less.
  move_to:
    - {send: "1VA{rate:%.6f}"}
    - {send: "1PA{target:%.6f}", check_error: true}
  move_by:
    - {send: "1VA{rate:%.6f}"}
    - {send: "1PR{delta:%.6f}", check_error: true, repeatable: false}
  target: {send: "1TH", reply: "1TH{target:f}"}
  stop: {send: "1ST"}
  clear_fault: {send: "1MM1", check_error: true}
# A home search (OR) to reach READY. A controller already READY refuses it and memorises
# error K: TE reads (and so clears) it, not to fail the next command's check, and the wait for
# READY ends at once. The file has no zero: the table's zero is kept by the driver as an
# offset (the SMC100 sets its zero by the home search).
init:
  - {send: "1OR"}
  - {send: "1TE", reply: "1TE{_:1s}", until: ready, timeout_ms: 120000}
