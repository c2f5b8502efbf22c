# The short procedure of issues 10 and 16 ("What it must show"): three moves, three readings,
# for a station on the real clock. One run in the cumulative-stepping variant of 7.4 (SPEC 7.1
# "Reading of the table"): both readings zeroed where the table stands, then 0→30°, 30→60°,
# 60→90° at 60 °/s, each reading its gyro Mᵢ and table Sᵢ after a 2 s settle.
#
# Station time (the dry run's estimate, `gyrocal validate`): each 30° move at 60 °/s with
# 120 °/s² is exactly a triangle-free trapezoid, 30/60 + 60/120 = 1 s; then 2 s of settle and
# a 1 s window: 3 × (1 + 2 + 1) = 12 s.
procedure: short-real-clock
spec_clause: "7.4"
title: Three moves, three readings (real clock)
steps:
  - run:
      - zero: [turntable, gyro]
      - move_to: { angle: 30 deg, rate: 60 deg/s, max_time: 2.5 s }
      - settle: 2 s
      - sample: { item: E, point: 30 deg, average: 1 s, max_delay: 0.5 min }
      - move_to: { angle: 60 deg, rate: 60 deg/s, max_time: 2.5 s }
      - settle: 2 s
      - sample: { item: E, point: 60 deg, average: 1 s, max_delay: 0.5 min }
      - move_to: { angle: 90 deg, rate: 60 deg/s, max_time: 2.5 s }
      - settle: 2 s
      - sample: { item: E, point: 90 deg, average: 1 s, max_delay: 0.5 min }
analysis:
  items: [E]
