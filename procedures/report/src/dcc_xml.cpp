#include "gyrocal/report/dcc_xml.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <utility>

#include "dcc_writer.hpp"
#include "gyrocal/api/base64.hpp"

namespace gyrocal::report {

namespace {

using dcc::Doc;
using dcc::label;
using dcc::Xml;

void document(Doc& d, std::span<const std::uint8_t> pdf) {
    if (pdf.empty()) {
        return;
    }
    d.x.open("dcc:document");
    label(d, "dcc:name", {"校准证书", "calibration certificate"});
    d.x.leaf("dcc:fileName", "fileName", "certificate.pdf");
    d.x.leaf("dcc:mimeType", "mimeType", "application/pdf");
    d.x.leaf("dcc:dataBase64", "pdf", encode_base64(pdf));
    d.x.close();
}

}  // namespace

std::string dcc_xml(const CertificateInput& in, std::span<const std::uint8_t> pdf) {
    if (in.result == nullptr) {
        throw DccError("result", "a certificate needs the analysis results");
    }
    Doc d{Xml{}, in, dcc::langs_of(in.language)};
    d.x.open("dcc:digitalCalibrationCertificate",
             " xmlns:dcc=\"https://ptb.de/dcc\" xmlns:si=\"https://ptb.de/si\""
             " schemaVersion=\"3.2.1\"");
    dcc::administrative_data(d);
    dcc::measurement_results(d);
    document(d, pdf);
    d.x.close();
    return std::move(d.x).take();
}

}  // namespace gyrocal::report
