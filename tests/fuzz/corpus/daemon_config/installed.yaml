# gyrocald's configuration: `gyrocald --config FILE` (gyrocald.service passes this file).
# Installed as /etc/gyrocal/gyrocald.yaml, generated from
# config/gyrocald.yaml.in with the install's directories. Relative paths resolve against this
# file's folder.

# The local API: a Unix stream socket. /run/gyrocald is the unit's RuntimeDirectory=, the only
# place under /run the daemon may write.
socket: /run/gyrocald/gyrocald.sock
# The socket is made mode 0660 with this group: members of it may connect (start, watch and stop
# sessions). The daemon's own group, so it needs no privilege to give the socket to it.
socket_group: gyrocal
# The SQLite journal of sessions, readings and checkpoints, for crash resume. In the unit's
# StateDirectory= (/var/lib/gyrocald).
database: /var/lib/gyrocald/journal.sqlite
# The driver plugins (gyrocal-*.so) the stations' `driver: {type: ...}` entries name.
plugins: /usr/lib/x86_64-linux-gnu/gyrocal/plugins
# Station files (one station per .yaml file, as `gyrocal run --station` takes). The embedded
# simulated station, sim.yaml, is installed here with the protocol files it and real stations
# refer to as protocols/*.yaml.
stations: /etc/gyrocal/stations
# The procedures a session may run (the clause 7 procedures).
procedures: /usr/share/gyrocal/procedures
# The laboratory that issues the certificates: its name, address, accreditation, numbering and
# signatories (gyrocal-station(5), docs/certificate.md "Laboratory file"). Without it a certificate is a
# draft that cannot be issued. An example: /usr/share/gyrocal/config/laboratory.yaml
#laboratory: /etc/gyrocal/laboratory.yaml
log:
  # trace, debug, info, warn, error.
  level: info
  # journald: to the systemd journal (journalctl -u gyrocald). stderr: to standard error (the
  # journal too under systemd, without the structured fields; for a foreground run). file: to
  # `file`, rotated.
  sink: journald
  # For sink: file. /var/log/gyrocald is the unit's LogsDirectory=.
  file: /var/log/gyrocald/gyrocald.log
  # For sink: file: the size at which the log is rotated, and how many rotated files are kept.
  max_size_mb: 10
  max_files: 5
# The clock of a simulated station (one with a sim: section): 0 runs in virtual time, as fast as
# the host can (as `gyrocal run` does); N > 0 runs at N times real time. Real stations ignore it.
sim_speed: 0
# The suspenders (clause 6.2): a session pauses by itself when the laboratory leaves these
# bands or a device link is lost, and resumes once every condition has held for settle_s.
# Each band trips outside its limits and clears only its hysteresis inside them.
suspenders:
  temperature_low_c: 19
  temperature_high_c: 21
  temperature_hysteresis_c: 0.2
  max_drift_c_h: 1.0          # the temperature's change over drift_window_s
  drift_hysteresis_c_h: 0.2
  drift_window_s: 600
  humidity_low_pct: 30
  humidity_high_pct: 75
  humidity_hysteresis_pct: 2
  settle_s: 300               # station time every condition must hold before resuming
  poll_s: 10                  # station time between two readings of the laboratory
# A session thread silent this long (a hung driver) withholds the watchdog ping, so systemd
# restarts the daemon, which resumes the session.
watchdog_stall_s: 120
# A subscriber of the event stream further behind than this is dropped, never waited for.
subscriber_queue_kib: 1024
# What clients of the socket may hold. Each connection is a file descriptor: past
# max_connections (and past half the process's file limit, whichever is lower) a client gets one
# `busy` reply and is closed. A client that is not subscribed and sends nothing for idle_s, or
# leaves a line unfinished for partial_line_s, is closed. Replies a client leaves unread are
# capped per client and for all clients together; a client past either cap is closed.
clients:
  max_connections: 64
  idle_s: 600
  partial_line_s: 10
  reply_queue_kib: 8192
  total_reply_kib: 32768
# Alerts for the unattended night (docs/console.md "Alerts"): a webhook (an HTTP POST of the alert as
# JSON; http:// only) or a command (an absolute path, run without a shell, the alert in
# GYROCAL_ALERT_KIND, _SESSION, _REASON and _JSON) on the kinds in `on`. At most per_minute
# alerts a session in any 60 s; what is held back goes out as one summary. At most 16
# webhooks and 16 commands; a failed POST is retried twice; a command is killed at timeout_s.
#alerts:
#  on: [suspended, resumed, fault, broken, finished, prompt, stall]
#  prompt_after_min: 10        # a prompt unanswered this long
#  stall_after_min: 15         # a running session without a reading this long
#  per_minute: 5
#  webhooks:
#    - { url: http://127.0.0.1:9000/hook, timeout_s: 5 }
#  commands:
#    - { run: [/usr/local/bin/page-oncall, --quiet], timeout_s: 10 }
# The web console (docs/console.md "The web console"): a REST API mirroring the control API, a live
# event stream, a dashboard page at / and Prometheus metrics at /metrics; nothing listens
# without this key. Every route but /healthz and the page needs a bearer token
# (`gyrocal token create --name N --scope view|control|admin`). Only the networks in `allow`
# are served (localhost by default); reached from the LAN, give it tls: the token is a secret.
#http:
#  listen: 127.0.0.1:8470
#  tls: { cert: /etc/gyrocal/tls/cert.pem, key: /etc/gyrocal/tls/key.pem }
#  allow: [127.0.0.0/8, '::1/128']
#  max_connections: 32
#  max_connections_per_client: 8
#  max_request_bytes: 65536
#  max_header_fields: 64
#  idle_s: 30
