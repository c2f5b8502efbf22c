gyrocal(1)

# NAME

gyrocal - calibrate optical gyro goniometers, and talk to the gyrocald daemon

# SYNOPSIS

*gyrocal* *run* *--station* _FILE_ *--procedure* _FILE_ *--out* _DIR_ [_options_]

*gyrocal* *validate* *--station* _FILE_ *--procedure* _FILE_ [*--json*] [*--plugins* _DIR_]

*gyrocal* *analyze* _FILE_ [*--station* _FILE_] [*--json*] [_options_]

*gyrocal* *allan* _FILE_ [*--counts-per-deg* _K_ | *--station* _FILE_] [*--json*]

*gyrocal* *drivers* [*--plugins* _DIR_]

*gyrocal* *probe* _STATION_ _DEVICE_ [*--raw*] [*--step-deg* _D_] [*--rate-deg-s* _R_]

*gyrocal* *key* *create* [*--out* _FILE_] [*--dcc*] | *show* [_FILE_]

*gyrocal* [*--socket* _PATH_] [*--timeout* _SECONDS_] _command_ [_options_]

*gyrocal* *preflight* _STATION_ _PROCEDURE_ [*--local*] [*--plugins* _DIR_] [*--out* _DIR_] [*--json*]

*gyrocal* *help* | *--help* | *version* | *--version*

# DESCRIPTION

*gyrocal* calibrates ring-laser and fibre-optic gyro angle instruments on a precision
low-speed turntable after clause 7 of the calibration specification (JJF "Calibration
Specification for Optical Gyro Goniometers"). It computes the seven results of Appendix B:
the scale factor K, its linearity Kl, the zero drift Bs, the angular position deviation E,
the repeatability R, the rate consistency Cv and the pointing consistency Cg, and the
measurement uncertainty of E after Appendix A.

The offline commands (*run*, *validate*, *analyze*, *allan*, *drivers*) work on files and devices
directly. The daemon commands talk to *gyrocald*(8) over its Unix socket: each connects,
checks the daemon's version banner (a daemon speaking another protocol major is refused),
sends one request and prints the reply.

Every file *gyrocal* writes is written atomically, through a temporary file and a rename, so a
reader never sees half of one.

# GLOBAL OPTIONS

These come before the command and apply to the daemon commands.

*--socket* _PATH_
	The daemon's socket. Default: *$GYROCAL_SOCKET*, else _/run/gyrocald/gyrocald.sock_.
	The socket belongs to group *gyrocal*: the user must be a member of it.

*--timeout* _SECONDS_
	How long to wait to connect and for each reply, in (0, 86400]; default 10. A daemon that
	stops answering is an error, never a hang.

*--json*
	On the commands that take it: print the reply's body (or the results object) as JSON
	instead of text.

*gyrocal* _COMMAND_ *--help* (or *gyrocal help* _COMMAND_) prints that command's options
and exits 0. A usage error (an unknown option, a missing required one, a bad value) is one
line naming it, "gyrocal _COMMAND_: ...", and a hint, on standard error, and exit 2. Bash
completion of the commands, their options and file names is installed to
_/usr/share/bash-completion/completions/gyrocal_, generated from the same definitions.

# OFFLINE COMMANDS

*run* *--station* _FILE_ *--procedure* _FILE_ *--out* _DIR_ [*--json*] [*--instrument-model* _M_] [*--instrument-serial* _S_] [*--operator* _NAME_] [*--session-id* _ID_] [*--date* _YYYY-MM-DD_] [*--plugins* _DIR_] [*--yes*] [*--laboratory* _FILE_] [*--customer* _C_] [*--customer-address* _A_] [*--manufacturer* _M_] [*--language* _zh-en_|_zh_|_en_] [*--override* _REASON_] [*--recalibration-months* _N_] [*--record-key* _FILE_]
	A whole calibration in-process. Checks the station file whole and compiles the
	procedure against the station's limits (any error: exit 2, nothing opened, moved or
	written), makes the station's devices from their driver plugins, runs every step and
	analyses the readings. A station file with a *sim:* section runs on a virtual clock, any
	other on the real clock. Progress goes to standard error; the Appendix B table (with
	*--json*, the results object) to standard output.

	It writes _DIR/raw.csv_ (every reading, as soon as the run ends, before any analysis),
	_DIR/results.json_ (the analysis, its flags and the session record),
	_DIR/certificate.pdf_ and _DIR/certificate.xml_ (its Digital Calibration Certificate),
	both drafts; a procedure with a *static_record* step also _DIR/static.csv_
	(*t_s,gyro_counts*, its longest segment). *--laboratory* names the laboratory file, *--customer*,
	*--customer-address* and *--manufacturer* what the certificate says of them, *--language*
	its labels (Chinese and English by default). A standard of the station past its *due*
	date is refused before anything moves, naming it and the date, unless *--override*
	gives the reason, which the certificate states. *--recalibration-months* _N_ (1 to 120)
	is a recalibration interval agreed with the customer: the certificate states it (ISO/IEC
	17025 7.8.4.3); without it, and without the laboratory file's
	*recalibration_interval_months*, the certificate recommends no interval. Only the items of the procedure's *analysis: items* are analysed.
	*--record-key* _FILE_ (a station key's _.pub_) puts its fingerprint on the certificate
	and in the DCC, as the daemon's carry theirs; *run* keeps no journal to sign.
	A prompt without a terminal stops the session; *--yes* answers every prompt (for
	scripted runs on a simulated station). On a device fault the table is stopped. When the
	run or the analysis fails, the reason is printed once, then "the N readings taken are in
	DIR/raw.csv".

	*--instrument-model*, *--instrument-serial* and *--operator* are the identity the
	results and the certificate state; *--session-id* and *--date* the session's id and
	date, as they are recorded there.

*validate* *--station* _FILE_ *--procedure* _FILE_ [*--json*] [*--plugins* _DIR_]
	A dry run. Checks the station file whole, compiles the procedure (and the files it
	includes) against the station's turntable limits and prints the plan (one line per run
	with its key, readings and station time), the estimated station time, every warning and
	every error at _file:line:column_. With *--json*, one object with *valid*,
	*estimated_duration_s*, *runs*, *readings*, *reused*, *errors* and *warnings*. It opens no
	device and moves nothing. Exit 0 when valid, 2 on any error.

