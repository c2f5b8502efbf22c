# Every fault key of sim.faults (gyrocal-station(5) "faults").
site: { latitude_deg: -33.9 }
sim:
  seed: 7
  run_scoped: true
  coupled_trigger: false
  servers:
    bind: 127.0.0.1
    modbus_tcp: { port: 15020 }
    can: { carrier: socketcan, interface: vcan0 }
    turntable_map: /opt/maps/turntable.yaml
    env_map: maps/env.yaml
  faults:
    modbus_tcp: { drop_replies: 2, delay_ms: 100, corrupt_replies: 1, exception_replies: 1, garbage_replies: 1, close_next: 1 }
    line: { silent: true }
    serial_gyro: { lose_frames: 3, error_frames: 2 }
    can: { lose_frames: 1 }
    counter_before_wrap: 4294967295
    temperature_excursion: { start_s: 100, delta_c: 1.5, ramp_s: 60, hold_s: 600 }
    humidity_excursion: { start_s: 0, delta_pct: -20, ramp_s: 1, hold_s: 10 }
    estop_pressed: false
    link_loss:
      - { device: gyro, start_s: 50, duration_s: 10 }
      - { device: environment, start_s: 0, duration_s: 0 }
    gyro_status:
      - { status: warmup, start_s: 0, duration_s: 5 }
      - { status: fault, start_s: 20, duration_s: 5 }
      - { status: lose_frame, start_s: 30, duration_s: 1 }
