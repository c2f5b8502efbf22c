// `gyrocal key create [--out PATH]` and `gyrocal key show [PATH]` (issue 30 item 2; docs/
// certificate.md "The records' integrity"): the station's Ed25519 key, which signs every chain
// head of the journal. create never overwrites a key (O_EXCL); show prints the fingerprint that
// every certificate and DCC carries, SHA-256 of the raw public key.

#include <filesystem>
#include <ostream>
#include <system_error>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/journal/station_key.hpp"

namespace gyrocal::cli {

int key_create_command(const KeyArgs& a, std::ostream& out, std::ostream& err) {
    auto key = journal::StationKey::create(a.file);
    if (!key) {
        err << "gyrocal key create: " << key.error().message << "\n";
        return kExitFailure;
    }
    out << a.file << ": station key made (mode 0600); its public key is " << a.file << ".pub\n"
        << journal::grouped_fingerprint(key.value().fingerprint()) << "\n";
    return kExitOk;
}

int key_show_command(const KeyArgs& a, std::ostream& out, std::ostream& err) {
    // The public half beside the key needs no access to the private one.
    const std::filesystem::path pub = a.file + ".pub";
    std::error_code ec;
    const auto key = journal::load_public_key(
        std::filesystem::exists(pub, ec) ? pub : std::filesystem::path{a.file});
    if (!key) {
        err << "gyrocal key show: " << key.error().message << "\n";
        return kExitFailure;
    }
    out << journal::grouped_fingerprint(journal::key_fingerprint(key.value())) << "\n";
    return kExitOk;
}

}  // namespace gyrocal::cli
