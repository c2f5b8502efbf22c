# issue 14, item 6: values a station file must refuse
site:
  latitude_deg: 95
turntable:
  mpe_arcsec: abc
  max_rate_deg_s: -3
  motorised_pointing: maybe
  initial_pointing: sideways
gyro:
  tilt_deg: 90
  drift_deg_h: -0.005
  tilt_deg: 0.2
procedure: 30
