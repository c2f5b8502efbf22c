# The simulator behind the committed capture: `gyrocal-sim --config sim.yaml --record .`
# (record.sh). Only the two links the capture holds are served: the turntable on Modbus TCP
# and the gyro DAQ on the CAN unix carrier. The physics is config/sim.yaml's.
station:
  name: gyrocal simulated station (capture k-short)
turntable:
  mpe_arcsec: 0.10
  driver: { type: sim-turntable }
gyro:
  driver: { type: sim-gyro }
sim:
  seed: 20261213
  turntable:
    max_rate_deg_s: 300
    accel_deg_s2: 120
    positioning_error_arcsec: 0.08
    rate_error: 2.0e-6
    wobble_arcsec: 0.2
    in_position_window_arcsec: 0.5
  gyro:
    k_nominal: 2768
    scale_factor_error_ppm: 0.4
    nonlinearity_arcsec: 0.5
    bias_deg_h: 0.002
    bias_instability_deg_h: 0.003
    arw_deg_rt_h: 0.0005
    tilt_deg: 0.1
    counter_bits: 32
    interpolation: 64
    compensation: { mode: tracking, latitude_deg: 40.0 }
  servers:
    bind: 127.0.0.1
    modbus_tcp: { port: 0 }
    modbus_rtu: { enabled: false }
    line: { enabled: false }
    can: { carrier: unix }
    serial_gyro: { enabled: false }
    env_rtu: { enabled: false }
    turntable_map: ../../../../config/protocols/turntable-modbus.yaml
    env_map: ../../../../config/protocols/env-modbus.yaml
    gyro_can_layout: ../../../../config/protocols/gyro-can.yaml
