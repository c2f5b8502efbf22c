gyrocal-protocol(5)

# NAME

gyrocal-protocol - protocol files: an ASCII turntable controller described in YAML

# SYNOPSIS

_/usr/share/gyrocal/config/protocols/\*.yaml_, or any file a station's *stream-turntable* driver
names with *protocol:* (*gyrocal-station*(5))

# DESCRIPTION

A protocol file says how one ASCII controller is spoken to: for each operation of the
turntable, the command sent (a template with formatted arguments), the reply expected (a
pattern with typed fields), the terminators, the checksum, the timeout and whether the request
may be sent again after a lost reply; how the motion state is read; the error query and its
codes; an init sequence. The *stream-turntable* driver serves every controller so described,
over a serial line (*device:*) or TCP (*tcp: HOST:PORT*). The model is EPICS StreamDevice.

The file is parsed once, when the station is loaded; every problem is reported at
_file:line:column_ with the key it concerns, and unknown keys are errors. *gyrocal probe*
(*gyrocal*(1)) runs each operation of a file once against the controller and prints every
exchange.

Shipped files: _line-turntable.yaml_ (gyrocal's own line protocol), _pi-gcs2.yaml_ (PI GCS 2.0,
one rotation axis, TCP or serial) and _newport-smc100.yaml_ (Newport SMC100, serial). Each
cites the documentation it was written from.

# KEYS

*name*
	The protocol's name (required).

*description*, *references*
	Free text, and a list of the documentation the file was written from.

*terminator: {out, in}*
	Bytes ending a command (default "\\r\\n") and a reply line (default "\\n"), 1 to 4 bytes
	each, YAML escapes allowed. An *in* of "\\n" also ends a line ended by CR LF.

*checksum: {type: none|sum|xor|crc16, format}*
	A checksum over the command's text, written after it with *format*, a printf conversion
	of fixed width (default "\*%02X", "\*%04X" for crc16), and checked on every reply
	line. *sum* is the byte sum modulo 256, *xor* the XOR of the bytes, *crc16*
	CRC-16/MODBUS (polynomial 0x8005 reflected, initial 0xFFFF, check value 0x4B37). A
	reply with a bad checksum is a damaged reply (retried); a line not shaped like a
	checksummed one is noise.

*timeout_ms*, *retries*
	The reply timeout (500) and further attempts after a timeout or a damaged reply (2); a
	station's *timeout_ms* and *retries* override them.

*error_reply*
	A reply pattern any request may get instead of its reply, with a field *error* (the
	code) and optionally *text*: "ERR {error:d} {text:rest}".

*error_query*
	A step (below) whose reply has a field *error*: the controller's last error (PI's
	*ERR?*, Newport's *TE*). Asked after each step with *check_error*, and read wherever
	an operation's reply has a field *error*.

*no_error*
	The code that means no error (0; Newport's "@").

*errors*
	The codes, each *{errc, text}*: *errc* the gyrocal error it is (*timeout*, *io*,
	*protocol*, *invalid_state*, *not_supported*, *fault*, *invalid_argument*), *text* the
	controller's words from its manual, quoted in every error.

*default_errc*
	The error an unlisted code is (protocol).

*status_bits*
	Bit masks of a field *status* by flag: *ready*, *moving*, *in_position*, *fault*,
	*estop*, *remote*, *pointing_busy*.

*fault_bits*
	Bit masks of a field *faults* (a positioner error word) and their meaning: any set bit
	makes *status* and *position* fail as a fault with those words.

*states*
	Values of a field *state*, each a list of flags or *{flags, text}*. A state with the flag
	*fault* fails *status* and *position* with its text.

*init*
	Steps run when the device is activated (servo on, a reference move).

*operations*
	The operations, each a step or a list of steps (below).

# STEPS

*send*
	The command template: literal text with placeholders _{name:FORMAT}_ or
	_{name:FORMAT:UNIT}_. FORMAT is one printf conversion (%d %u %x %X %f %e %g %s with flags,
	width and precision); UNIT how the device counts what gyrocal gives in degrees (deg, mdeg,
	udeg, arcsec, rad, or device units per degree). _{{_ and _}}_ are braces. The arguments:
	*target* and *rate* (move_to), *delta* and *rate* (move_by), *rate* (spin), *pointing*
	(set_pointing), *trigger* (latch).

*reply*
	The reply pattern: literal text with fields _{name:TYPE}_ or _{name:TYPE:UNIT}_. TYPE is
	_[width]f_ (a decimal number), _[width]d_ (an integer), _[width]x_ (hex), _[width]s_ (a
	word, or exactly width characters), _c_ (one byte of any value, as its number: PI's #7
	answers 0xB1 or 0xB0) or _rest_ (the rest of the line); a blank matches one or
	more blanks; a field named _\__ is read and dropped. A field named as an argument must
	echo it, or the line is a late answer to another request. Absent: the controller answers
	nothing.

*timeout_ms*
	This step's reply timeout (the file's).

