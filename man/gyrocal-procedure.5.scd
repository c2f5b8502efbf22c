gyrocal-procedure(5)

# NAME

gyrocal-procedure - the gyrocal procedure language: calibration steps as YAML

# SYNOPSIS

_/usr/share/gyrocal/procedures/\*.yaml_, or any file given to *gyrocal run --procedure*

# DESCRIPTION

A procedure file is a YAML mapping that describes a calibration as steps: moves of the
turntable, zeroing, settling, readings, loops and includes. *gyrocal validate*, *gyrocal run*
and *gyrocald*(8)'s *start* compile it against a station's limits (*gyrocal-station*(5)) into
a plan of runs and operations; every error is reported at _file:line:column_ with its field,
before anything moves.

The clause 7 procedures are installed in _/usr/share/gyrocal/procedures_:
_k-scale-factor.yaml_ (7.1, 7.2), _zero-stability.yaml_ (7.3), _position-deviation.yaml_
(7.4), _repeatability.yaml_ (7.5), _rate-consistency.yaml_ (7.6),
_pointing-consistency.yaml_ (7.7) and _full.yaml_, the whole campaign. On the simulated
station they take 417 s, 7801 s, 830 s, 8302 s, 9053 s, 2531 s and 26444 s (7.3 h) of station
time.

# KEYS

*procedure*
	The procedure's name.

*spec_clause*
	The specification clause, e.g. "7.4"; it begins every run's key.

*title*
	Text.

*requires*
	*axis* (the pointing the procedure needs) and *motorised_pointing* (true when it needs a
	table that points its own axis).

*parameters*
	Values with units, which the steps use as *$name*. A unit alone (e.g. *rate: deg/s*)
	declares a parameter the including file must give.

*steps*
	The sequence of steps below.

*analysis*
	*items*: the items a session analyses, among *K*, *Kl*, *Bs*, *E*, *R*, *Cv*, *Cg* (without
	it every reading is analysed).

	*consistency*: *from-reference* or *range*, the formula of Cv and Cg.

# STEPS

Each step is a mapping with one key.

*move_to: {angle, rate, max_time?}*, *move_by: {angle, rate, max_time?}*
	A trapezoidal move to an angle or by one; *rate: max* is the table's maximum.
	*max_time* is the specification's rotation-time bound, checked against the station now
	and by the runner later.

*zero: [turntable, gyro]*
	Zero both readings at one instant.

*settle:* _T_, *dwell:* _T_
	Wait in position; rest.

*sample: {item, point?, average?, max_delay?}*
	One reading for item *K*, *Bs* or *E*, at *point*, averaged over *average* (one trigger
	per 0.1 s). *max_delay* bounds the time from the run's zero to the reading (Appendix A):
	a warning when predicted late, a flag when late.

*static_record: {duration, rate_hz}*
	The gyro's counts streamed at rest at *rate_hz* (a whole rate, the DAQ's stream) for
	*duration*, inside a run after its zero, for the Allan-deviation analysis (issue 27; a
	supplementary item, outside the specification). Journalled in chained chunks of 1000
	samples as they come, so a crash loses at most the last chunk. A resumed record is a new
	segment that records what is left of *duration*; *static.csv* (*t_s,gyro_counts*) holds
	the longest segment, since a constant interval cannot span the gap.

*run: [...]*
	The checkpoint unit: every reading belongs to one run, and a resumed session redoes an
	interrupted run whole.

*repeat: {count, var?, run|steps, reuse?}*, *for_each: {var, values, run|steps, reuse?}*
	Loops. *run:* makes each iteration a run, *steps:* does not. *reuse: true* skips an
	iteration whose runs (by key) are already in the plan.

*include:* _FILE_, *include: {file, parameters}*
	Another procedure, relative to this file, with parameters.

*set_pointing:* *up*|*north*|*south*|*east*|*west*
	Point the axis; an operator prompt when the table is not motorised.

*prompt:* _TEXT_
	Wait for the operator's confirmation. While it waits the session's state is *waiting*
	(in *status*, *list*, the HTTP API, the metrics and the console).

