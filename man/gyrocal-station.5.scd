gyrocal-station(5)

# NAME

gyrocal-station - a gyrocal station file: the turntable, the gyro, their drivers and limits

# SYNOPSIS

_/etc/gyrocal/stations/NAME.yaml_, or any file given to *gyrocal run --station*

# DESCRIPTION

A station file is a YAML mapping describing one calibration station: the turntable (the
standard), the gyro instrument under calibration, the trigger and the environment sensor,
each with the *driver:* that talks to it, and the figures the analysis takes as Type B inputs.
A file with a *sim:* section is a simulated station: its devices are simulated, on a virtual
clock (*gyrocal-sim*(1)). *gyrocald*(8) offers every _\*.yaml_ in its *stations* folder,
named by the file's stem.

The file is read once (a missing file, a directory or anything but a regular file is an error,
never an empty station; at most 1 MiB), parsed once and checked whole, with the checker behind
*gyrocal run*, *gyrocal validate* and the daemon's *start* and *--check*: the analysis keys,
the limits, and every device made through its plugin and let go unconnected, so a bad driver
parameter is refused before anything starts. An unknown or duplicate key (anywhere, *driver:*
and *sim:* included), a value that is not a number or is out of range, a section that is not a
mapping, or a YAML syntax error is reported at _file:line:column_ with the key: every problem
at once, in file order.

An absent key keeps Appendix A's figure, and the results record for each input whether it
came from the station or from Appendix A.

# KEYS

*station:*
	*name* (shown on the certificate), *id*, *location* (the place of calibration the
	certificate states): text.

*site:*
	*name*: text.

	*latitude_deg*: in [-90, 90]; enables the Earth-rate correction of 7.1, and is the
	simulator's latitude.

*turntable:*
	*mpe_arcsec*
		The table's positioning MPE, in (0, 3600]; clause 6.1 asks for 0.1 arcsec.

	*max_rate_deg_s*, *accel_deg_s2*, *pointing_time_s*
		The table's limits, for *gyrocal validate* and the dry run (*sim.turntable.\**
		wins when present); defaults 300, 120 and 20.

	*in_position_hold_ms*
		How long the table's in-position flag must hold, in every status read, before a
		reading is taken, in [0, 10000] ms; default 200. A read showing the table out of
		position starts the hold again, so a flag that bounces after a move (in position
		for 50 ms, out, settled 300 ms later) gives no reading in the bounce. A settle step
		of at least the hold spends its last part on the check.

	*motorised_pointing*
		*true* when the table points its own axis; *false* (the default) makes a
		*set_pointing* an operator prompt.

	*positive_rotation*
		*right-handed* or *left-handed*: the sense of a positive angle.

	*initial_pointing*
		*up*, *north*, *south*, *east* or *west*; default *up*.

	*manufacturer*, *model*, *serial*, *certificate*, *calibrated_by*, *due*
		The standard's identity, for the certificate: its own calibration certificate's
		number, the body that calibrated it, and the date (YYYY-MM-DD, a real day) its
		calibration is due. *gyrocal run* and *start* refuse a standard past its due date,
		naming it, unless an override reason is given (see STANDARDS).

	*driver*
		The turntable's driver (see *DRIVERS*).

*gyro:*
	*tilt_deg*
		The bound on the chuck's tilt, in [0, 90) (A.4.2).

	*drift_deg_h*
		The instrument's specified bias stability, in [0, 1000] (A.4.3).

	*counts_earth_compensated*
		*true* when the DAQ removes the Earth rate itself; 7.1 then does not.

	*counts_per_deg*
		The nominal scale factor, needed for a counter narrower than 32 bits. With it,
		a measured K further from it than *counts_per_deg_tolerance_percent* is refused:
		the analysis fails, naming the likely cause (a 16-bit counter read as a wider one,
		whose counts agree with it once the lost wraps are added; the axis sign, when K
		is its negative). Without it, a negative K is refused (the axis sign), and so is
		a count beyond what the DAQ's declared *counter_bits* can count in one move.
		A procedure with a *static_record:* step needs it too (the Allan deviation's
		angle is counts / K): gyrocald refuses to start one on a station without it.

	*counts_per_deg_tolerance_percent*
		How far K may stray from *counts_per_deg*, in (0, 100] percent (10).

	*earth_rate_compensation*
		Who sets the instrument's Earth-rate compensation: *operator* (a prompt stating
		the rate along the axis), *automatic* (the instrument tracks it) or *none*
		(flagged *earth_rate_uncompensated*).

	*mpe_e_arcsec*, *max_cv_percent*, *max_cg_percent*, *max_kl_percent*, *max_bs_deg_h*, *max_r_arcsec*
		Optional limits for a conformity statement: E within the MPE, the others at
		most these.

	*decision_rule*
		*guarded-acceptance* or *simple-acceptance*.

	*driver*
		The gyro DAQ's driver.

