# The whole clause 7 campaign, in the order a lab would run it:
#  1. 7.3 zero stability first. The gyro must complete its warm-up before any calibration
#     (clause 7), and 7.3 begins with exactly that hour, with the axis vertical and the table
#     at rest: the warm-up serves both, and Bs is measured before any motion has disturbed
#     the instrument.
#  2. 7.1/7.2 scale factor next: K converts counts to angle for everything after it.
#  3. 7.5 repeatability (7.4 ten times): its first repeat is the E of 7.4 and the 60 °/s,
#     pointing-up reference of 7.6 and 7.7, so 7.4 is not run separately.
#  4. 7.6 the other seven rates, still axis up: the 60 °/s set is reused from 7.5.
#  5. 7.7 last: re-pointing the axis (north, then east) is the one disturbance of the mount,
#     so it comes after every axis-up item; the up set is reused from 7.5.
procedure: clause7-full
spec_clause: "7"
title: Optical gyro goniometer, full calibration (clause 7)
requires: { axis: up }
steps:
  - prompt: "Mount the instrument on the table face by its chuck (sensitive plane parallel to the table), power it on and confirm"
  - check_environment:        # clause 6.2
      temperature: "20 ± 1 degC"
      temperature_drift: 1 degC/h
      humidity: 30 % .. 75 %
  - include: zero-stability.yaml
  - include: k-scale-factor.yaml
  - include: repeatability.yaml
  - include: rate-consistency.yaml
  - include: pointing-consistency.yaml
analysis:
  items: [K, Kl, Bs, E, R, Cv, Cg]
  consistency: from-reference
