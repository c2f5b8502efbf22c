#pragma once
// The result value of an analysis (issue 23.1): results::ResultSet built once from the
// AnalysisResult by the catalogue's rows, and the formulas of supplementary items.

#include <functional>
#include <optional>

#include "gyrocal/results/catalogue.hpp"
#include "gyrocal/results/result_set.hpp"

namespace gyrocal::analysis {

struct AnalysisResult;
struct RawDataSet;

// A supplementary item (outside the specification, SPEC Decision): its catalogue row and its
// formula, computed from the readings and the clause 7 results after them. The formula returns
// nullopt when its readings are absent (the item is then "not measured"), and throws
// InputError or std::invalid_argument for readings it cannot use.
struct SupplementaryItem {
    results::ItemDefinition row;
    std::function<std::optional<results::Measured>(const RawDataSet&, const AnalysisResult&)>
        formula;
};

// The result value of `analysis`: one ItemResult per row of results::Catalogue::appendix_b()
// then one per supplementary item, with the values, uncertainties and conformity the analysis
// found, and the table of points. Renders nothing, rounds by the rows' display rules.
results::ResultSet build_result_set(const AnalysisResult& analysis,
                                    const std::vector<results::ItemResult>& supplementary = {});

}  // namespace gyrocal::analysis
