#pragma once
// The certificate for machines: a PTB Digital Calibration Certificate, DCC 3.2.1
// (https://ptb.de/dcc/v3.2.1/), with its quantities in D-SI 2.1.0 (https://ptb.de/si/v2.1.0/).
// It states what the PDF states (certificate_pdf.hpp), from the same CertificateInput, and
// carries the PDF itself, base64, as its dcc:document. data/dcc/ holds the schemas it is
// valid against (installed to share/gyrocal/dcc; docs/certificate.md "Digital Calibration
// Certificate").
//
// A pure function: no I/O, no clock; the same input gives the same bytes. Any thread.

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>

#include "gyrocal/report/certificate_data.hpp"

namespace gyrocal::report {

// A field the DCC cannot carry. Text that is not UTF-8, or that holds a character XML 1.0
// forbids or a control character (U+0000–U+001F other than tab, line feed and carriage
// return; U+007F–U+009F), is refused, not replaced: a certificate whose customer name was
// silently altered states something nobody wrote. Also refused: a date that is not
// YYYY-MM-DD, a result that is not a finite number, no analysis result. `field()` names the
// input ("customer.name", "identity.calibration_first").
class DccError : public std::invalid_argument {
  public:
    DccError(std::string field, const std::string& what)
        : std::invalid_argument("DCC: " + field + ": " + what), field_(std::move(field)) {}
    const std::string& field() const { return field_; }

  private:
    std::string field_;
};

// The DCC of `in` as a UTF-8 XML document, `pdf` (the certificate's PDF bytes) embedded as
// certificate.pdf; an empty `pdf` leaves dcc:document out. An item that was not measured is
// left out of the results. Throws DccError as above.
std::string dcc_xml(const CertificateInput& in, std::span<const std::uint8_t> pdf);

// The D-SI unit of each item (D-SI 2.1.0 unit syntax: the SI brochure's units as LaTeX-like
// macros, products by juxtaposition, powers by \tothe{n}; D-SI has no \per).
// K is counts per degree; a count is a number (dimension one), so its unit is per degree.
inline constexpr const char* kDsiScaleFactorUnit = "\\degree\\tothe{-1}";  // K
inline constexpr const char* kDsiPercent = "\\percent";                    // Kl, Cv, Cg, humidity
inline constexpr const char* kDsiRateUnit = "\\degree\\hour\\tothe{-1}";   // Bs
inline constexpr const char* kDsiArcsecond = "\\arcsecond";                // E, Eᵢ, R, the budget
inline constexpr const char* kDsiDegree = "\\degree";                      // calibration points
inline constexpr const char* kDsiCelsius = "\\degreeCelsius";              // temperature

}  // namespace gyrocal::report
