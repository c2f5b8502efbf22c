site: { latitude_deg: 91 }
sim:
  seed: -1
  colour: blue
  turntable: { max_rate_deg_s: -1, initial_pointing: sideways }
  gyro: { counter_bits: 7, compensation: { mode: wrong } }
  servers:
    modbus_tcp: { port: 70000 }
    can: { carrier: pigeon }
    env_rtu: { unit_id: 0 }
    unknown_link: {}
  faults:
    modbus_tcp: { drop_replies: -1, delay_ms: 60001 }
    counter_before_wrap: 4294967296
    temperature_excursion: { delta_c: 51 }
    link_loss:
      - { device: printer, start_s: -1 }
      - not a mapping
      - { start_s: 1, duration_s: 1 }
    gyro_status: { status: fault }
