# SPEC 7.7, pointing consistency Cg: the 7.4 runs at 60 °/s with the axis pointed up, north
# and east (north/south and east/west are alternatives; this file takes north and east);
# Cg compares each pointing's first repeat with the first repeat pointing up (Decision).
# The up set is reused from 7.4/7.5 when they ran earlier in the session (see
# rate-consistency.yaml); run alone, this file takes it. A table that cannot point its own
# axis turns each set_pointing into an operator prompt.
procedure: pointing-consistency
spec_clause: "7.7"
title: Pointing consistency Cg
steps:
  - for_each:
      var: pointing
      values: [up, north, east]
      reuse: true
      steps:
        - include:
            file: position-deviation.yaml
            parameters: { pointing: $pointing }
analysis:
  items: [E, Cg]
  consistency: from-reference
