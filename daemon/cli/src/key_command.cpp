// `gyrocal key create [--out PATH] [--dcc]`, `gyrocal key show [PATH]` and `gyrocal verify --dcc
// FILE [--cert PEM]` (issue 30 items 2 and 3; docs/
// certificate.md "The records' integrity"): the station's Ed25519 key, which signs every chain
// head of the journal. create never overwrites a key (O_EXCL); show prints the fingerprint that
// every certificate and DCC carries, SHA-256 of the raw public key.

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <sstream>
#include <system_error>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/journal/station_key.hpp"
#include "gyrocal/report/dcc_signature.hpp"

namespace gyrocal::cli {

namespace {

// A DCC is a few MB at most (its PDF inside): read whole.
std::string read_small_file(const std::string& file, std::string& why) {
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        why = std::strerror(errno);
        return {};
    }
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

}  // namespace

int key_create_command(const KeyArgs& a, std::ostream& out, std::ostream& err) {
    if (a.dcc) {
        // Issue 30 item 3: the laboratory's key for the issued DCC's XML signature.
        const std::string file = a.file.empty() ? kDefaultDccKey : a.file;
        if (auto r = report::create_dcc_key(file, file + ".crt", a.name); !r) {
            err << "gyrocal key create --dcc: " << r.error().message << "\n";
            return kExitFailure;
        }
        out << file << ": DCC key made (RSA 3072, mode 0600); its self-signed certificate is "
            << file << ".crt (CN=" << a.name << ")\n";
        return kExitOk;
    }
    const std::string path = a.file.empty() ? kDefaultStationKey : a.file;
    auto key = journal::StationKey::create(path);
    if (!key) {
        err << "gyrocal key create: " << key.error().message << "\n";
        return kExitFailure;
    }
    out << path << ": station key made (mode 0600); its public key is " << path << ".pub\n"
        << journal::grouped_fingerprint(key.value().fingerprint()) << "\n";
    return kExitOk;
}

int key_show_command(const KeyArgs& a, std::ostream& out, std::ostream& err) {
    // The public half beside the key needs no access to the private one.
    const std::string file = a.file.empty() ? kDefaultStationKey : a.file;
    const std::filesystem::path pub = file + ".pub";
    std::error_code ec;
    const auto key = journal::load_public_key(
        std::filesystem::exists(pub, ec) ? pub : std::filesystem::path{file});
    if (!key) {
        err << "gyrocal key show: " << key.error().message << "\n";
        return kExitFailure;
    }
    out << journal::grouped_fingerprint(journal::key_fingerprint(key.value())) << "\n";
    return kExitOk;
}

int verify_dcc_command(const VerifyArgs& a, std::ostream& out, std::ostream& err) {
    std::string why;
    const std::string xml = read_small_file(*a.dcc, why);
    if (!why.empty()) {
        err << "gyrocal verify --dcc: " << *a.dcc << ": " << why << "\n";
        return kExitFailure;
    }
    std::optional<std::filesystem::path> cert;
    if (a.cert) {
        cert = *a.cert;
    }
    const auto signer = report::verify_dcc(xml, cert);
    if (!signer) {
        out << *a.dcc << ": " << signer.error().message << "\n";
        return kExitFailure;
    }
    out << *a.dcc << ": signature verified; signed by " << signer.value().subject
        << (signer.value().trusted_given ? ", the certificate given (" + *a.cert + ")"
                                         : std::string{", the certificate the DCC carries (give "
                                                       "--cert to trust only the laboratory's)"})
        << "\n";
    return kExitOk;
}

}  // namespace gyrocal::cli
