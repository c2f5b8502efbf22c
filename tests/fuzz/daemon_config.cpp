// Fuzz target: the daemon's own configuration, daemon::load_daemon_config, on one gyrocald.yaml's
// text written as a file (gyrocald.yaml(5)), next to a copy of config/laboratory.yaml for its
// `laboratory:` key to name: the required paths, the socket's length, every bounded number, the
// clients:, http: (listen, tls, allow), log: and suspenders: sections and the alerts: section
// handed to alerts::parse_alerts. InputError is its documented error channel and is caught;
// anything else is a finding. An accepted file must hold what gyrocald.yaml(5) promises: the
// paths absolute, the socket's path within sun_path, one client's queue within the total, the
// suspenders' bands wider than twice their hysteresis, each allowed network a prefix within its
// family's width.

#include <sys/un.h>

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/file_io.hpp"
#include "gyrocal/daemon/config.hpp"

namespace {

// The prefix length after the '/', read here on its own (not by Boost, which valid_network
// uses): the width a network of this text really has.
void check_network(const std::string& text) {
    const auto slash = text.find('/');
    GYROCAL_FUZZ_CHECK(slash != std::string::npos);
    const std::string_view digits = std::string_view{text}.substr(slash + 1);
    unsigned long long prefix = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), prefix);
    GYROCAL_FUZZ_CHECK(ec == std::errc{} && end == digits.data() + digits.size());
    const bool v6 = text.substr(0, slash).find(':') != std::string::npos;
    GYROCAL_FUZZ_CHECK(prefix <= (v6 ? 128U : 32U));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const gyrocal::fuzz::ScratchDir scratch{"daemon_config"};
    static const bool laboratory_written = [] {
        scratch.write("laboratory.yaml",
                      gyrocal::read_text_file(GYROCAL_SOURCE_DIR "/config/laboratory.yaml",
                                              std::size_t{1} << 20, "the example laboratory"));
        return true;
    }();
    GYROCAL_FUZZ_CHECK(laboratory_written);
    const auto file = scratch.write("gyrocald.yaml", gyrocal::fuzz::as_text(data, size));
    try {
        const auto c = gyrocal::daemon::load_daemon_config(file);
        for (const auto* p : {&c.socket, &c.database, &c.stations, &c.procedures}) {
            GYROCAL_FUZZ_CHECK(p->is_absolute());
        }
        GYROCAL_FUZZ_CHECK(c.socket.native().size() < sizeof(sockaddr_un::sun_path));
        GYROCAL_FUZZ_CHECK(c.clients.reply_queue_bytes <= c.clients.total_reply_bytes);
        const auto& l = c.suspenders;
        GYROCAL_FUZZ_CHECK(l.temperature_low_c + 2 * l.temperature_hysteresis_c <
                           l.temperature_high_c);
        GYROCAL_FUZZ_CHECK(l.drift_hysteresis_c_h < l.max_drift_c_h);
        GYROCAL_FUZZ_CHECK(l.humidity_low_pct + 2 * l.humidity_hysteresis_pct <
                           l.humidity_high_pct);
        GYROCAL_FUZZ_CHECK(c.log.sink != "file" || !c.log.file.empty());
        if (c.http) {
            GYROCAL_FUZZ_CHECK(!c.http->host.empty());
            for (const auto& network : c.http->allow) {
                check_network(network);
            }
        }
        if (c.alerts) {
            GYROCAL_FUZZ_CHECK(!c.alerts->webhooks.empty() || !c.alerts->commands.empty());
        }
        if (c.laboratory) {
            GYROCAL_FUZZ_CHECK(!c.laboratory->identity.name.empty());
        }
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
