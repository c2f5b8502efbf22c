#include "gyrocal/analysis/station_inputs.hpp"

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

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

// A positive number: (0, max].
std::optional<double> positive(YamlMapReader& r, std::string_view key, double max) {
    const auto v = r.number(key, 0.0, max);
    if (v && *v == 0.0) {
        r.error(key, "must be greater than 0");
        return std::nullopt;
    }
    return v;
}

}  // namespace

StationInputs read_station_inputs(YamlMapReader& site, YamlMapReader& turntable,
                                  YamlMapReader& gyro, YamlMapReader& procedure) {
    StationInputs inputs;
    inputs.source = turntable.file();
    inputs.latitude_deg = site.number("latitude_deg", -90.0, 90.0);
    if (const auto v = positive(turntable, "mpe_arcsec", 3600.0)) {
        inputs.table_mpe_arcsec = *v;
        inputs.mpe_from_station = true;
    }
    if (const auto v = gyro.number("tilt_deg", 0.0, 89.999)) {
        inputs.tilt_deg = *v;
        inputs.tilt_from_station = true;
    }
    if (const auto v = gyro.number("drift_deg_h", 0.0, 1000.0)) {
        inputs.drift_deg_h = *v;
        inputs.drift_from_station = true;
    }
    if (const auto v = positive(procedure, "max_read_delay_s", 86400.0)) {
        inputs.max_read_delay_s = *v;
        inputs.delay_from_station = true;
    }
    return inputs;
}

// (Until every consumer takes the parsed station.)
StationInputs load_station_inputs(const std::filesystem::path& path) {
    const std::string file = path.string();
    const YAML::Node root = load_yaml_file(file);
    if (!root.IsMap()) {
        throw InputError(Diagnostic{yaml_location(file, root.Mark()), "",
                                    "a station file is a YAML mapping (turntable:, gyro:, …)"});
    }
    DiagnosticSink sink;
    YamlMapReader top(root, "", file, sink);
    {
        YamlMapReader station = top.child("station");
        station.string("name");
        station.string("id");
        station.string("location");
        station.reject_unknown();
    }
    YamlMapReader site = top.child("site");
    YamlMapReader table = top.child("turntable");
    YamlMapReader gyro = top.child("gyro");
    YamlMapReader procedure = top.child("procedure");
    const StationInputs inputs = read_station_inputs(site, table, gyro, procedure);
    site.string("name");
    site.reject_unknown();
    table.number("max_rate_deg_s", 1e-6, 1e5);
    table.number("accel_deg_s2", 1e-6, 1e6);
    table.number("pointing_time_s", 0.0, 86400.0);
    table.boolean("motorised_pointing");
    table.word("initial_pointing", {"up", "north", "south", "east", "west"});
    table.string("model");
    table.string("serial");
    table.string("certificate");
    table.skip("driver");
    table.reject_unknown();
    gyro.skip("driver");
    gyro.reject_unknown();
    for (const char* device : {"trigger", "environment"}) {
        YamlMapReader d = top.child(device);
        d.skip("driver");
        d.reject_unknown();
    }
    procedure.reject_unknown();
    top.skip("sim");
    top.reject_unknown();
    sink.throw_if_any();
    return inputs;
}

}  // namespace gyrocal::analysis