*analyze* _FILE_ [*--station* _FILE_] [*--json*] [*--k* _N_] [*--welch*] [*--mc-seed* _N_] [*--consistency* *from-reference*|*range*] [*--certificate* _FILE_ [*--instrument-model* _M_] [*--instrument-serial* _S_] [*--operator* _NAME_] [*--session-id* _ID_]]
	Re-analyses raw readings (the CSV *run* writes) without a station and prints the
	Appendix B table, or with *--json* the results object.

	*--station* _FILE_ gives the Type B inputs and the site latitude (without it Appendix
	A's own figures are used and 7.1 is not corrected for the Earth's rotation). *--k* _N_
	is the coverage factor for U (default 2); *--welch* takes k = t95(nu_eff) by
	Welch-Satterthwaite instead (not with *--k*), for E and for every other item that
	reports a k. *--mc-seed* _N_ seeds the Monte Carlo that validates the GUM interval of E
	(JCGM 101, run to delta/5 as its 8.2 advises; default a fixed seed); results.json
	records the seed, and another seed gives the same reported U and verdict.
	*--consistency* picks the formula of Cv and Cg (default *from-reference*).
	*--certificate* _FILE_ also writes the certificate PDF, with the identity fields given
	(default *unknown*) and the session id (default analyze-<data file stem>-<today>).

	Exit 0 on success, 2 on bad input or usage (every problem as
	_file:line:column: field: message_, nothing on standard output), 1 on an unexpected
	failure.

*allan* _FILE_ [*--counts-per-deg* _K_ | *--station* _FILE_] [*--json*]
	The Allan deviation of a static record (_static.csv_: the header *t_s,gyro_counts*, then
	one row per sample at a constant interval, the counts cumulative). Supplementary, outside
	the specification (IEEE Std 952 Annex C, IEEE Std 647). Prints, for tau = m tau0 with
	m = 1, 2, 4, ... while N - 2m >= 1, the overlapping Allan deviation in deg/h, its 68 %
	interval (chi-square bounds from Howe's equivalent degrees of freedom for the noise that
	dominates at that tau) and the number of terms; then the noise terms by the slope method:
	quantization Q, angle random walk N, bias instability B, rate random walk K and rate ramp
	R, each with the standard uncertainty of its fit, or *not resolved* where the record
	lacks that slope. *--json* prints the same as one object (*tau_s*, *adev_deg_h*,
	*ci68_low_deg_h*, *ci68_high_deg_h*, *n_terms*, *noise*, *noise_u*; null where not
	resolved).

	The counts per degree come from *--counts-per-deg* _K_ or from the station file's
	*gyro.counts_per_deg*; one of them is required. A record holds at most 50,000,000
	samples.

	Exit 0 on success, 2 on bad input or usage (a bad header, a cell that is not a finite
	number, a gap in t, an interval that is not constant, fewer than 3 samples, each as
	_file:line:column: field: message_, nothing on standard output).

