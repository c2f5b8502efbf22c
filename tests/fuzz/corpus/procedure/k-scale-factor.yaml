# SPEC 7.1 and 7.2, scale factor K and its linearity Kl: axis vertical, 60 °/s, six runs
# 0→60°, 0→120°, …, 0→360°. Reading of the table (SPEC 7.1 Decision): each run is one move
# from 0° to its stop, so the table returns to 0° and both readings are zeroed at the start
# of every run. Max rotation time per the table: ≤ 3 s, 4 s, … 8 s, i.e. 2 s + θ / 60 °/s.
# After each stop the table rests 60 s. The count Cᵢ is read at the stop: Kᵢ = Cᵢ / θᵢ,
# K = mean Kᵢ (Decision), Kl = (max Kᵢ − min Kᵢ) / K; the Earth-rate correction of the
# analysis uses the time from the zero to the count, which the runner records.
procedure: k-scale-factor
spec_clause: "7.1"
title: Scale factor K and scale-factor linearity Kl
requires: { axis: up }
parameters:
  rate: 60 deg/s              # 7.1
  return_rate: $max_rate      # quick return to 0° between runs
  settle: 2 s
  average: 1 s
  rest: 60 s                  # 7.1: rest 60 s after each stop
steps:
  - for_each:
      var: stop
      values: [60 deg, 120 deg, 180 deg, 240 deg, 300 deg, 360 deg]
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
