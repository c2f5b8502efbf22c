gyrocald.yaml(5)

# NAME

gyrocald.yaml - the configuration of the gyrocal daemon

# SYNOPSIS

_/etc/gyrocal/gyrocald.yaml_

# DESCRIPTION

*gyrocald*(8) reads its configuration from the YAML file given with *--config*; the systemd
unit passes _/etc/gyrocal/gyrocald.yaml_. The file is a mapping. It is read and checked whole
before the daemon does anything else: every problem is reported at _file:line:column_ with its
key, and the daemon exits 2. Unknown and duplicate keys are errors, as are values of the wrong
type or out of range. Relative paths resolve against the file's folder.

*gyrocald --config* _FILE_ *--check* checks the file and every station it names, and exits.

# KEYS

*socket:* _PATH_
	Required. The control API's Unix socket, made mode 0660. The installed file:
	_/run/gyrocald/gyrocald.sock_ (in the unit's *RuntimeDirectory=*, the only place under
	_/run_ the daemon may write).

*socket_group:* _GROUP_
	The socket's group, when it should be another than the daemon's own (absent: the socket
	keeps the daemon's group). Members of it may connect. The installed file: *gyrocal*. A
	group that does not exist is a warning at start-up, and the socket keeps its group.

*database:* _PATH_
	Required. The SQLite journal of sessions, readings and checkpoints; _<database>.lock_
	beside it admits one daemon per journal. The installed file:
	_/var/lib/gyrocald/journal.sqlite_.

*station_key:* _FILE_
	The station's Ed25519 key (PEM), which signs every chain head the journal commits, so
	*gyrocal verify* names a record rewritten without it. Default: _station-key.pem_ beside
	the journal; the package's postinst makes it, or *gyrocal key create*, and the daemon
	makes one at start where there is none. Readable by gyrocald alone: a file of any mode
	but 0600 (or 0400) stops the start, naming *chmod 600*. Its public half, _FILE.pub_, and
	*gyrocal key show* give the fingerprint each certificate and DCC carries. Keep every old
	_.pub_ when the key is rotated: the journal records which key signed each head.

*dcc_key:* _FILE_
	The laboratory's RSA key (PEM) that signs each issued DCC (_certificate.xml_) with an
	enveloped XML signature, its X.509 certificate beside it as _FILE.crt_ (*gyrocal key
	create --dcc*). Default: _dcc-key.pem_ beside the journal. Only issued DCCs are signed;
	without the key an issued DCC is unsigned and the log says so.

*plugins:* _DIR_
	The folder of the driver plugins (_gyrocal-\*.so_) that the stations' *driver: {type:
	...}* entries name. Absent: *$GYROCAL_PLUGIN_DIR*, else the installed folder beside the
	daemon's prefix, _/usr/lib/x86_64-linux-gnu/gyrocal/plugins_ for the Debian package.

*stations:* _DIR_
	Required. The station files (*gyrocal-station*(5)), one station per _\*.yaml_ file, named
	by the file's stem. The installed file: _/etc/gyrocal/stations_, with the simulated
	station _sim.yaml_ and the _protocols/_ files station files name.

*procedures:* _DIR_
	Required. The procedures a session may run (*gyrocal-procedure*(5)): *start* names a
	procedure relative to this folder. The installed file: _/usr/share/gyrocal/procedures_.

*laboratory:* _FILE_
	The laboratory file (*gyrocal-station*(5), LABORATORY FILE): who issues the
	certificates, their numbering and the signatories. Read and checked with the
	configuration; each session snapshots its text at start. Without it a certificate stays
	a draft that *gyrocal issue* refuses. The installed file leaves it commented out; an
	example is _/usr/share/gyrocal/config/laboratory.yaml_.

