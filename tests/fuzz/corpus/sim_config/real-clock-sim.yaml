# gyrocal-sim's config for the real-clock stations of this folder (issues 10 and 16): the
# physics of config/sim.yaml, the servers the four device combinations use, and the
# simulator DECOUPLED (sim.coupled_trigger: false), so the table latches only when its driver
# asks (Modbus command 9, line protocol TRG) and the gyro only on its own trigger (CAN SYNC,
# serial 0x11 frame), as two separate controllers do.
#
#   gyrocal-sim --config tests/data/real-clock/sim.yaml
#
# prints the endpoints the station files (stations/*.yaml.in) are filled in with.
site:
  latitude_deg: 40.0
sim:
  seed: 20261213
  coupled_trigger: false
  turntable:
    max_rate_deg_s: 300
    accel_deg_s2: 120
    estop_decel_deg_s2: 1200
    positioning_error_arcsec: 0.08
    rate_error: 2.0e-6
    wobble_arcsec: 0.2
    in_position_window_arcsec: 0.5
    pointing_time_s: 20
    motorised_pointing: true
    initial_pointing: up
  gyro:
    k_nominal: 2768
    scale_factor_error_ppm: 0.4
    nonlinearity_arcsec: 0.5
    bias_deg_h: 0.002
    bias_instability_deg_h: 0.003
    bias_correlation_s: 600
    arw_deg_rt_h: 0.0005
    tilt_deg: 0.1
    tilt_azimuth_deg: 0
    rate_error_ppm_per_100dps: 0.3
    counter_bits: 32
    counter_start: 0
    interpolation: 64
    stream_rate_hz: 200
    compensation: { mode: tracking, latitude_deg: 40.0 }
  environment:
    temperature_c: 20.0
    temperature_drift_c_h: 0.05
    temperature_swing_c: 0.1
    temperature_swing_period_s: 14400
    humidity_pct: 45
    humidity_drift_pct_h: 0.2
  servers:
    bind: 127.0.0.1
    modbus_tcp: { port: 0 }       # an ephemeral port, printed on start
    modbus_rtu: { enabled: false }
    turntable_unit_id: 1
    line: { enabled: true }       # the serial (line protocol) turntable, on a pty
    can: { carrier: unix }        # the CAN gyro: can_frame bytes on a unix socket
    serial_gyro: { enabled: true }
    env_rtu: { enabled: false }
    turntable_map: ../../../config/protocols/turntable-modbus.yaml
    env_map: ../../../config/protocols/env-modbus.yaml
    gyro_can_layout: ../../../config/protocols/gyro-can.yaml
