#pragma once
// gyrocald.yaml's `alerts:` section (docs/console.md "Alerts"): which events alert, the thresholds
// of the two alerts the daemon raises itself (a prompt waiting, a stall), the rate limit, and where
// an alert goes (webhooks, commands). Parsed once with the rest of the configuration; every error
// is an InputError at file:line:column.

#include <cstddef>
#include <set>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace gyrocal::alerts {

// The kinds an `on:` list may name, in the order of docs/console.md "Alerts".
inline const std::vector<std::string> kAlertKinds = {"suspended", "resumed", "fault", "broken",
                                                     "finished",  "prompt",  "stall"};
inline constexpr std::size_t kMaxWebhooks = 16;
inline constexpr std::size_t kMaxCommands = 16;
inline constexpr std::size_t kMaxUrlBytes = 2048;
inline constexpr std::size_t kMaxArgs = 64;
inline constexpr std::size_t kMaxArgBytes = 4096;

// One webhook: an HTTP/1.1 POST of the alert's JSON to `url` (http:// only: docs/console.md
// "Alerts").
struct Webhook {
    std::string url;         // as written
    std::string host;        // a name, an IPv4 address, or an IPv6 address without its brackets
    std::string port;        // "80" unless the URL names one
    std::string target;      // the path and query, "/" at least
    double timeout_s = 5.0;  // one attempt: resolve, connect, send, answer
};

// One command: argv[0] an absolute path, run without a shell.
struct Command {
    std::vector<std::string> run;
    double timeout_s = 10.0;  // then its process group is killed
};

struct AlertsConfig {
    std::set<std::string> on{kAlertKinds.begin(), kAlertKinds.end()};
    double prompt_after_min = 10.0;  // a prompt unanswered this long alerts once
    double stall_after_min = 15.0;   // a running session without a reading this long alerts once
    std::size_t per_minute = 5;      // alerts of one session in any 60 s, summaries included
    std::vector<Webhook> webhooks;
    std::vector<Command> commands;
};

// Parses the `alerts:` node of `file`. Unknown and duplicate keys, values out of bounds, more
// than 16 webhooks or commands, an https:// or malformed URL, a relative program: InputError
// with every problem at file:line:column.
AlertsConfig parse_alerts(const YAML::Node& node, const std::string& file);

// "http://HOST[:PORT][/PATH]" split into w's host, port and target; false (and `why`) if it is
// not such a URL.
bool split_url(const std::string& url, Webhook& w, std::string& why);

}  // namespace gyrocal::alerts
