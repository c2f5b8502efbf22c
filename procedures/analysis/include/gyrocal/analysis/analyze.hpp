#pragma once
// Turns raw readings into the seven clause 7 results and the Appendix A uncertainty, following
// SPEC's "Which readings feed which item" Decision:
//   E  from the first repeat at the reference rate (60 °/s) and pointing (up);
//   R  from every repeat at the reference rate and pointing;
//   Cv from the first repeat at each rate, axis up, against 60 °/s;
//   Cg from the first repeat at each pointing, at 60 °/s, against up.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/analysis/result_set.hpp"
#include "gyrocal/analysis/station_inputs.hpp"
#include "gyrocal/metrology/allan.hpp"
#include "gyrocal/metrology/appendix_a.hpp"
#include "gyrocal/metrology/conformity.hpp"
#include "gyrocal/metrology/consistency.hpp"
#include "gyrocal/metrology/monte_carlo.hpp"
#include "gyrocal/metrology/position_deviation.hpp"
#include "gyrocal/metrology/scale_factor.hpp"
#include "gyrocal/metrology/uncertainty.hpp"
#include "gyrocal/metrology/zero_stability.hpp"

namespace gyrocal::analysis {

struct AnalysisOptions {
    metrology::Coverage coverage = metrology::Coverage::fixed(2.0);
    metrology::ConsistencyVariant consistency = metrology::ConsistencyVariant::from_reference;
    double reference_rate_deg_s = 60.0;                                // 7.6
    metrology::Pointing reference_pointing = metrology::Pointing::up;  // 7.7
    // Raise a flag for each reading flag of the data (raw.csv's `flags` column), as `gyrocal
    // analyze` does. A session sets it false: its runner raised those flags itself, with what
    // it measured (the retry's cause, the skew), and they are passed on instead.
    bool reading_flags = true;
    // Items outside the specification, each a catalogue row and its formula (issue 23.1): they
    // appear in AnalysisResult::results, and so in every output, after the seven.
    std::vector<SupplementaryItem> supplementary;
    // The static record (issue 27), when the session took one: its Allan deviation is
    // analysed into AnalysisResult::allan and its five noise terms become supplementary items
    // (results::allan_rows()), before `supplementary`. Shared: the record is large (2 h at
    // 100 Hz is 720,000 counts) and the result keeps a copy of these options.
    std::shared_ptr<const metrology::StaticRecord> static_record;
    // The Monte Carlo's seed (`gyrocal analyze --mc-seed N`, recorded in results.json): the
    // run converges at δ/5, so another seed gives the same reported U (issue 23.3).
    std::uint64_t mc_seed = metrology::MonteCarloOptions{}.seed;
};

// A condition the metrologist should see: not an error, but the data strays from the
// specification (a late reading, fewer readings than the clause asks for).
struct Flag {
    std::string code;  // "read_delay", "bs_readings", …
    std::string message;
};

struct ScaleFactorOutcome {
    metrology::ScaleFactorResult result;
    std::optional<double> earth_rate_deg_h;  // the rate corrected for, when it was
    std::size_t runs = 0;
};

struct DeviationOutcome {
    metrology::DeviationResult result;  // first repeat, reference conditions
    int repeat = 1;                     // which repeat that was
    // Supplementary: max |mean over repeats of Eᵢ|, when there is more than one repeat.
    std::optional<double> mean_over_repeats_arcsec;
};

struct ConsistencyOutcome {
    metrology::ConsistencyResult result;
    metrology::ConsistencyVariant variant = metrology::ConsistencyVariant::from_reference;
    std::string reference;                // "60 deg/s" / "up"
    std::vector<std::string> conditions;  // compared conditions, e.g. "1 deg/s", "north"
    double value() const { return result.value(variant); }
    // u at the worst point (%, issue 11.6), when R is known; the Earth-rate part (″) and the
    // zero drift over the two readings' runs (″, issue 23.4) in it; the coverage factor (t95
    // of ν_eff under --welch, R's ν the only finite one), and whether the value lies below
    // k·u ("below resolution").
    std::optional<double> u_percent;
    double earth_term_arcsec = 0.0;
    double drift_term_arcsec = 0.0;
    double k = 2.0;
    double nu_eff = metrology::kInfiniteDof;
    bool below_resolution = false;
};

struct UncertaintyOutcome {
    metrology::UncertaintyBudget budget;
    metrology::ExpandedUncertainty expanded;
    // Reported figures (SPEC Appendix A rounding Decision, JJF 1059.1 §5.3.8): u_c and U
    // rounded up to two significant digits; the result (E, R) and each component are given
    // to `quantum`, the last digit of the reported U (U = 0.12″: 0.01″).
    double uc_reported = 0.0;
    double u_reported = 0.0;
    double quantum = 0.0;     // U's last digit
    double uc_quantum = 0.0;  // u_c's own last digit, for printing u_c
    std::vector<double> components_reported;

