# Holding-register map of the laboratory temperature and humidity sensor (Modbus RTU).
name: gyrocal-sim environment sensor
registers:
  - { name: temperature_c, address: 0, type: int16, scale: 0.01, unit: degC, access: ro }
  - { name: humidity_pct, address: 1, type: uint16, scale: 0.01, unit: "%RH", access: ro }
  - { name: status, address: 2, type: uint16, access: ro, description: "0 ok" }
