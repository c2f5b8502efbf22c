#pragma once
// The station parameters that enter the analysis: the Type B inputs of the Appendix A budget
// and the site latitude for the Earth-rate correction of 7.1. They live in the station config
// (YAML), under the keys documented in gyrocal-station(5):
//
//   site:      { latitude_deg: 39.9 }
//   turntable: { mpe_arcsec: 0.10, positive_rotation: right-handed }
//   gyro:      { tilt_deg: 0.1, drift_deg_h: 0.005,
//                mpe_e_arcsec: 1.0, max_cv_percent: 0.01, max_cg_percent: 0.01,
//                max_kl_percent: 0.001, max_bs_deg_h: 0.01, max_r_arcsec: 0.5,
//                decision_rule: guarded-acceptance, counts_earth_compensated: false,
//                counts_per_deg: 2768, counts_per_deg_tolerance_percent: 10 }
//   procedure: { max_read_delay_s: 30 }

#include <optional>
#include <string>
#include <vector>

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/metrology/appendix_a.hpp"

namespace gyrocal::analysis {

struct StationInput {
    std::string key;  // "turntable.mpe_arcsec"
    double value = 0.0;
    bool from_station = false;  // false: Appendix A's own figure, used as the default
};

struct StationInputs {
    std::string source;  // station file, or empty when none was given
    double table_mpe_arcsec = 0.10;
    double tilt_deg = 0.1;
    double drift_deg_h = 0.005;
    double max_read_delay_s = 30.0;
    std::optional<double> latitude_deg;  // none: no Earth-rate correction of 7.1
    // The 7.1 correction's two assumptions, as station keys (issue 11.5): whether the DAQ's
    // raw counts already have the Earth rate taken out (then 7.1 corrects nothing), and the
    // sense of a positive table angle about the pointing (right-handed: counter-clockwise seen
    // from above with the axis up; left-handed reverses the Earth rate's sign along it).
    bool counts_earth_compensated = false;
    bool table_right_handed = true;
    // The table's acceleration (the station's limits, sim.turntable's where simulated): 7.4's
    // literal rotation-time bound 2 s + θ/v needs a ≥ v/2 (issue 11.3).
    double accel_deg_s2 = 120.0;

    // The instrument's limits, for a conformity statement (issue 11): E within ±MPE, Cv and Cg
    // at most their maximum. None given: no statement is made.
    std::optional<double> mpe_e_arcsec;
    std::optional<double> max_cv_percent;
    std::optional<double> max_cg_percent;
    std::optional<double> max_kl_percent;
    std::optional<double> max_bs_deg_h;
    std::optional<double> max_r_arcsec;
    // Plausibility of K (issue 23.6): the instrument's nominal scale factor (gyro.counts_per_deg)
    // and how far a measured K may stray from it (gyro.counts_per_deg_tolerance_percent)
    // before the result is refused; without a nominal, K's sign and, where the DAQ's counter
    // width is known (counter_bits), its counts against the counter's range.
    std::optional<double> counts_per_deg;
    double counts_per_deg_tolerance_percent = 10.0;
    std::optional<int> counter_bits;

    // "simple-acceptance" (ILAC-G8 4.2.1) or "guarded-acceptance" (w = U, 4.2.3); the default
    // is guarded acceptance, the rule that bounds the risk of a false acceptance.
    bool guarded_acceptance = true;

    // Every Type B input with its origin, for the record in results.json and the certificate.
    std::vector<StationInput> provenance() const;

    bool mpe_from_station = false;
    bool tilt_from_station = false;
    bool drift_from_station = false;
    bool delay_from_station = false;
};

// Appendix A's own figures; used when no station file is given.
StationInputs default_station_inputs();

// Reads the keys above from the parsed station's sections (the station model,
// procedures/station, hands them in; absent sections are empty readers); absent keys keep
// Appendix A's figures. A bad value (not a number, out of range) goes to the readers' sink;
// every key read is marked known to its reader (the model rejects the rest).
StationInputs read_station_inputs(YamlMapReader& site, YamlMapReader& turntable,
                                  YamlMapReader& gyro, YamlMapReader& procedure);

}  // namespace gyrocal::analysis
