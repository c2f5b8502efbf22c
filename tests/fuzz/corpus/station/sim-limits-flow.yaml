sim:
  turntable: { max_rate_deg_s: 100, accel_deg_s2: 50, pointing_time_s: 0, motorised_pointing: true, initial_pointing: north }
turntable: { max_rate_deg_s: 300, mpe_arcsec: 0.05 }
