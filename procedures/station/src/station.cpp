#include "gyrocal/station/station.hpp"

#include <algorithm>
#include <iterator>
#include <memory>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/engine/compiler.hpp"

namespace gyrocal::station {

namespace {

// Every mapping of the document, walked without recursion (a deep document must not take the
// stack with it): a key given twice is an error at its second place. yaml-cpp keeps both and
// answers a lookup with the first, so without this the second would be dropped in silence
// wherever no reader lists its keys (the driver: mappings, the sim: section).
std::vector<Diagnostic> duplicate_keys(const YAML::Node& root, const std::string& file) {
    std::vector<Diagnostic> out;
    std::vector<std::pair<YAML::Node, std::string>> stack{{root, ""}};
    while (!stack.empty()) {
        auto [node, path] = std::move(stack.back());
        stack.pop_back();
        if (node.IsMap()) {
            std::set<std::string> seen;
            for (const auto& kv : node) {
                const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
                const std::string field = path.empty() ? key : path + "." + key;
                if (kv.first.IsScalar() && !seen.insert(key).second) {
                    out.push_back({yaml_location(file, kv.first.Mark()), field, "duplicate key"});
                }
                stack.emplace_back(kv.second, field);
            }
        } else if (node.IsSequence()) {
            for (std::size_t i = 0; i < node.size(); ++i) {
                stack.emplace_back(node[i], path + "[" + std::to_string(i) + "]");
            }
        }
    }
    return out;
}

bool same_place(const SourceLocation& a, const SourceLocation& b) {
    return a.file == b.file && a.line == b.line && a.column == b.column;
}

// The devices made through the plugins and let go unconnected: each factory checks its own
// parameters. A check moves nothing, so any clock will do; the station's kind is used.
void check_devices(const Station& s, const drivers::PluginRegistry& plugins, DiagnosticSink& sink) {
    std::unique_ptr<Clock> clock;
    if (s.simulated) {
        clock = std::make_unique<VirtualClock>();
    } else {
        clock = std::make_unique<RealClock>();
    }
    try {
        (void)drivers::load_station_devices(s.document(), plugins, *clock);
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            sink.add(d.where, d.field, d.message);
        }
    }
}

std::string text_of(YamlMapReader& r, std::string_view key) {
    return r.string(key).value_or("");
}

// A standard's identity keys, bounded like every name the certificate prints.
constexpr std::size_t kIdentityMax = 256;

StandardIdentity read_standard(YamlMapReader& r, std::string role) {
    StandardIdentity out;
    out.role = std::move(role);
    const auto read = [&](std::string_view key, std::string& into) {
        into = text_of(r, key);
        if (into.size() > kIdentityMax) {
            r.error(key, "at most " + std::to_string(kIdentityMax) + " bytes");
            into.clear();
        }
    };
    read("manufacturer", out.manufacturer);
    read("model", out.model);
    read("serial", out.serial);
    read("certificate", out.certificate);
    read("calibrated_by", out.calibrated_by);
    read("due", out.due);
    if (!out.due.empty() && !is_iso_date(out.due)) {
        r.error("due", "'" + out.due + "' is not a date YYYY-MM-DD");
        out.due.clear();
    }
    return out;
}

bool stated(const StandardIdentity& s) {
    return !(s.manufacturer.empty() && s.model.empty() && s.serial.empty() &&
             s.certificate.empty() && s.calibrated_by.empty() && s.due.empty());
}

}  // namespace

bool is_iso_date(const std::string& t) {
    if (t.size() != 10 || t[4] != '-' || t[7] != '-') {
        return false;
    }
    for (const std::size_t i : {0u, 1u, 2u, 3u, 5u, 6u, 8u, 9u}) {
        if (t[i] < '0' || t[i] > '9') {
            return false;
        }
    }
    const int year = std::stoi(t.substr(0, 4));
    const int month = std::stoi(t.substr(5, 2));
    const int day = std::stoi(t.substr(8, 2));
    if (month < 1 || month > 12 || day < 1) {
        return false;
    }
    constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    return day <= kDays[month - 1] + (month == 2 && leap ? 1 : 0);
}

std::vector<StandardIdentity> standards_due(const std::vector<StandardIdentity>& standards,
                                            const std::string& date) {
    std::vector<StandardIdentity> out;
    for (const auto& s : standards) {
        // ISO dates of one length compare as their text does.
        if (!s.due.empty() && s.due < date) {
            out.push_back(s);
        }
    }
    return out;
}

std::string describe_due(const StandardIdentity& s) {
    std::string name = s.role;
    for (const std::string* part : {&s.manufacturer, &s.model}) {
        if (!part->empty()) {
            name += " " + *part;
        }
    }
    if (!s.serial.empty()) {
        name += " serial " + s.serial;
    }
    if (!s.certificate.empty()) {
        name += " (certificate " + s.certificate + ")";
    }
    return name + " was due " + s.due;
}

drivers::StationDocument Station::document() const {
    return {file, config_dir, root};
}

