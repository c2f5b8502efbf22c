// `gyrocal probe STATION DEVICE [--raw]` (issue 28.5, docs/connecting.md "Probe"): commissioning
// a protocol-file device. Opens DEVICE of the station file with its protocol file and runs each
// operation once — identify, the init sequence, status, position, a small move and back, stop —
// printing what was sent, what came back and how it parsed. Against a wrong protocol file it
// stops at the first operation whose reply does not parse and names it with the bytes. `--raw`
// is a line terminal: each line typed is sent (checksum and terminator appended) and every line
// received within the file's timeout is printed.

#include <chrono>
#include <cmath>
#include <iostream>
#include <ostream>
#include <string>

#include "commands.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/drivers/stream/stream_turntable.hpp"

namespace gyrocal::cli {

namespace {

using namespace drivers::stream;

std::string fields_line(const Values& v) {
    std::string out;
    for (const auto& [k, val] : v) {
        out += (out.empty() ? "" : "  ") + k + "=" + value_key(val);
    }
    return out.empty() ? "(no fields)" : out;
}

void print_exchange(std::ostream& out, const Exchange& e) {
    out << e.operation << "\n  sent     " << visible(e.sent) << "\n";
    for (const auto& r : e.received) {
        out << "  received " << visible(r) << "\n";
    }
    if (e.fields) {
        out << "  parsed   " << fields_line(*e.fields) << "\n";
    } else {
        out << "  FAILED   " << e.outcome << "\n";
    }
}

// Waits for the table at rest in position (status polled every 100 ms), up to `budget`.
Result<void> settle(StreamTurntable& table, Clock& clock, std::chrono::seconds budget) {
    const auto deadline = clock.now() + budget;
    while (true) {
        auto s = table.status();
        if (!s) {
            return s.error();
        }
        if (s.value().in_position && !s.value().moving) {
            return {};
        }
        if (clock.now() >= deadline) {
            return make_error(Errc::timeout, "the table did not come to rest in position within " +
                                                 std::to_string(budget.count()) + " s");
        }
        clock.sleep_for(std::chrono::milliseconds(100));
    }
}

}  // namespace

int probe_command(const ProbeArgs& a, std::ostream& out, std::ostream& err) {
    std::optional<StreamParams> params;
    std::optional<ProtocolFile> protocol;
    try {
        const YAML::Node root = load_yaml_file(a.station);
        // Indexing a missing key gives a node that throws when asked anything but IsDefined.
        const YAML::Node section =
            root.IsMap() && root[a.device].IsDefined() ? root[a.device] : YAML::Node{};
        const YAML::Node driver =
            section.IsMap() && section["driver"].IsDefined() ? section["driver"] : YAML::Node{};
        if (!driver.IsMap()) {
            err << "gyrocal probe: " << a.station << ": no " << a.device << ".driver section\n";
            return kExitBadInput;
        }
        const std::string type =
            driver["type"].IsDefined() && driver["type"].IsScalar() ? driver["type"].Scalar() : "";
        if (type != "stream-turntable") {
            err << "gyrocal probe: " << a.device << ".driver is '" << type
                << "': probe speaks to protocol-file devices (type: stream-turntable)\n";
            return kExitBadInput;
        }
        DiagnosticSink sink;
        params = read_stream_params(driver, a.device + ".driver", a.station, sink);
        if (params) {
            protocol =
                parse_protocol(read_yaml_text(params->protocol_path), params->protocol_path, sink);
        }
        if (!sink.empty() || !protocol) {
            for (const auto& d : sink.diagnostics()) {
                err << d.describe() << "\n";
            }
            return kExitBadInput;
        }
    } catch (const InputError& e) {
        err << e.what() << "\n";
        return kExitBadInput;
    }
    RealClock clock;
    const int timeout_ms = params->timeout_ms.value_or(protocol->timeout_ms);
    StreamTurntable table(a.device, *params, std::move(*protocol), clock);
    const std::string where =
        params->tcp_host.empty() ? params->device : params->tcp_host + ":" + params->tcp_port;
    out << "probing " << a.device << " at " << where << " with " << params->protocol_path << " ("
        << table.protocol().name << ")\n";

    if (a.raw) {
        out << "raw: each line is sent as typed, checksum and terminator appended; "
               "end of input ends\n";
        for (std::string line; std::getline(std::cin, line);) {
            auto r = table.raw(line, std::chrono::milliseconds(timeout_ms));
            if (!r) {
                err << "gyrocal probe: " << r.error().describe() << "\n";
                return kExitFailure;
            }
            if (r.value().empty()) {
                out << "  (nothing within " << timeout_ms << " ms)\n";
            }
            for (const auto& l : r.value()) {
                out << "  " << visible(l) << "\n";
            }
        }
        return kExitOk;
    }

    std::optional<Exchange> first_failure;
    table.set_tracer([&](const Exchange& e) {
        print_exchange(out, e);
        if (!e.fields && !first_failure) {
            first_failure = e;
        }
    });
    const auto failed = [&](const std::string& step, const Error& e) {
        err << "gyrocal probe: " << step << " failed: " << e.describe() << "\n";
        if (first_failure) {
            err << "first operation whose reply did not parse: " << first_failure->operation
                << "; received ";
            if (first_failure->received.empty()) {
                err << "nothing";
            }
            for (const auto& r : first_failure->received) {
                err << "'" << visible(r) << "' ";
            }
            err << "\n";
        }
        return kExitFailure;
    };
    if (auto r = table.connect(); !r) {
        return failed("identify", r.error());
    }
    if (auto r = table.activate(); !r) {
        return failed("init", r.error());
    }
    auto status = table.status();
    if (!status) {
        return failed("status", status.error());
    }
    const auto& s = status.value();
    out << "  status   ready=" << s.ready << " moving=" << s.moving
        << " in_position=" << s.in_position << " fault=" << s.fault << " estop=" << s.estop << "\n";
    auto start = table.position();
    if (!start) {
        return failed("position", start.error());
    }
    out << "  position " << start.value().angle.deg() << " deg\n";
    const Angle there = Angle::degrees(start.value().angle.deg() + a.step_deg);
    const AngularRate rate = AngularRate::deg_per_s(a.rate_deg_s);
    const auto budget = std::chrono::seconds(
        static_cast<long>(std::ceil(std::fabs(a.step_deg) / a.rate_deg_s)) + 10);
    if (auto r = table.move_to(there, rate); !r) {
        return failed("move_to", r.error());
    }
    if (auto r = settle(table, clock, budget); !r) {
        return failed("move_to (waiting in position)", r.error());
    }
    if (auto r = table.move_to(start.value().angle, rate); !r) {
        return failed("move back", r.error());
    }
    if (auto r = settle(table, clock, budget); !r) {
        return failed("move back (waiting in position)", r.error());
    }
    auto back = table.position();
    if (!back) {
        return failed("position", back.error());
    }
    out << "  back at  " << back.value().angle.deg() << " deg (started at "
        << start.value().angle.deg() << ")\n";
    if (auto r = table.stop(); !r) {
        return failed("stop", r.error());
    }
    table.disconnect();
    out << "every operation answered and parsed\n";
    return kExitOk;
}

}  // namespace gyrocal::cli
