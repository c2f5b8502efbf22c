# The embedded simulated station: the station config gyrocal uses by default, and the truth of
# the simulator behind it (the sim: section). Every simulated error is stated here, so a test
# can check that the station recovers it.
station:
  name: gyrocal simulated station
site:
  latitude_deg: 40.0
turntable:
  mpe_arcsec: 0.10            # the standard's stated positioning MPE (clause 6.1)
  # The standard's identity, for the certificate (17025 7.8.4.1) and the due-date check.
  manufacturer: gyrocal project
  model: gyrocal-sim turntable
  serial: SIM-T-0001
  certificate: SIM-CAL-T-2026-001
  calibrated_by: the simulator's own model (no real calibration)
  due: 2030-06-30
  driver: { type: sim-turntable }
gyro:
  tilt_deg: 0.1               # stated bound on ψ (A.4.2)
  drift_deg_h: 0.005          # stated bias-stability bound (A.4.3)
  earth_rate_compensation: automatic  # it tracks its pointing (sim.gyro.compensation: tracking)
  driver: { type: sim-gyro }
trigger:
  model: gyrocal-sim trigger timer
  serial: SIM-TRG-0001
  certificate: SIM-CAL-TRG-2026-001
  calibrated_by: the simulator's own model (no real calibration)
  due: 2030-06-30
  driver: { type: sim-trigger }
environment:
  model: gyrocal-sim environment sensor
  serial: SIM-ENV-0001
  certificate: SIM-CAL-ENV-2026-001
  calibrated_by: the simulator's own model (no real calibration)
  due: 2030-06-30
  driver: { type: sim-environment }
procedure:
  max_read_delay_s: 30        # Appendix A: 0.5 min

sim:
  seed: 20261213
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
    k_nominal: 2768             # the instrument's configured scale factor, counts/deg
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
    modbus_tcp: { port: 0 }     # 0: an ephemeral port, printed on start
    modbus_rtu: { enabled: true }
    turntable_unit_id: 1
    line: { enabled: true }
    can: { carrier: unix }      # unix socket carrying can_frame bytes; socketcan where AF_CAN exists
    serial_gyro: { enabled: true }
    env_rtu: { unit_id: 2 }
