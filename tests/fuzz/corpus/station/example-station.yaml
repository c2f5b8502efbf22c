# Station parameters for tests/data/example-session.csv: the Type B inputs of Appendix A and
# the site latitude for the Earth-rate correction of 7.1.
station:
  name: example lab, bay 2
site:
  latitude_deg: 40.0
turntable:
  mpe_arcsec: 0.10        # clause 6.1: positioning error within ±0.1″
gyro:
  tilt_deg: 0.1           # A.4.2: sensitive plane vs table plane
  drift_deg_h: 0.005      # A.4.3: bias stability bound
procedure:
  max_read_delay_s: 30    # Appendix A: reading within 0.5 min of the run's start
