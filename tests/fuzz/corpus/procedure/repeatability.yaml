# SPEC 7.5, repeatability R: 7.4 repeated ten times, Eᵢ,ⱼ for i = 1…12 points, j = 1…10
# repeats; Rᵢ = s(Eᵢ,₁…Eᵢ,₁₀), R = max Rᵢ. E (7.4) is the first repeat (Decision "Which
# readings feed which item"), so this file also gives E.
procedure: repeatability
spec_clause: "7.5"
title: Angular position repeatability R
requires: { axis: up }
parameters:
  repeats: 10                 # 7.5
steps:
  - repeat:
      count: $repeats
      var: repeat             # the repeat label of every reading (1 … 10)
      steps:
        - include: position-deviation.yaml
analysis:
  items: [E, R]
