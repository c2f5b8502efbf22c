#pragma once
// The machine-readable results (the `gyrocal analyze --json` object, and the core of
// results.json). Unrounded figures throughout; the reported (rounded) uncertainty beside them.
// An item whose readings are absent is null, never zero. `items` renders the result value
// (AnalysisResult::results, issue 23.1): every catalogue item, supplementary ones included,
// with its names, value, reported U, k and statement as every output prints it; `points` the
// Eᵢ and Rᵢ of each calibration point. Nothing is computed here.

#include <nlohmann/json_fwd.hpp>

#include "gyrocal/analysis/analyze.hpp"

namespace gyrocal::report {

nlohmann::ordered_json results_json(const analysis::AnalysisResult& result);

}  // namespace gyrocal::report
