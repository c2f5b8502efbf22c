#pragma once
// The calibration certificate as a PDF (A4, drawn with cairo): the Appendix B inner page with
// the identity, conditions and standards of the session; the Appendix A budget with the flags
// and the Decisions used; then the plots (E with ±U bars, Rᵢ, the Bs series, Cv and Cg per
// point). Figures follow the rules of the Appendix B text table: U and its components rounded
// up to two significant digits (components and deviations at u_c's resolution).
//
// Layout: page 1 the inner page, page 2 the budget, then one page per three plots present
// (E, R, Bs, Cv, Cg in that order; a plot whose data is absent is left out).

#include <filesystem>

#include "gyrocal/api/result.hpp"
#include "gyrocal/report/certificate_data.hpp"

namespace gyrocal::report {

// Pages the certificate for `result` has: the results page, the budget page and as many
// pages as its text runs on to (flags, records), then ⌈plots / 3⌉, the plots being E, R, Bs
// (needs raw Bs readings), Cv and Cg (need raw readings) when present. Measured by drawing.
int certificate_page_count(const CertificateInput& in);

// Writes the certificate to `file`, atomically: it is drawn into ".NAME.tmp" beside it, then
// renamed over it, so a failure leaves neither a half-written certificate nor the temporary.
// Errc::io naming the file when it cannot be written; Errc::invalid_state without a result.
Result<void> write_certificate_pdf(const CertificateInput& in, const std::filesystem::path& file);

}  // namespace gyrocal::report
