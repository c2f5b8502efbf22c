# Supplementary, outside the specification (issue 27): the static record for the Allan
# deviation after IEEE Std 952 Annex C and IEEE Std 647. The gyro at rest, sensitive axis
# vertical (axis up), after 7.3's warm-up of 1 h: its counts streamed at 100 Hz for 2 h and
# journalled in chained chunks. Not part of clause7/full.yaml. A record cut by a crash or a
# pause resumes as a new segment for what is left of the 2 h; static.csv and the analysis take
# the longest segment (gyrocal-procedure(5), static_record).
procedure: allan
spec_clause: supplementary
title: Static record for the Allan deviation (supplementary, outside the specification)
requires: { axis: up }
parameters:
  warm_up: 1 h                # as 7.3's
  duration: 2 h
  rate_hz: 100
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
      - static_record: { duration: $duration, rate_hz: $rate_hz }
