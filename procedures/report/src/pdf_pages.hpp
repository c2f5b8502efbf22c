#pragma once
// The certificate's text pages: the results page (Appendix B's inner page with the identity,
// the deviations and the authorisation, 17025 7.8.2 and 7.8.4) and the budget page (Appendix
// A, the flags, the records and the Decisions used). Each may run on to further pages.

#include "gyrocal/report/certificate_data.hpp"
#include "pdf_writer.hpp"

namespace gyrocal::report::pdf {

void page_results(Writer& w, const CertificateInput& in);
void page_budget(Writer& w, const CertificateInput& in);

// Page 1's statements (pdf_statements.cpp): the deviations from the method, then the notes
// the method itself causes (flag_kind); the table of the Eᵢ with their Rᵢ at `decimals`; and
// each standard's traceability chain, then the laboratory's own statement.
void deviations_and_notes(Writer& w, const CertificateInput& in);
void points_table(Writer& w, const CertificateInput& in, int decimals);
void traceability(Writer& w, const CertificateInput& in);

}  // namespace gyrocal::report::pdf