namespace {

// root[a][b][c] when every step is a mapping, read without changing the document (a non-const
// operator[] inserts, and assigning a Node writes through it) and without yaml-cpp's throw on
// a missing node's children; undefined otherwise.
YAML::Node at_path(const YAML::Node& node, const char* const* key, const char* const* end) {
    if (key == end) {
        return node;
    }
    if (!node.IsMap() || !node[*key].IsDefined()) {
        return YAML::Node{YAML::NodeType::Undefined};
    }
    return at_path(node[*key], key + 1, end);
}

// The gyro DAQ's counter width as the station declares it, for the plausibility of K (issue
// 23.6): its driver's counter_bits, or the simulator's where the station is simulated (the
// in-process DAQ takes sim.gyro's); unknown otherwise. Only read here: the driver's own reader
// checks the key.
std::optional<int> declared_counter_bits(const YAML::Node& root) {
    static constexpr const char* kDriver[] = {"gyro", "driver", "counter_bits"};
    static constexpr const char* kSim[] = {"sim", "gyro", "counter_bits"};
    for (const YAML::Node& n : {at_path(root, std::begin(kDriver), std::end(kDriver)),
                                at_path(root, std::begin(kSim), std::end(kSim))}) {
        if (n.IsDefined() && n.IsScalar()) {
            try {
                const int bits = n.as<int>();
                if (bits == 16 || bits == 32) {
                    return bits;
                }
            } catch (const YAML::Exception&) {
                // Not a number: the driver's reader names it.
            }
        }
    }
    return std::nullopt;
}

}  // namespace

Station parse_station(std::string text, std::string file, const drivers::PluginRegistry* plugins) {
    Station s;
    s.sha256 = sha256_hex(text);
    s.root = parse_yaml(text, file);  // a syntax error ends the parse: nothing after it is known
    s.text = std::move(text);
    s.file = std::move(file);
    s.config_dir = std::filesystem::path(s.file).parent_path();
    if (!s.root.IsMap()) {
        throw InputError(Diagnostic{yaml_location(s.file, s.root.Mark()), "",
                                    "a station file is a YAML mapping (turntable:, gyro:, …)"});
    }
    const YAML::Node& root = s.root;
    s.simulated = root["sim"].IsDefined();

    DiagnosticSink sink;
    YamlMapReader top(root, "", s.file, sink);
    YamlMapReader station = top.child("station");
    YamlMapReader site = top.child("site");
    YamlMapReader table = top.child("turntable");
    YamlMapReader gyro = top.child("gyro");
    YamlMapReader procedure = top.child("procedure");
    // sim: is the sim plugin's, but for the table limits the simulator states.
    YamlMapReader sim_table = top.child("sim").child("turntable");

    s.limits = engine::read_station_limits(table, sim_table);
    s.inputs = analysis::read_station_inputs(site, table, gyro, procedure);
    if (const auto mode = gyro.word("earth_rate_compensation", {"operator", "automatic", "none"})) {
        using C = engine::StationLimits::Compensation;
        s.limits.earth_rate_compensation = *mode == "operator"    ? C::operator_set
                                           : *mode == "automatic" ? C::automatic
                                                                  : C::none;
    }
    // The instrument's nominal scale factor, for following a narrow counter through a move.
    s.limits.gyro_counts_per_deg = s.inputs.counts_per_deg;
    s.inputs.counter_bits = declared_counter_bits(root);
    s.limits.latitude_deg = s.inputs.latitude_deg;
    s.inputs.accel_deg_s2 = s.limits.accel_deg_s2;
    s.limits.max_read_delay_s = s.inputs.max_read_delay_s;
    s.name = text_of(station, "name");
    station.string("id");
    s.location = text_of(station, "location");
    site.string("name");
    s.turntable = read_standard(table, "turntable");
    s.standards.push_back(s.turntable);
    table.skip("driver");
    gyro.skip("driver");
    for (YamlMapReader* r : {&station, &site, &table, &gyro, &procedure}) {
        r->reject_unknown();
    }
    for (const char* device : {"trigger", "environment"}) {
        YamlMapReader d = top.child(device);
        d.skip("driver");
        if (StandardIdentity id = read_standard(d, device); stated(id)) {
            s.standards.push_back(std::move(id));
        }
        d.reject_unknown();
    }
    top.reject_unknown();

    if (plugins != nullptr) {
        check_devices(s, *plugins, sink);
    } else {
        drivers::check_station_drivers(s.document(), sink);
    }

    // Every problem once, in file order. A duplicate the readers found is not repeated by the
    // walk over the whole document, and two readers of one key (sim.turntable's limits are
    // also the sim plugin's) say the same thing once.
    std::vector<Diagnostic> all = sink.diagnostics();
    for (auto& d : duplicate_keys(root, s.file)) {
        if (std::none_of(all.begin(), all.end(), [&](const Diagnostic& x) {
                return x.message == d.message && same_place(x.where, d.where);
            })) {
            all.push_back(std::move(d));
        }
    }
    std::stable_sort(all.begin(), all.end(), [](const Diagnostic& a, const Diagnostic& b) {
        return std::tie(a.where.line, a.where.column) < std::tie(b.where.line, b.where.column);
    });
    std::vector<Diagnostic> unique;
    for (auto& d : all) {
        if (std::none_of(unique.begin(), unique.end(),
                         [&](const Diagnostic& x) { return x.describe() == d.describe(); })) {
            unique.push_back(std::move(d));
        }
    }
    if (!unique.empty()) {
        throw InputError(std::move(unique));
    }
    return s;
}

Station load_station(const std::filesystem::path& path, const drivers::PluginRegistry* plugins) {
    return parse_station(read_yaml_text(path.string()), path.string(), plugins);
}

drivers::StationDevices make_devices(const Station& station, const drivers::PluginRegistry& plugins,
                                     Clock& clock, std::shared_ptr<spdlog::logger> log) {
    return drivers::load_station_devices(station.document(), plugins, clock, std::move(log));
}

}  // namespace gyrocal::station
