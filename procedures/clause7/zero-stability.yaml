# SPEC 7.3, zero stability Bs: the gyro at rest on the table, sensitive axis vertical (axis
# up). Warm up 1 h, then 15 readings Mᵤ, 5 min apart (SPEC 7.3 Decision: T = 70 min from the
# first to the last reading); Bs = s(M) / T (Bessel), the range-based figure beside it.
# The whole series is one run: a series interrupted is restarted from its zero, since the
# drift after a disturbance is not the drift at rest; the warm-up is repeated only when the
# instrument lost power (gyrocal-procedure(5), REDOING A RUN).
procedure: zero-stability
spec_clause: "7.3"
title: Zero stability (zero drift) Bs
requires: { axis: up }
parameters:
  warm_up: 1 h                # 7.3
  readings: 15                # 7.3 Decision
  interval: 5 min             # 7.3: start of one reading to the start of the next
  average: 1 s
steps:
  - check_environment:        # clause 6.2
      temperature: "20 ± 1 degC"
      temperature_drift: 1 degC/h
      humidity: 30 % .. 75 %
  - earth_rate_compensation: {}   # clause 7: compensated before calibration; recorded
  - run:
      - move_to: { angle: 0 deg, rate: $max_rate }
      - dwell: $warm_up
      - zero: [turntable, gyro]
      - sample: { item: Bs, average: $average }
      - repeat:
          count: "$readings - 1"
          steps:
            - dwell: "$interval - $average"
            - sample: { item: Bs, average: $average }
analysis:
  items: [Bs]
