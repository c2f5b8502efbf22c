# An example station for a real laboratory: a Modbus TCP turntable controller, a gyro DAQ on a
# CAN bus with SYNC triggers, and a Modbus RTU temperature/humidity sensor. Copy it, set the
# addresses and identities of your own devices, and check it with `gyrocal drivers` for the
# parameters each driver takes. Relative paths resolve against this file's folder.
station:
  name: angle laboratory, bay 2
  location: building 4, room 112 (vibration-isolated base)
site:
  name: laboratory
  latitude_deg: 39.98            # for the Earth-rate correction of 7.1
turntable:
  mpe_arcsec: 0.10               # from the turntable's own calibration certificate
  manufacturer: the turntable's maker
  model: precision low-speed turntable
  serial: T-0001
  certificate: the turntable's calibration certificate number
  calibrated_by: the body that calibrated it
  due: 2027-06-30                # `start` and `gyrocal run` refuse it after this date
  driver:
    type: modbus-turntable
    transport: tcp
    host: 192.0.2.10             # the controller's address on the station's own network
    port: 502
    unit_id: 1
    register_map: protocols/turntable-modbus.yaml
    response_timeout_ms: 500
    retries: 3
gyro:
  tilt_deg: 0.1                  # bound on the chuck's tilt (A.4.2)
  drift_deg_h: 0.005             # the instrument's specified bias stability (A.4.3)
  driver:
    type: socketcan-gyro
    carrier: socketcan
    interface: can0
    layout: protocols/gyro-can.yaml
    timeout_ms: 500
trigger:
  driver:
    type: can-sync-trigger
    carrier: socketcan
    interface: can0
environment:
  driver:
    type: modbus-env
    transport: rtu
    device: /dev/ttyUSB0
    baud: 19200
    unit_id: 2
    register_map: protocols/env-modbus.yaml
procedure:
  max_read_delay_s: 30