    // The Monte Carlo beside the budget (JCGM 101, JJF 1059.2), run for every analysis with a
    // stated seed (a fixed default, or --mc-seed), adaptive until δ/5 of u(y)'s two
    // significant digits (JCGM 101 7.9, 8.2: the run that validates is tightened); absent, with
    // the reason in `monte_carlo_note`, when it cannot run (a Type A ν ≤ 2 has no variance).
    std::optional<metrology::MonteCarloResult> monte_carlo;
    std::optional<metrology::GumValidation> validation;
    std::string monte_carlo_note;
    // True when the GUM interval failed the validation and U is the Monte Carlo's: the
    // half-width of the interval centred on the estimate that holds p of the converged
    // distribution, the p-quantile of |y − ŷ| (JCGM 101 8.1.2; issue 23.3). The run that
    // decides is tightened to δ/5 (JCGM 101 8.2), so the verdict and the rounded U do not
    // depend on the seed.
    bool u_from_monte_carlo = false;
};

// JCGM 101 8.2: the Monte Carlo run that validates the GUM uses δ/5.
inline constexpr double kValidationToleranceScale = 0.2;

// The expanded uncertainty of a budget, its Monte Carlo validation (at δ/5, with `seed`) and
// its reported figures, as above.
UncertaintyOutcome report_uncertainty(metrology::UncertaintyBudget budget,
                                      const metrology::Coverage& coverage,
                                      std::uint64_t seed = metrology::MonteCarloOptions{}.seed);

struct AnalysisResult {
    std::string source;
    std::size_t rows = 0;
    StationInputs station;
    AnalysisOptions options;

    std::optional<ScaleFactorOutcome> k;               // 7.1; Kl (7.2) inside it
    std::optional<metrology::ZeroStabilityResult> bs;  // 7.3
    std::optional<DeviationOutcome> e;                 // 7.4
    std::optional<metrology::RepeatabilityResult> r;   // 7.5
    std::optional<ConsistencyOutcome> cv;              // 7.6
    std::optional<ConsistencyOutcome> cg;              // 7.7
    std::optional<UncertaintyOutcome> uncertainty;     // Appendix A, needs R
    // Supplementary (issue 27): the Allan deviation of options.static_record, when given.
    std::optional<metrology::AllanAnalysis> allan;
    // Conformity statements, for each item whose limit the station gives and whose
    // uncertainty is known (E against ±MPE with U; Cv, Cg against their maximum with theirs).
    struct Conformity {
        std::string item;        // "E", "Cv", "Cg"
        std::string limit_text;  // "±1″", "≤ 0.01 %"
        metrology::ConformityStatement statement;
        // E only (issue 23.7): the probability that every point's |Eᵢ| ≤ MPE together, the
        // product of the points' p_c under independence (conformity.hpp), and that sentence.
        std::optional<double> probability_all_points;
        std::string probability_all_points_method;
    };
    std::vector<Conformity> conformity;
    std::vector<Flag> flags;
    // What the session did that the record must show but is no deviation: the instrument's
    // Earth-rate compensation at each pointing (code earth_rate_compensation). Only a session
    // has them; `gyrocal analyze` of a raw.csv has none.
    std::vector<Flag> records;
    // The result value every output renders (issue 23.1): built once, at the end of analyze().
    results::ResultSet results;
};

// Throws InputError naming the rows (file:line:column) that make an item impossible: fewer
// than two repeats at a point for R, no 60 °/s reference for Cv, no "up" reference for Cg, a
// reading with no reference at its point, a zero reference angle, a duplicate reading, an E
// sequence that feeds no item, K runs without t_s when the Earth rate must be corrected.
AnalysisResult analyze(const RawDataSet& data, const StationInputs& station,
                       const AnalysisOptions& options = {});

}  // namespace gyrocal::analysis
