socket: run/gyrocald.sock
socket_group: calibration
database: state/journal.sqlite
plugins: /opt/gyrocal/plugins
stations: ../stations
procedures: procedures/./clause7/..
sim_speed: 1500
watchdog_stall_s: 30
subscriber_queue_kib: 64
log:
  level: debug
  sink: file
  file: log/gyrocald.log
  max_size_mb: 2.5
  max_files: 3
suspenders:
  temperature_low_c: 18.5
  temperature_high_c: 21.5
  temperature_hysteresis_c: 0.3
  max_drift_c_h: 1.5
  drift_hysteresis_c_h: 0.25
  drift_window_s: 900
  humidity_low_pct: 25
  humidity_high_pct: 70
  humidity_hysteresis_pct: 3
  settle_s: 120
  poll_s: 5
