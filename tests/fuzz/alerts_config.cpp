// Fuzz target: gyrocald.yaml's `alerts:` section, alerts::parse_alerts, on one document parsed
// as the section's node (docs/console.md "Alerts"; gyrocald.yaml(5) KEYS): the alert kinds,
// the thresholds, the webhooks' URLs split by split_url, the commands' words. InputError (from
// the YAML reader's limits and syntax, or from the section) is its documented error channel and
// is caught; anything else is a finding. An accepted section must hold what the header
// promises: at least one webhook or command and at most 16 of each, every URL split into a host,
// a port of 1 to 65535 and a target without its fragment, every command an absolute program.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/alerts/config.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace alerts = gyrocal::alerts;
    try {
        const YAML::Node node =
            gyrocal::parse_yaml(gyrocal::fuzz::as_text(data, size), "gyrocald.yaml");
        const alerts::AlertsConfig c = alerts::parse_alerts(node, "gyrocald.yaml");
        GYROCAL_FUZZ_CHECK(!c.webhooks.empty() || !c.commands.empty());
        GYROCAL_FUZZ_CHECK(c.webhooks.size() <= alerts::kMaxWebhooks);
        GYROCAL_FUZZ_CHECK(c.commands.size() <= alerts::kMaxCommands);
        GYROCAL_FUZZ_CHECK(!c.on.empty());
        for (const auto& kind : c.on) {
            GYROCAL_FUZZ_CHECK(std::find(alerts::kAlertKinds.begin(), alerts::kAlertKinds.end(),
                                         kind) != alerts::kAlertKinds.end());
        }
        GYROCAL_FUZZ_CHECK(c.per_minute >= 1 && c.per_minute <= 60);
        for (const auto& w : c.webhooks) {
            GYROCAL_FUZZ_CHECK(w.url.size() <= alerts::kMaxUrlBytes);
            GYROCAL_FUZZ_CHECK(!w.host.empty());
            GYROCAL_FUZZ_CHECK(!w.port.empty() && w.port.size() <= 5);
            const int port = std::stoi(w.port);
            GYROCAL_FUZZ_CHECK(port >= 1 && port <= 65535);
            GYROCAL_FUZZ_CHECK(!w.target.empty() && w.target.front() == '/');
            GYROCAL_FUZZ_CHECK(w.target.find('#') == std::string::npos);
            // Splitting again what was accepted gives the same parts.
            alerts::Webhook again;
            std::string why;
            GYROCAL_FUZZ_CHECK(alerts::split_url(w.url, again, why));
            GYROCAL_FUZZ_CHECK(again.host == w.host && again.port == w.port &&
                               again.target == w.target);
        }
        for (const auto& command : c.commands) {
            GYROCAL_FUZZ_CHECK(!command.run.empty() && command.run.size() <= alerts::kMaxArgs);
            GYROCAL_FUZZ_CHECK(!command.run[0].empty() && command.run[0].front() == '/');
            for (const auto& word : command.run) {
                GYROCAL_FUZZ_CHECK(word.size() <= alerts::kMaxArgBytes);
                GYROCAL_FUZZ_CHECK(word.find('\0') == std::string::npos);
            }
        }
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
