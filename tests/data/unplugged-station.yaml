# A station whose turntable controller is not there: its RTU device does not exist, so every
# connect fails with the driver's own line ("cannot open rtu /nonexistent/ttyUSB9 …", at debug
# level: the failure is returned, and its caller reports it), which the tests look for in the
# host's log. The gyro is never reached (a connect stops at the first device that fails).
# register_map resolves against the folder of config/protocols/.
site: { latitude_deg: 40.0 }
turntable:
  mpe_arcsec: 0.10
  driver:
    type: modbus-turntable
    transport: rtu
    device: /nonexistent/ttyUSB9
    register_map: protocols/turntable-modbus.yaml
gyro:
  tilt_deg: 0.1
  drift_deg_h: 0.005
  driver: { type: serial-gyro, device: /nonexistent/ttyUSB8 }
procedure: { max_read_delay_s: 30 }
