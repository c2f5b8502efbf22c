# The short campaign of the committed capture (docs/simulator.md "Record and replay"): 7.1's K and Kl on
# three stops instead of six, with short settles and rests, so that one recording on the real
# clock takes about ten seconds. Each run: back to 0°, zero both, 0 → stop at 60 °/s, settle,
# one reading of five triggers (0.5 s), rest.
procedure: k-short
spec_clause: "7.1"
title: Scale factor K and linearity Kl, three stops (capture replay)
requires: { axis: up }
parameters:
  rate: 60 deg/s
  return_rate: $max_rate
  settle: 0.5 s
  average: 0.5 s
  rest: 0.5 s
steps:
  - for_each:
      var: stop
      values: [30 deg, 60 deg, 90 deg]
      run:
        - move_to: { angle: 0 deg, rate: $return_rate }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: $rate, max_time: "2 s + $stop / $rate" }
        - settle: $settle
        - sample: { item: K, point: $stop, average: $average }
        - dwell: $rest
  - move_to: { angle: 0 deg, rate: $return_rate }
analysis:
  items: [K, Kl]
