#pragma once
// The Appendix B inner page as text: the seven items with their results and units, the
// uncertainty of E with its coverage factor, then the Appendix A budget and any flags.

#include <iosfwd>

#include "gyrocal/analysis/analyze.hpp"

namespace gyrocal::report {

void write_appendix_b_table(std::ostream& out, const analysis::AnalysisResult& result);

}  // namespace gyrocal::report