*trigger:*
	*driver*: the trigger's driver. Without a *trigger:* the host makes one
	(*host-trigger*).

	*manufacturer*, *model*, *serial*, *certificate*, *calibrated_by*, *due*
		The timer's identity as a standard, as the turntable's.

*environment:*
	*driver*: the temperature and humidity sensor's driver.

	*manufacturer*, *model*, *serial*, *certificate*, *calibrated_by*, *due*
		The sensor's identity as a standard, as the turntable's.

*procedure:*
	*max_read_delay_s*: in (0, 86400]; Appendix A's 0.5 min by default.

*sim:*
	Only for a simulated station; every key optional, unknown keys are errors.

	*seed*, *run_scoped*, *coupled_trigger*
		The random seed; *run_scoped: true* makes each run's readings depend only on the
		run (a resumed session reads what an uninterrupted one would);
		*coupled_trigger* (default *true*) latches gyro and table on one trigger line;
		*false* decouples them, as separate real controllers are: the table latches only
		when told (Modbus command 9, line *TRG*) and the gyro only on its own trigger, so a
		station wired wrongly fails or is flagged as it would on hardware, and the
		in-process *sim-turntable* then defaults to *latch: command*.

	*turntable*
		*max_rate_deg_s*, *accel_deg_s2*, *estop_decel_deg_s2*,
		*positioning_error_arcsec*, *rate_error*, *wobble_arcsec*,
		*in_position_window_arcsec*, *pointing_time_s*, *motorised_pointing*,
		*initial_pointing*.

	*gyro*
		*k_nominal*, *scale_factor_error_ppm*, *nonlinearity_arcsec*, *bias_deg_h*,
		*bias_instability_deg_h*, *bias_correlation_s*, *arw_deg_rt_h*, *tilt_deg*,
		*tilt_azimuth_deg*, *rate_error_ppm_per_100dps*, *counter_bits* (16 or 32),
		*counter_start*, *interpolation*, *stream_rate_hz*, *compensation: {mode:
		none|tracking|fixed, pointing, latitude_deg}*, *noise: {arw_deg_sqrt_h,
		bias_instability_deg_h, rrw_deg_h_sqrt_h, quantization_counts}*.

		*noise* (issue 27) gives the terms the Allan deviation reads (IEEE Std 952 Annex C),
		deterministic from *seed*, and replaces *arw_deg_rt_h* and the Gauss–Markov bias:
		*arw_deg_sqrt_h* white rate noise N; *bias_instability_deg_h* flicker rate noise B
		(twelve Gauss–Markov terms 4× apart in correlation time, 15.6 ms to 18.6 h, whose
		Allan floor is 0.664·B within 1 % from 0.5 s to 3000 s); *rrw_deg_h_sqrt_h* rate random walk K; *quantization_counts* a
		white angle error uniform over that many counts (Q = q/√12 counts).

	*environment*
		*temperature_c*, *temperature_drift_c_h*, *temperature_swing_c*,
		*temperature_swing_period_s*, *humidity_pct*, *humidity_drift_pct_h*.

	*servers*
		For *gyrocal-sim*(1):

		*bind* (loopback only), *turntable_unit_id*, *turntable_map*, *env_map*,
		*gyro_can_layout* (the three maps default to _protocols/\*.yaml_ beside the file),
		*modbus_tcp: {enabled, port}*, *modbus_rtu: {enabled}*, *line: {enabled}*,
		*can: {enabled, carrier, interface}*, *serial_gyro: {enabled}*,
		*env_rtu: {enabled, unit_id}*; *carrier* is socketpair, unix or socketcan.

	*faults*
		Faults present from the start, and faults in station time:

		*modbus_tcp*, *modbus_rtu*, *line*, *can*, *serial_gyro*, *env_rtu* (per link)
			*drop_replies*, *delay_ms*, *corrupt_replies*, *exception_replies*,
			*garbage_replies*, *close_next*, *silent*, *lose_frames*, *error_frames*.

		*counter_before_wrap*, *estop_pressed*,
		*temperature_excursion: {start_s, delta_c, ramp_s, hold_s}*,
		*humidity_excursion: {start_s, delta_pct, ramp_s, hold_s}*, *link_loss: [{device,
		start_s, duration_s}]*, *gyro_status: [{status: warmup|fault|lose_frame, start_s,
		duration_s}]*.