*drivers* [*--plugins* _DIR_]
	Lists the plugin folder it loaded, then the device driver types the plugins provide
	(turntable, gyro, trigger, environment), with their parameters.

*probe* _STATION_ _DEVICE_ [*--raw*] [*--step-deg* _D_] [*--rate-deg-s* _R_]
	Commissions a protocol-file device (*stream-turntable*, *gyrocal-protocol*(5)): opens
	_DEVICE_ (turntable) of the station file with its protocol file and runs identify, the
	init sequence, status, position, a move of _D_ degrees (1) at _R_ °/s (2) and back, and
	stop, printing each exchange: the bytes sent, the lines received and the fields they
	parsed to. Exit 0 when every operation answered and parsed; 1 at the first that did not,
	naming it with the bytes received; 2 on a bad station or protocol file. *--raw* is a line
	terminal: each line read from standard input is sent with the file's checksum and
	terminator, and the lines received within the file's timeout are printed.

*--plugins* _DIR_
	(*run*, *validate*, *drivers*) The folder of the driver plugins _gyrocal-\*.so_, in place
	of the default (see *ENVIRONMENT*).

*key create* [*--out* _FILE_] [*--dcc* [*--name* _CN_]]
	Makes the station's Ed25519 key pair, which signs every chain head of the journal
	(*gyrocald.yaml*(5), *station_key*): the private key in _FILE_ (default
	_/var/lib/gyrocald/station-key.pem_), mode 0600, and its public key in _FILE.pub_.
	Never overwrites a key: an existing _FILE_ or _FILE.pub_ is an error. Prints the
	fingerprint. With *--dcc*, the laboratory's key for the issued DCC's XML signature
	instead (*dcc_key*): RSA 3072 in _FILE_ (default _/var/lib/gyrocald/dcc-key.pem_) and
	its self-signed X.509 certificate, subject *CN=*_CN_, in _FILE.crt_.

*key show* [_FILE_]
	Prints the key's fingerprint, *SHA256:* and the SHA-256 of the raw public key in eight
	groups of eight hex digits: what each certificate and DCC carries. Reads _FILE.pub_
	when it is there (no access to the private key needed), else _FILE_.

# DAEMON COMMANDS

*start* *--station* _NAME_ *--procedure* _PATH_ *--instrument-model* _M_ *--instrument-serial* _S_ *--operator* _O_ [*--unattended*] [*--manufacturer* _M_] [*--customer* _C_] [*--customer-address* _A_] [*--language* _zh-en_|_zh_|_en_] [*--override* _REASON_] [*--json*]
	Starts a session on the station _NAME_ (a station file's stem in the daemon's
	*stations* folder) with a procedure relative to its *procedures* folder. Prints the
	session id alone on the first line of standard output, and a summary (runs, readings,
	estimated station time) on standard error. An *--unattended* session is refused if its
	plan needs the operator; a station with a standard past its *due* date is refused,
	naming it, unless *--override* gives the reason, which is journalled and printed on the
	certificate. The checks of *preflight* are made too (gyrocald.yaml(5)
	*preflight_before_start*): a failure refuses the start, listing them, unless
	*--override* is given, which is journalled with the checks it overrode.

*preflight* _STATION_ _PROCEDURE_ [*--local*] [*--plugins* _DIR_] [*--out* _DIR_] [*--json*]
	The checks before a night, one line each, *ok*, *FAIL* or *n/a* and the reason: the
	planned end; every standard in date until it; free disk for the journal, the raw data
	and the documents (4 KiB a reading, 4 MiB a document, 3 documents, twice, plus 64 MiB);
	the clock synchronised (*timedatectl*, else *adjtimex*); every device answering without
	a fault; the environment within clause 6.2's limits now, and over the 4 h soak from the
	environment history gyrocald keeps. Asks gyrocald when it answers (_STATION_ its name,
	_PROCEDURE_ as *start* takes it); else, or with *--local*, checks here with _STATION_
	and _PROCEDURE_ as files, *--plugins* as for *run* and *--out* the folder whose disk is
	checked (default .), and the soak fails: the history is the daemon's. Exit 0 only when
	no check failed, 1 otherwise. *start* makes the same checks and refuses on a failure
	unless *--override* gives the reason, journalled with the checks it overrode.

