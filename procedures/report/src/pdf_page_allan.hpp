#pragma once
// The certificate's supplementary page of the Allan deviation (issue 27): outside the
// specification, drawn only when the analysis has a static record's Allan deviation.

#include "gyrocal/report/certificate_data.hpp"
#include "pdf_writer.hpp"

namespace gyrocal::report::pdf {

// The log-log plot of σ(τ) with its 68 % interval bars and the slope method's fitted lines,
// then the table of the noise terms. Precondition: in.result->allan is set.
void page_allan(Writer& w, const CertificateInput& in);

}  // namespace gyrocal::report::pdf