# DRIVERS

A *driver:* mapping names its *type*; the other keys are the driver's parameters (defaults in
parentheses). Paths are relative to the station file's folder. *gyrocal drivers* lists the
types the installed plugins provide, with their parameters.

*modbus-turntable* (turntable)
	Modbus TCP or RTU through a YAML register map. *transport* tcp|rtu (tcp), *host*
	(127.0.0.1), *port* (502), *device* (rtu, required), *baud* (19200), *parity* N|E|O (N),
	*data_bits* (8), *stop_bits* (1), *unit_id* (1), *register_map* (required),
	*response_timeout_ms* (500), *retries* (3), *reconnect_backoff_ms* (100),
	*reconnect_backoff_max_ms* (5000), *poll_interval_ms* (20), *command_timeout_ms*
	(1000), *latch* command|hardware|none (command when the map has the latch fields).

*serial-turntable* (turntable)
	The ASCII line protocol on a serial port. *device* (required), *baud* (115200),
	*timeout_ms* (500), *retries* (2), *poll_interval_ms* (10), *reconnect_ms* (5000),
	*max_rate_deg_s* (300), *accel_deg_s2* (0), *latch* command|hardware|none (command).

*stream-turntable* (turntable)
	Any ASCII controller a protocol file describes (*gyrocal-protocol*(5)). *protocol*
	(required, relative to the station file's folder), *device* (a serial line) or *tcp*
	(HOST:PORT), *baud* (115200), *timeout_ms* and *retries* (the protocol file's),
	*poll_interval_ms* (10), *reconnect_ms* (5000), *max_rate_deg_s* (300), *accel_deg_s2*
	(0), *latch* command|hardware|none (none).

*socketcan-gyro* (gyro)
	CAN frames on a SocketCAN interface or the unix carrier of *gyrocal-sim*. *carrier*
	socketcan|unix (socketcan), *interface* (can0), *path* (unix, required), *layout*
	(the default layout), *timeout_ms* (500), *poll_interval_ms* (10).

*serial-gyro* (gyro)
	The framed serial protocol (A5 5A, CRC-16/CCITT). *device* (required), *baud* (115200),
	*timeout_ms* (500), *retries* (2), *poll_interval_ms* (10), *reconnect_ms* (5000),
	*counter_bits* 16|32 (32).

*can-sync-trigger* (trigger)
	A SYNC frame carrying the trigger id. *carrier*, *interface*, *path*, *layout* as
	*socketcan-gyro*.

*modem-trigger* (trigger)
	A pulse on a serial port's modem line. *device* (required), *line* rts|dtr (rts),
	*pulse_ms* (1), *active_low* (false).

*host-trigger* (trigger)
	A host timer: the DAQ's software trigger and the table's latch request at each trigger.
	No parameters.

*modbus-env* (environment)
	A temperature and humidity sensor over Modbus RTU or TCP. The link keys of
	*modbus-turntable*, *transport* (rtu), and a *register_map* with *temperature_c* and
	*humidity_pct* (required).

*sim-turntable*, *sim-gyro*, *sim-trigger*, *sim-environment*
	The simulated devices, in-process, from the *sim:* section. *sim-gyro* takes
	*poll_interval_ms* (5).

*latch* says how the table's position is latched at a trigger: *command* (the host sends a
latch request under the trigger's id: Modbus command 9, line *TRG*), *hardware* (the trigger
line is wired to the controller's latch input; a Modbus controller whose latch FIFO depth
is above 0 has its latches read once a reading window, docs/protocols.md "The latch FIFO")
or *none* (the position is read right after each trigger; the reading is flagged
*table_unlatched*).

# EXAMPLES

A station of real devices (the installed _/usr/share/gyrocal/config/lab-example.yaml_ is a
documented one):

```
station: { name: bay 2 }
site: { latitude_deg: 39.98 }
turntable:
  mpe_arcsec: 0.10
  model: precision low-speed turntable
  serial: T-0001
  driver:
    type: modbus-turntable
    host: 192.0.2.10
    register_map: protocols/turntable-modbus.yaml
gyro:
  tilt_deg: 0.1
  drift_deg_h: 0.005
  driver: { type: socketcan-gyro, interface: can0,
            layout: protocols/gyro-can.yaml }
trigger:
  driver: { type: can-sync-trigger, interface: can0 }
environment:
  driver: { type: modbus-env, device: /dev/ttyUSB0, unit_id: 2,
            register_map: protocols/env-modbus.yaml }
procedure: { max_read_delay_s: 30 }
```

Check it:

```
gyrocal validate --station bay2.yaml \\
    --procedure /usr/share/gyrocal/procedures/full.yaml
```

# STANDARDS

Each standard that states any of *manufacturer*, *model*, *serial*, *certificate*,
*calibrated_by* or *due* (the turntable always) is listed on the certificate with them. One
whose *due* date lies before the calibration's date (UTC; *gyrocal run --date* sets it) stops
*gyrocal run* (exit 2) and *start* (*invalid_state*) before anything moves, with a line naming
it and the date, unless *--override* _REASON_ (the API's *override*) is given: the reason is
journalled with an *override* event and printed on page 1 of the certificate and in its DCC.
A standard due on the calibration's date is still in date.

# LABORATORY FILE

The laboratory that issues the certificates, named by *gyrocald.yaml*(5)'s *laboratory:* or
*gyrocal run --laboratory*: a YAML mapping, checked like a station file (every problem at
_file:line:column_).

*laboratory:*
	*name* (required), *address*, *accreditation* (printed beside the name),
	*traceability* (the traceability statement; absent: the station's default)
		Each text of at most 256 bytes (traceability 2,000) without control characters.

	*certificate_number*
		The numbering, text with *{year}* (of issue), *{serial}* (the journal's n-th issued
		certificate, required) or *{serial:N}* (zero-padded to N digits, 1 to 9); default
		*{serial:6}*.

	*recalibration_interval_months*
		An interval (1 to 120) agreed with the laboratory's customers (ISO/IEC 17025
		7.8.4.3), which every certificate then states (for one session: the option
		*gyrocal run --recalibration-months*); absent, no certificate recommends an
		interval.

*traceability:*
	Each standard's own traceability chain, by its role in the station file (texts of at
	most 2,000 bytes). A role without one is stated as traceable through its calibration
	certificate to the national standard of its quantity: plane angle (JJG 2057) for the
	turntable, time and frequency for the trigger timer, temperature and humidity for the
	environment sensor.

	*turntable*, *trigger*, *environment*
		The chain of the standard in that role.

*signatories:*
	A list of at most 64 *{name, function}*, none named twice: those who may issue a
	certificate with *gyrocal issue*.

```
laboratory:
  name: gyrocal demonstration laboratory
  address: 1 Example Road, Example City
  certificate_number: "GC-{year}-{serial:4}"
signatories:
  - { name: Li Wei, function: technical manager }
```

# FILES

_/etc/gyrocal/stations/_
	The daemon's stations: _sim.yaml_, the embedded simulated station, and _protocols/_
	(_turntable-modbus.yaml_, _env-modbus.yaml_, _gyro-can.yaml_: register maps and the CAN
	frame layout).

_/usr/share/gyrocal/config/_
	The same examples, _lab-example.yaml_ and _laboratory.yaml_ (a laboratory file).

# SEE ALSO

*gyrocal*(1), *gyrocal-sim*(1), *gyrocald*(8), *gyrocald.yaml*(5), *gyrocal-procedure*(5)
