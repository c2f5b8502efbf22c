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
    if (const auto v = gyro.boolean("counts_earth_compensated")) {
        inputs.counts_earth_compensated = *v;
    }
    if (const auto v = turntable.word("positive_rotation", {"right-handed", "left-handed"})) {
        inputs.table_right_handed = *v == "right-handed";
    }
    inputs.mpe_e_arcsec = positive(gyro, "mpe_e_arcsec", 3600.0);
    inputs.max_cv_percent = positive(gyro, "max_cv_percent", 100.0);
    inputs.max_cg_percent = positive(gyro, "max_cg_percent", 100.0);
    inputs.max_kl_percent = positive(gyro, "max_kl_percent", 100.0);
    inputs.max_bs_deg_h = positive(gyro, "max_bs_deg_h", 1000.0);
    inputs.max_r_arcsec = positive(gyro, "max_r_arcsec", 3600.0);
    inputs.counts_per_deg = gyro.number("counts_per_deg", 1e-3, 1e12);
    if (const auto v = positive(gyro, "counts_per_deg_tolerance_percent", 100.0)) {
        inputs.counts_per_deg_tolerance_percent = *v;
    }
    if (const auto rule = gyro.word("decision_rule", {"simple-acceptance", "guarded-acceptance"})) {
        inputs.guarded_acceptance = *rule == "guarded-acceptance";
    }
    if (const auto v = positive(procedure, "max_read_delay_s", 86400.0)) {
        inputs.max_read_delay_s = *v;
        inputs.delay_from_station = true;
    }
    return inputs;
}

}  // namespace gyrocal::analysis