*repeatable*
	false for a request that must not be sent twice (a relative move, a trigger): after a lost
	reply it is not retried, and after a hang-up the driver reads the *target* (move_by) or
	*latched* (latch) operation back to tell whether it was executed (true).

*check_error*
	Ask the *error_query* after the step (false).

*delay_ms*
	Wait after the step, on the station clock (0).

*until*
	Poll *status* after the step until a flag is set, or *at_rest* (not moving), within the
	step's timeout: a reference move that is answered at once.

*terminator*
	This step's out-terminator, 0 to 4 bytes: PI's single-byte commands take none.

# OPERATIONS

*identify*, *status*, *position*, *move_to*, *stop*
	Required.

*move_by*, *target*, *spin*, *emergency_stop*, *zero*, *clear_fault*, *set_pointing*, *pointing*, *latch*, *latched*
	Optional; a missing one is not supported, except *emergency_stop* (then *stop* runs) and
	*zero* (then the driver keeps the table's zero itself, as an offset applied to positions
	read and targets sent).

The fields the driver reads: _position_ (degrees) from *position* and *latched*, with
_trigger_; _status_, _state_, _faults_, _error_, _fault_code_ and fields named after a flag
(non-zero sets it) from *status*; _pointing_ from *pointing*; _target_ from *target*.

# COMMISSIONING

. Write the file: start from the shipped file nearest your controller, the controller's manual
  beside it, and cite the manual's pages in the file's comments.
. Name it in the station file (*type: stream-turntable*, *protocol:*, *device:* or *tcp:*)
  with the table's own *max_rate_deg_s* and *accel_deg_s2*, then *gyrocal validate* the station.
. *gyrocal probe STATION turntable*: every operation once (identify, status, position, a small
  move and back, stop), what was sent, what came back and how it parsed; exit 0 when all
  parsed, else the first operation whose reply did not, with the bytes. *--raw* is a line
  terminal for what the manual leaves unsaid.
. *gyrocal run* with _tests/data/real-clock/short.yaml_: three readings at 30°, 60° and 90°,
  and its last line "station time …: opening the devices …, the procedure … against its plan
  of … (… x)"; the procedure should be within a few percent of its plan.
. Before a first calibration: every error code that can occur mapped in *errors:* (provoke a
  following error and read the message); a hang-up during a move resolved and flagged
  _link_reopened_; without a latch, the settle covers the controller's own settling and the
  table's stated MPE (*turntable.mpe_arcsec*, Appendix A's u(p)) covers its in-position window.

_docs/connecting.md_ says each step at length.

# LIMITS

A file within the limits of every YAML gyrocal reads (1 MiB, 64 levels, 100,000 nodes); a
template or pattern of at most 256 bytes and 16 fields; at most 8 steps an operation and 16
in *init*; a checksum *format* of at most 32 bytes; at most 256 entries in *errors*, *states*,
*status_bits* and *fault_bits*; a reply
line of at most 1024 bytes (a longer one is noise); a timeout of at most 600,000 ms.

# SEE ALSO

*gyrocal*(1) (*probe*), *gyrocal-station*(5) (*stream-turntable*), _docs/connecting.md_,
_docs/driver-checklist.md_