*log:*
	A mapping:

	*level:* *trace* | *debug* | *info* | *warn* | *error*
		Default *info*.

	*sink:* *journald* | *stderr* | *file*
		With *journald* the systemd journal, with structured fields (*journalctl -u
		gyrocald*); *stderr*: standard error (under systemd, the journal too, without the
		fields); *file*: the file *file*, rotated. Default *stderr*; the installed file
		sets *journald*.

	*file:* _PATH_
		For *sink: file*, where it is required. The installed file:
		_/var/log/gyrocald/gyrocald.log_ (the unit's *LogsDirectory=*).

	*max_size_mb:* _N_
		For *sink: file*: the size at which the log is rotated, in [0.01, 100000];
		default 10.

	*max_files:* _N_
		For *sink: file*: how many rotated files are kept, in [1, 1000]; default 5.

*sim_speed:* _N_
	The clock of a simulated station (one with a *sim:* section): 0 runs in virtual time as
	fast as the host can, N > 0 at N station seconds per real second; in [0, 1e9], default 0.
	The readings do not depend on the pace. Real stations ignore it.

*suspenders:*
	The clause 6.2 conditions. A session pauses by itself when the laboratory leaves these
	bands or a device link is lost, and resumes once every condition has held again for
	*settle_s*. Each band trips outside its limits and clears only its hysteresis inside them.
	Every key is optional:

	*temperature_low_c*, *temperature_high_c*
		The temperature band, degrees Celsius in [-50, 100]; defaults 19 and 21.

	*temperature_hysteresis_c*
		In [0, 10], default 0.2: the band clears only inside [19.2, 20.8]. The band must
		be wider than twice the hysteresis.

	*max_drift_c_h*, *drift_hysteresis_c_h*
		The largest change of the temperature over *drift_window_s*, in degrees Celsius
		per hour, and its hysteresis, each in [0, 100]; defaults 1.0 and 0.2. The
		hysteresis must be below the limit.

	*drift_window_s*
		The window the drift is measured over, in [1, 86400]; default 600.

	*humidity_low_pct*, *humidity_high_pct*, *humidity_hysteresis_pct*
		The relative humidity band in [0, 100] and its hysteresis in [0, 50]; defaults
		30, 75 and 2.

	*settle_s*
		Station time every condition must hold before the session resumes, in [0,
		86400]; default 300.

	*poll_s*
		Station time between two readings of the laboratory, in [0.1, 3600]; default 10.

	*link_settle_s*
		A lost device link is its own cause: the session resumes once the link is back and
		its device answers (a successful reconnect and a status read) and has held for this
		many seconds of station time, in [0, 3600]; default 1 (with *link_poll_s* 0.5, a resume
		within 2 s of the link's return). The laboratory's *settle_s*
		does not apply to a link, and a session never resumes while a link is down.

	*link_poll_s*
		Station time between two reconnect tries while a link is lost, in [0.1, 60];
		default 0.5.

*watchdog_stall_s:* _SECONDS_
	A session thread silent this long (a hung driver) withholds the systemd watchdog ping,
	so systemd restarts the daemon, which resumes the session. In [1, 86400]; default 120.

*preflight_before_start:* _BOOL_
	Whether *start* makes the checks of *gyrocal preflight* first (the standards until the
	planned end, the disk, the clock, the devices, the environment now and its 4 h soak) and
	refuses on a failure unless the request gives an *override* reason, which is journalled
	with the checks it overrode. Default true.

*environment_sample_s:* _SECONDS_
	How often gyrocald samples each station's environment sensor (between sessions by
	connecting it, during a session from the session's own readings) into the station's
	environment history, environment/_STATION_.history beside the journal, kept 24 h and
	read by the soak check. In [1, 3600]; default 60.

*subscriber_queue_kib:* _KIB_
	A subscriber of the event stream further behind than this is dropped, never waited for.
	In [16, 1048576]; default 1024.

*clients:*
	What clients of the socket may hold. Every key is optional:

	*max_connections*
		In [1, 65536], default 64, and at most half the process's descriptor limit: a
		client past it gets one *busy* line and is closed.

	*idle_s*
		A client that is not subscribed and sends nothing this long is closed. In [1,
		604800]; default 600.

	*partial_line_s*
		A client that leaves a line unfinished this long is closed. In [0.1, 3600];
		default 10.

	*reply_queue_kib*
		One client's unread replies; a client past it is closed. In [64, 1048576];
		default 8192. At most *total_reply_kib*.

	*total_reply_kib*
		All clients' unread replies together; the client whose reply would pass it is
		closed. In [64, 4194304]; default 32768.

*http:*
	Optional: the web console (REST API, event stream, dashboard, metrics); nothing
	listens without this key. Every route but */healthz* and the page needs
	*Authorization: Bearer* with a token of *gyrocal token create*.

	*listen*
		Required: *ADDRESS:PORT*, an IP address (*[::1]:8470* for IPv6); port 0 takes
		any free one, which the log names.

	*tls*
		*{ cert: FILE, key: FILE }*, PEM: HTTPS (TLS 1.2 and up) instead of plain HTTP.

	*tokens*
		The tokens' salted hashes; default *tokens.json* beside the journal.

	*allow*
		The networks served, 1 to 64 of *ADDRESS/PREFIX*; default *[127.0.0.0/8,
		::1/128]*. Any other client is closed unanswered. PREFIX is 0 to 32 (IPv4) or 0 to
		128 (IPv6), written in 1 to 3 digits; anything else is refused.

	*max_connections*, *max_connections_per_client*
		In [1, 4096]; defaults 32 and 8. Past the total, the connection that has waited
		longest for a request's header is closed to make room; with none, a reserved slot
		(below) or one 503 and the connection closed. Past the per-address share, the 503.

	*max_connections_per_token*
		Connections open at once that authenticated as one token; in [1, 4096]; default 16.
		Past it, 503.

	*max_streams*, *max_streams_per_client*, *max_streams_per_token*
		Event streams (*/api/v1/events*) open at once: in all, per address, per token; each
		in [1, 4096]; defaults 16, 4 and 4. Past the total 503, past a share 429. No client
		and no token can take the console with streams it never reads.

	*reserved_connections*
		Slots beyond *max_connections* that serve only */healthz* and */metrics*, one
		request each; in [0, 64]; default 2.

	*header_s*
		A request's header must be whole this long after its first byte (the first
		request's, after the connection opened); in [0.1, 300]; default 5. A client
		trickling a header costs this, not *idle_s*.

	*max_request_bytes*
		The header, and the body, each; in [1024, 16777216]; default 65536. Past it 431
		(header) or 413 (body).

	*max_header_fields*
		In [8, 1000]; default 64. Past it 431.

	*idle_s*
		A keep-alive connection silent this long between requests is closed (not an event
		stream). In [1, 86400]; default 30.

*alerts:*
	Optional: alerts for the unattended night, by webhook or command; none without this
	key. At least one webhook or command. Every key is optional:

	*on*
		The kinds that alert, a list of *suspended*, *resumed*, *fault*, *broken*,
		*finished*, *prompt* and *stall*; default all seven.

	*prompt_after_min*
		A prompt unanswered this long alerts once (*prompt*). In [0.1, 10080]; default 10.

	*stall_after_min*
		A running session without a reading this long alerts once (*stall*). In [0.1,
		10080]; default 15.

	*per_minute*
		Alerts of one session in any 60 s, summaries included. What is held back goes
		out as one alert of kind *summary* counting it by kind. In [1, 60]; default 5.

	*webhooks*
		At most 16 of *{ url: http://HOST[:PORT][/PATH], timeout_s: 5 }*: an HTTP/1.1 POST
		of the alert as JSON, bounded by *timeout_s* (in [0.1, 300]), retried at most
		twice. *https://* is refused.

	*commands*
		At most 16 of *{ run: [PROGRAM, ARG...], timeout_s: 10 }*: PROGRAM an absolute
		path, run without a shell, stdin _/dev/null_, the alert in GYROCAL_ALERT_KIND,
		GYROCAL_ALERT_SESSION, GYROCAL_ALERT_REASON and GYROCAL_ALERT_JSON; killed after
		*timeout_s* (in [0.1, 3600]); at most four at a time.

# EXAMPLES

The configuration the Debian package installs, without its comments:

```
socket: /run/gyrocald/gyrocald.sock
socket_group: gyrocal
database: /var/lib/gyrocald/journal.sqlite
plugins: /usr/lib/x86_64-linux-gnu/gyrocal/plugins
stations: /etc/gyrocal/stations
procedures: /usr/share/gyrocal/procedures
log:
  level: info
  sink: journald
  file: /var/log/gyrocald/gyrocald.log
  max_size_mb: 10
  max_files: 5
sim_speed: 0
suspenders:
  temperature_low_c: 19
  temperature_high_c: 21
  settle_s: 300
  poll_s: 10
watchdog_stall_s: 120
subscriber_queue_kib: 1024
clients:
  max_connections: 64
  idle_s: 600
```

A daemon for development, in the foreground on a socket of one's own:

```
socket: run/gyrocald.sock
database: state/journal.sqlite
stations: stations
procedures: /usr/share/gyrocal/procedures
log: { level: debug, sink: stderr }
sim_speed: 60
```

# FILES

_/etc/gyrocal/gyrocald.yaml_
	The installed configuration, a conffile of the Debian package: an edit is kept across
	upgrades, and *apt purge gyrocal* removes it.

# SEE ALSO

*gyrocald*(8), *gyrocal*(1), *gyrocal-station*(5), *gyrocal-procedure*(5)
