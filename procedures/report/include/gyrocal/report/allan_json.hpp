#pragma once
// The Allan-deviation analysis (issue 27, supplementary: outside the specification) as JSON, one
// shape for `gyrocal allan --json` and results.json's "allan":
//
//   {"tau_s": [...], "adev_deg_h": [...], "ci68_low_deg_h": [...], "ci68_high_deg_h": [...],
//    "n_terms": [...], "noise": {"quantization_arcsec": .., "arw_deg_sqrt_h": ..,
//    "bias_instability_deg_h": .., "rrw_deg_h_sqrt_h": .., "rate_ramp_deg_h2": ..},
//    "noise_u": {the same keys: each coefficient's standard uncertainty from the fit}}
//
// null where a coefficient is not resolved (its slope is absent from the record).

#include <nlohmann/json.hpp>

#include "gyrocal/metrology/allan.hpp"

namespace gyrocal::report {

nlohmann::ordered_json allan_json(const metrology::AllanAnalysis& analysis);

}  // namespace gyrocal::report
