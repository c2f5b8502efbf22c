gyrocal-sim(1)

# NAME

gyrocal-sim - the simulated gyrocal station, behind real device protocols

# SYNOPSIS

*gyrocal-sim* *--config* _FILE_ [*--speed* _N_ | *--realtime*] [*--decoupled*] [*--record* _DIR_]

*gyrocal-sim* *--replay* _DIR_

*gyrocal-sim* *--help*

# DESCRIPTION

*gyrocal-sim* simulates a calibration station: a turntable, a gyro and a laboratory with the
errors the calibration specification measures (scale factor error and nonlinearity, bias and
its instability, angle random walk, tilt, positioning error, wobble, the laboratory's
temperature and humidity), behind the same wire protocols as real devices: Modbus TCP and
RTU, an ASCII line protocol, CAN frames and a framed serial protocol. *gyrocal*(1) and
*gyrocald*(8) talk to it with the ordinary drivers (*modbus-turntable*, *serial-turntable*,
*socketcan-gyro*, *serial-gyro*, *modbus-env*, *can-sync-trigger*, *host-trigger*).

It reads the *sim:* section of a station file (*gyrocal-station*(5)), starts every server the
section enables (Modbus TCP on 127.0.0.1 only, the serial links on ptys, CAN on a unix socket,
a socket pair or a SocketCAN interface), prints one JSON line with the endpoints, and serves
until SIGINT or SIGTERM. A station file with a *sim:* section run in-process by
*gyrocal run* uses the in-process *sim-\** devices instead, on a virtual clock; *gyrocal-sim*
is for exercising the real protocol drivers.

The endpoints line, for example:

```
{"modbus_tcp":"127.0.0.1:34803","modbus_rtu":"/dev/pts/0",
 "line":"/dev/pts/2","serial_gyro":"/dev/pts/3",
 "env_rtu":"/dev/pts/1","can":"/tmp/gyrocal-sim-nKfimk/can0.sock",
 "can_carrier":"unix","turntable_unit_id":1,"env_unit_id":2,
 "speed":1.0,"seed":20261213,"coupled_trigger":true,"pid":14197}
```

# OPTIONS

*--config* _FILE_
	The station file whose *sim:* section configures the simulator. Protocol files default
	to _protocols/\*.yaml_ beside it.

*--speed* _N_
	Station time runs N times faster than wall time (N > 0), for a separate simulator
	serving a daemon in near real time.

*--realtime*
	Station time is wall time (the default).

*--decoupled*
	*sim.coupled_trigger: false* whatever the file says: the table latches its position only
	when told (Modbus command 9, line *TRG*) and the gyro only on its own trigger, as separate
	real controllers do.

*--record* _DIR_
	Serve as usual and capture the wire: a tap in front of each recorded server writes what
	it forwards to _DIR/<link>.capture_, renamed into place on SIGINT or SIGTERM. Recorded:
	the Modbus TCP turntable (_modbus_tcp.capture_) and the CAN unix carrier
	(_can.capture_); the pty links are served but not recorded, and *gyrocal-sim* says so.

*--replay* _DIR_
	Serve every _DIR/\*.capture_ back on the endpoint it was recorded on, and print the same
	endpoints line. Takes no *--config*, *--record* or *--speed*.

*--help*, *-h*
	Prints the usage and exits 0.

# FAULT INJECTION

Faults present from the start are keys of *sim.faults* (*gyrocal-station*(5)): per link
(*modbus_tcp*, *modbus_rtu*, *line*, *can*, *serial_gyro*, *env_rtu*) *drop_replies*,
*delay_ms*, *corrupt_replies*, *exception_replies*, *garbage_replies*, *close_next*,
*silent*, *lose_frames*, *error_frames*; and *counter_before_wrap*, *temperature_excursion*,
*humidity_excursion*, *gyro_status* and *estop_pressed*, some scheduled in station time.

# EXIT STATUS

*0*
	Stopped by SIGINT or SIGTERM.

*2*
	Bad usage, or a bad configuration (reported at _file:line:column_).

*1*
	Any other failure, e.g. a server that cannot be started.

# EXAMPLES

Serve the installed simulated station over its protocols, and read the turntable's status
and fault code with an independent Modbus client:

```
gyrocal-sim --config /etc/gyrocal/stations/sim.yaml
mbpoll -m tcp -a 1 -0 -r 0 -c 2 -t 4 -1 -p PORT 127.0.0.1
```

Record a session's wire traffic, then serve it back:

```
gyrocal-sim --config sim.yaml --speed 10 --record /tmp/cap
gyrocal-sim --replay /tmp/cap
```

# SEE ALSO

*gyrocal*(1), *gyrocald*(8), *gyrocal-station*(5), *mbpoll*(1)
