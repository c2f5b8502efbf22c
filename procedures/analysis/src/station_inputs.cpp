#include "gyrocal/analysis/station_inputs.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "gyrocal/api/diagnostic.hpp"

namespace gyrocal::analysis {

std::vector<StationInput> StationInputs::provenance() const {
    std::vector<StationInput> out = {
        {"turntable.mpe_arcsec", table_mpe_arcsec, mpe_from_station},
        {"gyro.tilt_deg", tilt_deg, tilt_from_station},
        {"gyro.drift_deg_h", drift_deg_h, drift_from_station},
        {"procedure.max_read_delay_s", max_read_delay_s, delay_from_station},
    };
    if (latitude_deg) {
        out.push_back({"site.latitude_deg", *latitude_deg, true});
    }
    return out;
}

StationInputs default_station_inputs() {
    return StationInputs{};
}

namespace {

SourceLocation location(const std::string& file, const YAML::Mark& mark) {
    // yaml-cpp marks are 0-based; a null mark (-1) means unknown.
    return {file, mark.line >= 0 ? mark.line + 1 : 0, mark.column >= 0 ? mark.column + 1 : 0};
}

struct Key {
    const char* section;
    const char* name;
    std::function<bool(double)> valid;
    const char* range_text;
    std::function<void(StationInputs&, double)> store;
};

}  // namespace

StationInputs load_station_inputs(const std::filesystem::path& path) {
    const std::string file = path.string();
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw InputError(
            Diagnostic{{file, 0, 0}, "", std::string{"cannot open: "} + std::strerror(errno)});
    }
    std::ostringstream text;
    text << in.rdbuf();

    YAML::Node root;
    try {
        root = YAML::Load(text.str());
    } catch (const YAML::ParserException& e) {
        throw InputError(Diagnostic{location(file, e.mark), "", "YAML syntax: " + e.msg});
    }
    if (!root.IsMap()) {
        throw InputError(Diagnostic{location(file, root.Mark()), "",
                                    "a station file is a YAML mapping (turntable:, gyro:, …)"});
    }

    StationInputs inputs;
    inputs.source = file;
    DiagnosticSink sink;
    const std::vector<Key> keys = {
        {"turntable", "mpe_arcsec", [](double v) { return v > 0.0 && v <= 3600.0; },
         "in (0, 3600] arcsec",
         [](StationInputs& s, double v) {
             s.table_mpe_arcsec = v;
             s.mpe_from_station = true;
         }},
        {"gyro", "tilt_deg", [](double v) { return v >= 0.0 && v < 90.0; }, "in [0, 90) degrees",
         [](StationInputs& s, double v) {
             s.tilt_deg = v;
             s.tilt_from_station = true;
         }},
        {"gyro", "drift_deg_h", [](double v) { return v >= 0.0 && v <= 1000.0; },
         "in [0, 1000] deg/h",
         [](StationInputs& s, double v) {
             s.drift_deg_h = v;
             s.drift_from_station = true;
         }},
        {"procedure", "max_read_delay_s", [](double v) { return v > 0.0 && v <= 86400.0; },
         "in (0, 86400] s",
         [](StationInputs& s, double v) {
             s.max_read_delay_s = v;
             s.delay_from_station = true;
         }},
        {"site", "latitude_deg", [](double v) { return v >= -90.0 && v <= 90.0; },
         "in [-90, 90] degrees", [](StationInputs& s, double v) { s.latitude_deg = v; }},
    };
    std::set<std::string> bad_sections;
    for (const auto& key : keys) {
        const YAML::Node section = root[key.section];
        if (!section.IsDefined() || section.IsNull()) {
            continue;
        }
        if (!section.IsMap()) {
            if (!bad_sections.insert(key.section).second) {
                continue;
            }
            sink.add(location(file, section.Mark()), key.section,
                     "expected a mapping of keys under '" + std::string{key.section} + "'");
            continue;
        }
        const YAML::Node node = section[key.name];
        if (!node.IsDefined()) {
            continue;
        }
        const std::string field = std::string{key.section} + "." + key.name;
        if (!node.IsScalar()) {
            sink.add(location(file, node.Mark()), field, "expected a number");
            continue;
        }
        double v = 0.0;
        if (!YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
            sink.add(location(file, node.Mark()), field,
                     "expected a number, got '" + node.Scalar() + "'");
            continue;
        }
        if (!key.valid(v)) {
            sink.add(location(file, node.Mark()), field,
                     "value " + node.Scalar() + " out of range: must be " + key.range_text);
            continue;
        }
        key.store(inputs, v);
    }
    sink.throw_if_any();
    return inputs;
}

}  // namespace gyrocal::analysis
