socket: /run/a-socket-path-that-is-much-longer-than-the-one-hundred-and-eight-bytes-of-sun-path/gyrocald.sock
database: [not, a, path]
procedures: /p
sim_sped: 10
sim_speed: -1
watchdog_stall_s: 0
subscriber_queue_kib: 1
laboratory: missing-laboratory.yaml
clients:
  max_connections: 0
  reply_queue_kib: 65536
  total_reply_kib: 64
  colour: blue
http:
  listen: localhost
  tls: { cert: c.pem }
  allow: [10.1.2.3/24, nonsense, [x], '::1/129']
  max_request_bytes: 1
log:
  level: loud
  sink: file
suspenders:
  temperature_low_c: 20
  temperature_high_c: 20.1
  max_drift_c_h: 0.1
  drift_hysteresis_c_h: 0.2
  humidity_low_pct: 70
  humidity_high_pct: 60
alerts:
  webhooks: []
