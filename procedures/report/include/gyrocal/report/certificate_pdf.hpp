#pragma once
// The calibration certificate as a PDF (A4, drawn with cairo): the Appendix B inner page with
// the identity, conditions and standards of the session; the Appendix A budget with the flags
// and the Decisions used; then the plots (E with ±U bars, Rᵢ, the Bs series, Cv and Cg per
// point). Figures follow the rules of the Appendix B text table: U and its components rounded
// up to two significant digits (components and deviations at u_c's resolution).
//
// Layout: page 1 the inner page, page 2 the budget, then one page per three plots present
// (E, R, Bs, Cv, Cg in that order; a plot whose data is absent is left out).

#include <cstdint>
#include <filesystem>
#include <vector>

#include "gyrocal/api/result.hpp"
#include "gyrocal/report/certificate_data.hpp"

namespace gyrocal::report {

// Pages the certificate for `result` has: the results page, the budget page and as many
// pages as its text runs on to (flags, records), then ⌈plots / 3⌉, the plots being E, R, Bs
// (needs raw Bs readings), Cv and Cg (need raw readings) when present. Measured by drawing.
int certificate_page_count(const CertificateInput& in);

// The certificate's PDF, in memory. Errc::invalid_state without a result; Errc::io when cairo
// fails. Any thread: the drawings of a process take turns (cairo's font caches are shared).
Result<std::vector<std::uint8_t>> render_certificate_pdf(const CertificateInput& in);

// render_certificate_pdf, then written atomically (write_file_atomically: ".NAME.tmp" beside it,
// fsync, rename), so a failure leaves neither a half-written certificate nor the temporary.
// Errc::io naming the file when it cannot be written.
Result<void> write_certificate_pdf(const CertificateInput& in, const std::filesystem::path& file);

}  // namespace gyrocal::report