*status* [_SESSION_] [*--json*]
	State, current step, run i/N, progress, ETA, readings committed and total, the active
	suspenders, each device's state and counts, and a pending prompt with the *confirm*
	command to type. Without _SESSION_, every live session.

*watch* _SESSION_
	A progress bar with percent and ETA on standard error until the session ends; prompts,
	pauses, suspends, resumes and faults are printed as they come. Exit 0 when the session
	finished, 1 when it was aborted or broke.

*pause* _SESSION_ [*--immediate*]
	Pauses at the next run boundary, or at once with *--immediate* (the interrupted run is
	redone on resume).

*resume* _SESSION_, *abort* _SESSION_
	Resumes a paused session; aborts a session.

*confirm* _SESSION_ [*--prompt* _ID_]
	Answers the operator prompt (the pending one by default).

	*pause*, *resume*, *abort* and *confirm* take *--operator* _O_, the session's operator,
	and *--json*: the daemon refuses a request that names another operator (*forbidden*) or
	none (*bad_request*).

*reanalyse* _SESSION_ *--operator* _O_ [*--json*]
	Makes a broken or finished session's results and draft certificate again from its
	journal record alone: the station, laboratory and procedure as the journal snapshotted
	them at start (every file the procedure's compile read, includes too, never the
	procedures folder) and its committed readings and flags. A session broken while its
	results were stored (a full disk) is finished by it once there is space. It is refused
	for a live session, and for one whose readings are incomplete, naming how many readings
	and which runs are missing (resume such a session instead). The journal records a
	*reanalyse* event naming _O_. An issued certificate is not changed: issue a correction.

*list* [*--json*]
	The stations (online or not, their current session) and the sessions in the journal.

*show* _SESSION_ [*--json*]
	A session's journal record (files and their SHA-256, instrument, operator, times), what
	each device did over its committed runs, and its events.

*results* _SESSION_ [*--json*]
	The results object of a finished session (*--json*: the whole reply, with the raw
	readings as CSV text).

*certificate* _SESSION_ *--out* _FILE_ [*--xml*]
	Saves the certificate of a finished session: the issued one, else the draft; with
	*--xml* its Digital Calibration Certificate (PTB DCC 3.2.1).

