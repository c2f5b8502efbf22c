procedure: tiny
spec_clause: "7.3"
title: two Bs readings
parameters: { n: 2 }
steps:
  - zero: [turntable, gyro]
  - repeat: { count: $n, var: i, run: [ { dwell: 1 s }, { sample: { item: Bs } } ] }
  - move_to: { angle: 90 deg, rate: $max_rate / 2 }
analysis:
  items: [Bs]
