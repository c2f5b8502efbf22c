gyrocald(8)

# NAME

gyrocald - the gyrocal calibration station daemon

# SYNOPSIS

*gyrocald* *--config* _FILE_ [*--check*] [*--new-journal*]

*gyrocald* *--help*

# DESCRIPTION

*gyrocald* runs calibration sessions on the station PC. Operators start, watch and steer them
with the *gyrocal*(1) client commands, or any program through the control API on the daemon's
Unix socket. Every reading is committed to a SQLite journal before the runner moves on, so
overnight runs survive cable faults, temperature drift, crashes and reboots without losing a
committed reading.

Start-up, in order: the configuration (*gyrocald.yaml*(5)) is read and checked whole (any
error: every problem at _file:line:column_, exit 2, before anything else happens); the log;
the lock _<database>.lock_ (one daemon per journal: a second one exits 1 without touching the
first one's sessions or devices); the journal; the driver plugins; every station file in the
*stations* folder is loaded and its drivers connected once (then let go: a session connects
its own); the unfinished sessions are resumed; the socket is bound (mode 0660); then
*READY=1* goes to systemd.

# OPTIONS

*--config* _FILE_
	The configuration file, *gyrocald.yaml*(5). Required.

*--check*
	Reads and checks the configuration, then checks every station file in *stations* with
	the checker behind *start* (each read once and checked whole, its devices made through
	the plugins and let go unconnected), prints each error at _file:line:column_ and exits:
	0 when all are valid, 2 when any has an error. Creates nothing and connects nothing.

*--new-journal*
	Starts on a new, empty journal (or another journal put at its path) where this station
	kept another. The journal carries an identity, a random UUID drawn when the file is
	made, and the daemon keeps it beside the journal in _DATABASE.id_. Without this flag a
	start where that file names a journal is refused (exit 1) when the journal is missing
	(nothing is created: restore it from the backup) or is another journal (the file was
	replaced), so a deleted journal never comes back empty with its sessions gone without a
	word. With it, the journal found (or made) is recorded as the station's from then on.

*--help*, *-h*
	Prints the usage and exits 0.

# SESSIONS

A session is a station, a procedure, an instrument (model, serial) and an operator. At
*start* the daemon reads the station file again and checks it whole, compiles the procedure
against it, then snapshots exactly the station text it checked and every procedure file, with
their SHA-256, into the journal. The session works from those snapshots only: editing the
files while it runs changes nothing. One session runs per station at a time; a second *start*
is refused as *busy*.

*Runs* are the checkpoint unit. Each run returns the table to 0 degrees and zeroes both
readings, so it can be redone whole; a run is committed when its last reading is in, and an
interrupted run's readings are discarded.

*Crash resume*: at start the daemon finds the sessions left running, paused or suspended,
checks that their station and procedure files still have the snapshot's hashes, recompiles the
plan and resumes at the first unfinished run. A session that cannot resume is marked *broken*
with the reason, never left running.

*Suspenders* pause a session by themselves while the laboratory is outside the clause 6.2
conditions (temperature, its drift, humidity) or a device link is lost, and resume it once
every condition has held again for *settle_s*. *Faults*: any device fault stops the table and
pauses the session; *resume* clears it and redoes the run. A journal that cannot be written,
or that is deleted, replaced or made read-only under the daemon, is a fault too.

When every run is committed the daemon analyses the readings and stores the results and the
certificate: the same bytes as *gyrocal run* makes from the same readings.

# SIGNALS

*SIGTERM*, *SIGINT*
	Stop every table under control, record a checkpoint event and exit 0. The sessions stay
	unfinished; the next start resumes them.

*SIGPIPE*
	Ignored: a client that goes away mid-reply does not end the daemon.

# SYSTEMD

The unit _gyrocald.service_ is *Type=notify*: *READY=1* comes after the configuration is
loaded and the drivers are connected. With *WatchdogSec=30s* the daemon pings systemd at half
the interval as long as every session thread has shown life within *watchdog_stall_s*; a hung
session stops the pings, systemd kills and restarts the daemon, and the session resumes.
*Restart=on-failure*; *TimeoutStopSec=60s* leaves time to stop the table and checkpoint.

The daemon runs as the system user *gyrocal* (group *gyrocal*, supplementary group *dialout*
for the serial ports), made by _/usr/lib/sysusers.d/gyrocal.conf_. Its writable places are
*StateDirectory=* _/var/lib/gyrocald_, *RuntimeDirectory=* _/run/gyrocald_ and
*LogsDirectory=* _/var/log/gyrocald_ (_/usr/lib/tmpfiles.d/gyrocal.conf_ creates the first and
the last at boot); the rest of the file system is read-only (*ProtectSystem=strict*). The unit
is hardened: *systemd-analyze security* rates it 1.4. A Modbus TCP controller outside the
private address ranges needs a drop-in (*systemctl edit gyrocald*) with
*IPAddressAllow=*_ADDRESS_.

# THE SOCKET

The control API listens on _/run/gyrocald/gyrocald.sock_ (*socket*), mode 0660, group
*gyrocal* (*socket_group*); _/run/gyrocald_ is 0750 gyrocal:gyrocal. Any member of group
*gyrocal* may connect, and nobody else: add an operator with *usermod -aG gyrocal* _NAME_
(effective at the next login).

The protocol is line-delimited JSON, lines of at most 64 KiB. On connect the daemon sends its
banner, e.g.

```
{"class":"VERSION","release":"0.3.0","proto_major":1,"proto_minor":0}
```

then answers each request *{"id": ..., "verb": "...", ...}* with one reply, *"ok":true* or an
*error* with a *code* (*bad_request*, *unknown_verb*, *oversized*, *busy*, *not_found*,
*invalid_state*, *forbidden*, *internal*) and a *message*. The verbs are those of the
*gyrocal*(1) daemon commands. What each client may hold (connections, idle time, unread
replies) is bounded by *clients* in *gyrocald.yaml*(5).

# THE JOURNAL

The journal (*database*, default _/var/lib/gyrocald/journal.sqlite_) is a SQLite database in
WAL mode with *synchronous=FULL*, schema version 5 (an older one is migrated in place, a newer
one is refused). It holds the sessions with their snapshots and hashes, every event with its
reason and station time, the runs with each device's statistics, every reading with its run,
trigger id, timestamps and the laboratory's conditions, and the results and certificates.
Removing the Debian package, even with purge, leaves it in place.

# LOGGING

By default the daemon logs to the systemd journal (*log.sink: journald*): read it with
*journalctl -u gyrocald*. *stderr* and a rotated *file* are the other sinks.

# EXIT STATUS

*0*
	Stopped by SIGTERM or SIGINT, or *--check* found everything valid.

*1*
	A start-up failure: the journal is locked by another daemon or can only be read, is
	missing or replaced where the station kept another (see *--new-journal*), the socket
	cannot be bound.

*2*
	Bad usage, an invalid configuration, or (*--check*) a station file with errors.

# FILES

_/etc/gyrocal/gyrocald.yaml_
	The configuration the unit passes.

_/etc/gyrocal/stations/\*.yaml_
	The stations the daemon offers, one per file, named by the file's stem.

_/var/lib/gyrocald/journal.sqlite_
	The journal; _journal.sqlite.lock_ and _journal.sqlite.id_ (its identity) beside it.

_/var/lib/gyrocald/environment/STATION.history_
	Each station's environment history, one "UNIX_S TEMPERATURE_C HUMIDITY_PCT" line every
	*environment_sample_s*, kept 24 h and reloaded on a restart; not in the journal's chain.
	The soak check of *gyrocal preflight* and *start* reads it (clause 6.2's 4 h).

_/run/gyrocald/gyrocald.sock_
	The control socket.

_/usr/lib/systemd/system/gyrocald.service_
	The unit.

# EXAMPLES

Check the installed configuration and stations, then start the service and follow its log:

```
gyrocald --config /etc/gyrocal/gyrocald.yaml --check
systemctl enable --now gyrocald
journalctl -u gyrocald -f
```

Let operator alice use the daemon, and talk to it by hand:

```
usermod -aG gyrocal alice
socat - UNIX-CONNECT:/run/gyrocald/gyrocald.sock
```

# SEE ALSO

*gyrocal*(1), *gyrocald.yaml*(5), *gyrocal-station*(5), *gyrocal-procedure*(5),
*systemd.service*(5), *systemd-sysusers*(8), *systemd-tmpfiles*(8), *journalctl*(1)
