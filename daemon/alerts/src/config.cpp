#include "gyrocal/alerts/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::alerts {

namespace {

bool printable_ascii(const std::string& s) {
    return std::all_of(s.begin(), s.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u > 0x20 && u < 0x7f;
    });
}

// A sequence's entries, or a diagnostic (and nothing) when the node is not a sequence.
std::vector<YAML::Node> sequence(const YAML::Node& node, const std::string& field,
                                 const std::string& file, DiagnosticSink& sink,
                                 const std::string& what) {
    if (!node.IsSequence()) {
        sink.add(yaml_location(file, node.Mark()), field, "expected a list of " + what);
        return {};
    }
    return {node.begin(), node.end()};
}

void read_on(const YAML::Node& node, const std::string& file, DiagnosticSink& sink,
             std::set<std::string>& out) {
    const std::string field = "alerts.on";
    const auto items = sequence(node, field, file, sink, "alert kinds");
    if (node.IsSequence() && items.empty()) {
        sink.add(yaml_location(file, node.Mark()), field,
                 "an empty list would alert nothing: leave out `alerts:` instead");
        return;
    }
    std::string allowed;
    for (const auto& k : kAlertKinds) {
        allowed += (allowed.empty() ? "" : ", ") + k;
    }
    std::set<std::string> seen;
    for (const auto& item : items) {
        if (!item.IsScalar() ||
            std::find(kAlertKinds.begin(), kAlertKinds.end(), item.Scalar()) == kAlertKinds.end()) {
            sink.add(yaml_location(file, item.Mark()), field,
                     "unknown alert kind '" + (item.IsScalar() ? item.Scalar() : "") +
                         "' (expected one of: " + allowed + ")");
        } else if (!seen.insert(item.Scalar()).second) {
            sink.add(yaml_location(file, item.Mark()), field,
                     "'" + item.Scalar() + "' is listed twice");
        }
    }
    if (node.IsSequence()) {
        out = seen;
    }
}

void read_webhooks(const YAML::Node& node, const std::string& file, DiagnosticSink& sink,
                   std::vector<Webhook>& out) {
    const auto items = sequence(node, "alerts.webhooks", file, sink, "{ url, timeout_s }");
    if (items.size() > kMaxWebhooks) {
        sink.add(
            yaml_location(file, node.Mark()), "alerts.webhooks",
            std::to_string(items.size()) + " webhooks: at most " + std::to_string(kMaxWebhooks));
        return;
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
        const std::string prefix = "alerts.webhooks[" + std::to_string(i) + "]";
        YamlMapReader e(items[i], prefix, file, sink);
        if (!e.valid()) {
            continue;
        }
        Webhook w;
        if (const auto v = e.number("timeout_s", 0.1, 300.0)) {
            w.timeout_s = *v;
        }
        if (const auto url = e.string("url")) {
            std::string why;
            if (url->size() > kMaxUrlBytes) {
                e.error("url", "longer than " + std::to_string(kMaxUrlBytes) + " bytes");
            } else if (!split_url(*url, w, why)) {
                e.error("url", why);
            } else {
                out.push_back(w);
            }
        } else if (!e.has("url")) {
            e.error("url", "'url' is required");
        }
        e.reject_unknown();
    }
}

void read_commands(const YAML::Node& node, const std::string& file, DiagnosticSink& sink,
                   std::vector<Command>& out) {
    const auto items = sequence(node, "alerts.commands", file, sink, "{ run, timeout_s }");
    if (items.size() > kMaxCommands) {
        sink.add(
            yaml_location(file, node.Mark()), "alerts.commands",
            std::to_string(items.size()) + " commands: at most " + std::to_string(kMaxCommands));
        return;
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
        const std::string prefix = "alerts.commands[" + std::to_string(i) + "]";
        YamlMapReader e(items[i], prefix, file, sink);
        if (!e.valid()) {
            continue;
        }
        Command c;
        if (const auto v = e.number("timeout_s", 0.1, 3600.0)) {
            c.timeout_s = *v;
        }
        e.skip("run");
        if (!e.has("run")) {
            e.error("run", "'run' is required: the program and its arguments, as a list");
        } else {
            const YAML::Node run = items[i]["run"];
            const auto args = sequence(run, prefix + ".run", file, sink,
                                       "the program (an absolute path) and its arguments");
            bool ok = run.IsSequence();
            if (ok && (args.empty() || args.size() > kMaxArgs)) {
                sink.add(yaml_location(file, run.Mark()), prefix + ".run",
                         "expected 1 to " + std::to_string(kMaxArgs) + " words");
                ok = false;
            }
            for (const auto& a : args) {
                if (!a.IsScalar()) {
                    sink.add(yaml_location(file, a.Mark()), prefix + ".run", "expected a word");
                    ok = false;
                } else if (a.Scalar().size() > kMaxArgBytes ||
                           a.Scalar().find('\0') != std::string::npos) {
                    sink.add(yaml_location(file, a.Mark()), prefix + ".run",
                             "a word is at most " + std::to_string(kMaxArgBytes) +
                                 " bytes, without NUL");
                    ok = false;
                } else {
                    c.run.push_back(a.Scalar());
                }
            }
            // No shell and no PATH search (docs/console.md "Alerts"): what runs is what is written.
            if (ok && (c.run[0].empty() || c.run[0].front() != '/')) {
                sink.add(yaml_location(file, args[0].Mark()), prefix + ".run",
                         "the program must be an absolute path (it runs without a shell or "
                         "PATH), got '" +
                             c.run[0] + "'");
                ok = false;
            }
            if (ok) {
                out.push_back(c);
            }
        }
        e.reject_unknown();
    }
}

}  // namespace