*check_environment: {temperature, temperature_drift, humidity}*
	The clause 6.2 conditions, e.g. *temperature: "20 ± 1 degC"*, *temperature_drift: 1
	degC/h*, *humidity: 30 % .. 75 %*.

*earth_rate_compensation: {}*
	Clause 7: the instrument's Earth-rate compensation for the pointing in effect, between
	runs, by the station's *gyro.earth_rate_compensation*: the operator sets it (*operator*:
	a prompt stating the Earth rate along the axis at the site), the instrument tracks it
	itself (*automatic*, recorded), or there is none (*none*, flagged
	*earth_rate_uncompensated*). Skipped when the last one was for the same pointing.
	Recorded in the results' *records* and on the certificate's page 2;
	_zero-stability.yaml_ has it before 7.3 and _position-deviation.yaml_ after each
	re-pointing.

# REDOING A RUN

A run interrupted (a suspension, a pause, a fault, a restart of the daemon) is redone whole,
and with it the steps between the previous run and it; but only what the measurement needs
is repeated:

- A *prompt:* whose text the operator already confirmed in the session is not asked again
  unless a fault since says its premise broke: the gyro reported a power-up or warm-up (its
  status bit 0x04), or the table faulted or was e-stopped (its zero may be lost). Each prompt
  not asked is journalled as a *confirm* event whose reason begins "skipped:" (the live
  event stream sends it as *prompt_skipped*), with the prompt's text and why.
- A warm-up (a *dwell:* of a run before the run's first *zero:*, such as 7.3's hour) is
  repeated only when the instrument lost power (the gyro reported a warm-up). A warm-up not
  repeated is journalled as a *step* event "warm-up skipped: ..." and declared on the
  results and the certificate by the flag *warm_up_kept*: the redone run's readings are a new
  series, taken later in the instrument's life than the interrupted one's.

A restart of the daemon is not a loss of the instrument's power: what the journal records as
confirmed, and a warm-up it records as completed, still hold.

# VALUES AND EXPRESSIONS

Values carry their unit: *60 deg/s*, *2 s*, *5 min*, *1 h*, *30 deg*, *0.5 arcsec*, *deg/h*,
*degC*, *%*. Expressions use *+ - \* /*, parentheses and *$variables*: parameters, loop
variables, and the station's *$max_rate* and *$accel*; e.g. *"2 s + $stop / $rate"*.

A run's key, e.g. *7.4/rate=60/pointing=up/repeat=3/stop=90*, is its file's clause, its
readings' rate, pointing and repeat, then the loop variables in scope.

# LIMITS

A procedure that would overflow the stack or spend the machine's memory and time is refused
at the _file:line:column_ where a limit is passed, the limit in the message: one YAML file
1 MiB (regular files only); YAML nesting 64 levels; 100,000 nodes in one document, aliases
expanded; an expression 256 characters and 64 levels; 16 includes open below the top file,
1,000 compiled; 4 MiB of source read; a *repeat* count of 100,000; 100,000 operations and 64
MiB in the plan; 1,000,000 nodes visited; 7 days of station time; 24 h for one step. The
clause 7 campaign is far inside each.

# EXAMPLES

The angular position deviation of 7.4, shortened to two stops:

```
procedure: position-deviation-short
spec_clause: "7.4"
title: Angular position deviation E, two stops
requires: { axis: up }
parameters:
  rate: 60 deg/s
  settle: 2 s
  average: 1 s
steps:
  - earth_rate_compensation: {}
  - for_each:
      var: stop
      values: [90 deg, 180 deg]
      run:
        - move_to: { angle: 0 deg, rate: $max_rate }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: $rate,
                     max_time: "2 s + $stop / $rate" }
        - settle: $settle
        - sample: { item: E, point: $stop, average: $average,
                    max_delay: 0.5 min }
  - move_to: { angle: 0 deg, rate: $max_rate }
analysis:
  items: [E]
```

Compile it against a station and print the plan:

```
gyrocal validate --station /etc/gyrocal/stations/sim.yaml \\
    --procedure e-short.yaml
```

# FILES

_/usr/share/gyrocal/procedures/_
	The clause 7 procedures.

# SEE ALSO

*gyrocal*(1), *gyrocald*(8), *gyrocal-station*(5), *gyrocald.yaml*(5)
