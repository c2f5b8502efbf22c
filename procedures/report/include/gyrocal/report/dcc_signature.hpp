#pragma once
// The issued DCC's enveloped XML signature (issue 30 item 3; docs/certificate.md "The signed
// DCC"): a `ds:Signature` as the last child of `dcc:digitalCalibrationCertificate`, where dcc.xsd
// allows it (after `dcc:document`), made with libxmlsec1 (OpenSSL backend): RSA-SHA256 over one
// reference to the whole document (URI ""), with the enveloped-signature transform then exclusive
// c14n, the laboratory's X.509 certificate in `ds:KeyInfo`. So `xmlsec1 --verify` and `gyrocal
// verify --dcc` both accept it, and both refuse it after any change of a byte it covers.
//
// libxmlsec1 is initialised once per process (xmlSecInit, the crypto library and its app
// layer), on first use; every function may be called from any thread, one call at a time.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "gyrocal/api/result.hpp"

namespace gyrocal::report {

// The DCC `xml` with its signature added, by the RSA key `key_pem` whose X.509 certificate is
// `cert_pem` (both PEM). Errc::invalid_argument for XML that does not parse or a key that does not
// load; the DCC is returned unchanged by no path.
Result<std::string> sign_dcc(std::string_view xml, const std::filesystem::path& key_pem,
                             const std::filesystem::path& cert_pem);

// Who signed a DCC that verifies.
struct DccSigner {
    std::string subject;         // the signing certificate's subject, "CN=…, O=…"
    bool trusted_given = false;  // verified against a certificate given, not the one embedded
};
// Verifies the DCC's signature: with `trusted_cert_pem`, the signing certificate must be that one
// (or be issued by it); without, the certificate the DCC carries is taken as it is, and the result
// says so. Errc::invalid_argument naming why it fails (no signature, a digest or the signature
// that does not match, a certificate not trusted).
Result<DccSigner> verify_dcc(std::string_view xml,
                             const std::optional<std::filesystem::path>& trusted_cert_pem);

// The laboratory's DCC key (gyrocal key create --dcc): an RSA 3072 key written to `key_pem` (mode
// 0600, O_EXCL: never overwritten) and its self-signed X.509 certificate (SHA-256, 10 years,
// subject CN=`common_name`) to `cert_pem`.
Result<void> create_dcc_key(const std::filesystem::path& key_pem,
                            const std::filesystem::path& cert_pem, const std::string& common_name);

}  // namespace gyrocal::report