bool split_url(const std::string& url, Webhook& w, std::string& why) {
    w.url = url;
    if (!printable_ascii(url)) {
        why = "a URL is printable ASCII without spaces";
        return false;
    }
    if (url.rfind("https://", 0) == 0) {
        why =
            "https:// webhooks are not supported yet: use http:// (e.g. to a relay on "
            "127.0.0.1)";
        return false;
    }
    constexpr std::string_view scheme = "http://";
    if (url.rfind(scheme, 0) != 0) {
        why = "expected http://HOST[:PORT][/PATH], got '" + url + "'";
        return false;
    }
    const std::string rest = url.substr(scheme.size());
    const std::size_t slash = rest.find_first_of("/?#");
    std::string authority = rest.substr(0, slash);
    w.target = slash == std::string::npos ? "/" : rest.substr(slash);
    if (w.target.front() != '/') {
        w.target.insert(0, "/");
    }
    if (const auto hash = w.target.find('#'); hash != std::string::npos) {
        w.target.erase(hash);  // a fragment never goes to the server
    }
    if (authority.find('@') != std::string::npos) {
        why = "a URL with user information is refused (it would be logged)";
        return false;
    }
    std::string port;
    if (!authority.empty() && authority.front() == '[') {
        const std::size_t close = authority.find(']');
        if (close == std::string::npos) {
            why = "an IPv6 host without its closing ']'";
            return false;
        }
        w.host = authority.substr(1, close - 1);
        const std::string after = authority.substr(close + 1);
        if (!after.empty()) {
            if (after.front() != ':') {
                why = "expected ':PORT' after the IPv6 host";
                return false;
            }
            port = after.substr(1);
        }
    } else {
        const std::size_t colon = authority.rfind(':');
        w.host = authority.substr(0, colon);
        if (colon != std::string::npos) {
            port = authority.substr(colon + 1);
        }
    }
    if (w.host.empty()) {
        why = "the URL names no host";
        return false;
    }
    if (port.empty()) {
        port = "80";
    }
    if (port.size() > 5 ||
        !std::all_of(port.begin(), port.end(),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }) ||
        std::stoi(port) < 1 || std::stoi(port) > 65535) {
        why = "the port must be 1 to 65535, got '" + port + "'";
        return false;
    }
    w.port = port;
    return true;
}

AlertsConfig parse_alerts(const YAML::Node& node, const std::string& file) {
    DiagnosticSink sink;
    AlertsConfig c;
    YamlMapReader r(node, "alerts", file, sink);
    if (r.valid() && !node.IsMap()) {
        sink.add(yaml_location(file, node.Mark()), "alerts",
                 "expected a mapping (webhooks:, commands:, ...)");
    }
    if (r.valid() && node.IsMap()) {
        if (const auto v = r.number("prompt_after_min", 0.1, 10080.0)) {
            c.prompt_after_min = *v;
        }
        if (const auto v = r.number("stall_after_min", 0.1, 10080.0)) {
            c.stall_after_min = *v;
        }
        if (const auto v = r.integer("per_minute", 1, 60)) {
            c.per_minute = static_cast<std::size_t>(*v);
        }
        for (const char* key : {"on", "webhooks", "commands"}) {
            r.skip(key);
        }
        if (node["on"].IsDefined()) {
            read_on(node["on"], file, sink, c.on);
        }
        if (node["webhooks"].IsDefined()) {
            read_webhooks(node["webhooks"], file, sink, c.webhooks);
        }
        if (node["commands"].IsDefined()) {
            read_commands(node["commands"], file, sink, c.commands);
        }
        if (sink.empty() && c.webhooks.empty() && c.commands.empty()) {
            sink.add(yaml_location(file, node.Mark()), "alerts",
                     "alerts: needs at least one webhook or command");
        }
        r.reject_unknown();
    }
    sink.throw_if_any();
    return c;
}

}  // namespace gyrocal::alerts