*export* _SESSION_ *--out* _DIR_
	Saves _DIR/raw.csv_, _DIR/results.json_, _DIR/certificate.pdf_ and
	_DIR/certificate.xml_, and _DIR/static.csv_ when the session has a static record (its
	longest segment, whatever the session's state). A session that has not finished gets
	_raw.csv_ (and _static.csv_) only, and the command exits 1 naming its state.

*issue* _SESSION_ *--signatory* _NAME_ [*--operator* _O_] [*--replaces* _NUMBER_ *--correction* _amendment_|_substitution_ *--reason* _WHY_]
	Issues the finished session's certificate (ISO/IEC 17025 7.8.8): the signatory must be
	listed in the laboratory file; the certificate takes the laboratory's next number, is
	drawn again from the journal (the procedure compiled from the journal's copy of its
	files, so a procedure since edited or removed does not stop it) and frozen there, and
	the number is printed alone on standard output. A second issue is refused; a correction is a new certificate that names
	the current one it replaces, how and why.

*verify* [*--journal* _PATH_ [*--public-key* _FILE_]] _SESSION_ [*--json*]
	Recomputes the session's hash chain in the journal: exit 0 and "N rows, intact", or exit
	1 naming the first row altered, removed or added. With *--journal*, from the SQLite file
	itself, read-only, without the daemon. Every signed chain head is checked: the line says
	"signed" and by which key (as recorded in the journal, or the key given), "unsigned
	before chain N" for heads committed before the journal's schema 6, or exit 1 naming the
	first head whose signature fails. *--public-key* checks them with the station's public
	key (PEM, _station-key.pem.pub_) given out of band: a journal whose recorded key differs
	is named.

*verify* *--dcc* _FILE_ [*--cert* _PEM_]
	Verifies the XML signature of an issued DCC (_certificate.xml_) through libxmlsec1 and
	prints its signer (the certificate's subject): exit 0, or exit 1 saying why (no
	signature, or a byte changed since it was signed). With *--cert*, only the laboratory's
	certificate given is trusted; without, the certificate the DCC carries, and the line
	says so. The same check: *xmlsec1 --verify --trusted-pem* _PEM_ _FILE_.

*subscribe* [_SESSION_]
	Prints the event lines (JSON, one per line) of a session, or of all, until interrupted.

*token create* *--name* _NAME_ *--scope* _view_|_control_|_admin_|_issue_ [*--operator* _O_]
	Makes a bearer token for the web console (*gyrocald*(8), "Tokens" in docs/console.md) and
	prints it alone on standard output, once: the daemon keeps only its salted SHA-256
	hash. _view_ may read everything; _control_ also start, pause, resume, abort, confirm
	and reanalyse, as the token's operator (default: its name); _admin_ as _control_;
	_issue_ may read everything and issue, signing as its operator, who must be a
	signatory of the laboratory file (checked when the token is made). A name
	is printable UTF-8 of at most 64 bytes and unique; at most 256 tokens.

*token list* [*--json*]
	The tokens: name, scope, id, operator and creation time (never a hash).

*token revoke* _NAME_
	Revokes the token: it is refused from the next request on.

*records* *certificates*|*instrument*|*standards*|*used-by* ...
	The laboratory's registers across stations, read from the PostgreSQL archive that
	*gyrocal-archive*(8) fills, not from a daemon: *gyrocal-records*(1).

*help*, *--help*
	The usage text.

*version*, *--version*
	Prints "gyrocal VERSION".

# EXIT STATUS

*0*
	Success.

*1*
	*run*: the run began and then failed (a device that cannot be connected or faults, a
	prompt refused, the analysis of a listed item), or an output could not be written, or
	_DIR_ could not be made. Daemon commands: the daemon refused the request (*busy*,
	*not_found*, *invalid_state*, *forbidden*, *internal*), the exchange failed, *watch* saw
	the session end aborted or broken, or *export* found it not finished.

*2*
	Bad usage or bad input: a station file or procedure with errors (at
	_file:line:column_), found before anything is opened or moved; or the daemon answered
	*bad_request*.

*3*
	The daemon cannot be reached: no socket, connection refused, permission denied, or it
	speaks another protocol major.

# ENVIRONMENT

*GYROCAL_SOCKET*
	The daemon's socket when *--socket* is not given.

*GYROCAL_TIME_SYNC_FILE*
	For *preflight* (and gyrocald's): a file holding what *timedatectl show -p
	NTPSynchronized* prints, read instead of asking the system (a test's time source).

*GYROCAL_PLUGIN_DIR*
	The driver plugin folder when *--plugins* is not given. Otherwise an installed
	*gyrocal* looks in _lib/<multiarch>/gyrocal/plugins_ beside its prefix
	(_/usr/lib/x86_64-linux-gnu/gyrocal/plugins_ for the Debian package).

# FILES

_/etc/gyrocal/stations/sim.yaml_
	The embedded simulated station; _/etc/gyrocal/stations/protocols/_ holds the register
	maps and the CAN frame layout station files name.

_/usr/share/gyrocal/procedures/_
	The clause 7 procedures: _k-scale-factor.yaml_, _zero-stability.yaml_,
	_position-deviation.yaml_, _repeatability.yaml_, _rate-consistency.yaml_,
	_pointing-consistency.yaml_ and the campaign _full.yaml_.

_/usr/share/gyrocal/config/_
	Example station files (_sim.yaml_, _lab-example.yaml_) and protocol files.

_/usr/lib/x86_64-linux-gnu/gyrocal/plugins/gyrocal-\*.so_
	The driver plugins.

_/run/gyrocald/gyrocald.sock_
	The daemon's socket.

# EXAMPLES

A short calibration on the simulated station, in virtual time:

```
gyrocal run --station /etc/gyrocal/stations/sim.yaml \\
    --procedure /usr/share/gyrocal/procedures/k-scale-factor.yaml \\
    --out /tmp/k --yes
```

Check a procedure against a station before running it:

```
gyrocal validate --station bay2.yaml --procedure full.yaml
```

Re-analyse a session's readings with Welch-Satterthwaite coverage:

```
gyrocal analyze /tmp/k/raw.csv --station sim.yaml --welch --json
```

Start a session on the daemon, follow it and save its files:

```
id=$(gyrocal start --station sim --procedure full.yaml \\
       --instrument-model GX-2 --instrument-serial 'SN 0042' \\
       --operator 'Li Wei')
gyrocal watch "$id" && gyrocal export "$id" --out "cal/$id"
```

Issue its certificate, then check the journal's records:

```
number=$(gyrocal issue "$id" --signatory 'Li Wei')
gyrocal export "$id" --out "cal/$number" && gyrocal verify "$id"
```

# SEE ALSO

*gyrocald*(8), *gyrocal-sim*(1), *gyrocald.yaml*(5), *gyrocal-station*(5),
*gyrocal-procedure*(5), *gyrocal-records*(1), *gyrocal-archive*(8)
