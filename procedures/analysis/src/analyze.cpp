#include "gyrocal/analysis/analyze.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <stdexcept>

#include "gyrocal/metrology/earth_rate.hpp"
#include "gyrocal/metrology/item_uncertainty.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "gyrocal/metrology/statistics.hpp"
#include "gyrocal/results/allan_items.hpp"
#include "plausibility.hpp"

namespace gyrocal::analysis {

namespace {

using metrology::Pointing;

// Cv and Cg are relative to the reference reading; below this (1″) the ratio is meaningless.
constexpr double kMinRelativePointDeg = 1.0 / 3600.0;

// Rates are compared on a micro-degree-per-second grid: "60" and "60.0" are one condition.
long long rate_key(double rate_deg_s) {
    return std::llround(rate_deg_s * 1e6);
}
// Points likewise on a nano-degree grid.
long long point_key(double point_deg) {
    return std::llround(point_deg * 1e9);
}

std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string rate_label(double rate_deg_s) {
    return number_text(rate_deg_s) + " deg/s";
}

// One 7.4 sequence: the readings at one rate, one pointing and one repeat, by point.
struct Sequence {
    double rate_deg_s = 0.0;
    Pointing pointing = Pointing::up;
    int repeat = 1;
    std::map<long long, const RawReading*> points;  // ordered by nominal angle
};

// Sequences grouped by condition (rate, pointing), each by repeat.
using ConditionKey = std::pair<long long, Pointing>;
using Conditions = std::map<ConditionKey, std::map<int, Sequence>>;

const Sequence& first_repeat(const std::map<int, Sequence>& repeats) {
    return repeats.begin()->second;
}

metrology::ConsistencySet consistency_set(const Sequence& seq, std::string label) {
    metrology::ConsistencySet set{std::move(label), {}};
    for (const auto& [key, row] : seq.points) {
        set.readings.push_back({Angle::degrees(*row->point_deg), Angle::degrees(*row->gyro_deg)});
    }
    return set;
}

class Analyzer {
  public:
    Analyzer(const RawDataSet& data, const StationInputs& station, const AnalysisOptions& opts)
        : data_(data), opts_(opts) {
        result_.source = data.source;
        result_.rows = data.readings.size();
        result_.station = station;
        result_.options = opts;
    }

    AnalysisResult run() {
        std::vector<const RawReading*> k_rows;
        std::vector<const RawReading*> bs_rows;
        std::vector<const RawReading*> e_rows;
        for (const auto& r : data_.readings) {
            (r.item == Item::K ? k_rows : r.item == Item::Bs ? bs_rows : e_rows).push_back(&r);
            if (result_.options.reading_flags) {
                for (const auto& code : r.flags) {
                    // docs/metrology.md "Raw data CSV": what the station saw while it took the
                    // reading.
                    flag(code, r.row.describe() + ": the station flagged this " +
                                   std::string{to_string(r.item)} + " reading " + code);
                }
            }
        }
        if (!k_rows.empty()) {
            analyze_k(k_rows);
        }
        if (!bs_rows.empty()) {
            analyze_bs(bs_rows);
        }
        if (!e_rows.empty()) {
            analyze_e(e_rows);
        }
        sink_.throw_if_any();
        if (result_.r && result_.e) {
            analyze_uncertainty();
        }
        assess_conformity();
        build_results();
        return std::move(result_);
    }

  private:
    void error(const RawReading& r, Column c, std::string message) {
        sink_.add(r.at(c), std::string{kColumnNames[static_cast<std::size_t>(c)]},
                  std::move(message));
    }
    void flag(std::string code, std::string message) {
        result_.flags.push_back({std::move(code), std::move(message)});
    }
    // Which readings feed an item: the catalogue's row (SPEC Decision, issue 23.1).
    static const results::Feed& feeds(results::ItemId id) {
        return results::Catalogue::appendix_b().at(id).feeds;
    }

    // 7.1 / 7.2
    void analyze_k(const std::vector<const RawReading*>& rows) {
        std::optional<AngularRate> earth;
        const Pointing pointing = rows.front()->pointing.value_or(Pointing::up);
        for (const auto* r : rows) {
            if (r->pointing.value_or(Pointing::up) != pointing) {
                error(*r, Column::pointing,
                      "every K run must share one axis pointing (7.1: axis vertical); this "
                      "row differs from line " +
                          std::to_string(rows.front()->row.line));
            }
        }
        if (result_.station.counts_earth_compensated) {
            flag("k_earth_rate",
                 "the station says the DAQ's counts are Earth-rate compensated "
                 "(gyro.counts_earth_compensated): 7.1 applies no correction");
        } else if (result_.station.latitude_deg) {
            earth = metrology::earth_rate_along(pointing, *result_.station.latitude_deg);
            if (!result_.station.table_right_handed) {
                // A positive table angle turns left-handed about the pointing: the Earth's
                // right-handed rotation counts against it.
                earth = -*earth;
            }
            for (const auto* r : rows) {
                if (!r->t_s) {
                    error(*r, Column::t_s,
                          "the station gives site.latitude_deg, so the Earth-rate correction "
                          "of 7.1 needs the time from the run's zero to the count");
                }
            }
        } else {
            flag("k_earth_rate",
                 "no site latitude: the 7.1 counts are not corrected for the Earth's rotation");
        }
        if (!sink_.empty()) {
            return;
        }
        std::vector<metrology::ScaleFactorRun> runs;
        for (const auto* r : rows) {
            runs.push_back({Angle::degrees(*r->point_deg), *r->gyro_counts, r->t_s.value_or(0.0)});
        }
        for (std::size_t i = 0; i < runs.size(); ++i) {
            const Angle inertial =
                runs[i].displacement + (earth ? *earth * Seconds{runs[i].elapsed_s} : Angle{});
            if (inertial.deg() == 0.0) {
                error(*rows[i], Column::point_deg, "a K run with zero angle in inertial space");
                return;
            }
        }
        ScaleFactorOutcome out;
        out.result = metrology::scale_factor(runs, earth);
        out.runs = runs.size();
        // Issue 23.6: a K the station's declarations make implausible is refused, naming the
        // likely cause, rather than certified.
        std::vector<detail::KRunFigures> figures;
        for (const auto& run : runs) {
            figures.push_back(
                {run.counts,
                 (run.displacement + (earth ? *earth * Seconds{run.elapsed_s} : Angle{})).deg()});
        }
        if (const auto why = detail::implausible_k(out.result.k, figures, result_.station)) {
            error(*rows.front(), Column::gyro_counts, *why);
            return;
        }
        if (out.result.linearity_percent && out.result.k != 0.0) {
            // Issue 23.4: u(Kl) from each Kᵢ's resolution and the table's positioning.
            std::vector<double> theta_deg;
            for (const auto& run : runs) {
                theta_deg.push_back(run.displacement.deg());
            }
            out.result.u_linearity =
                metrology::linearity_uncertainty(out.result.k_i, out.result.u_k_i, theta_deg,
                                                 result_.station.table_mpe_arcsec, opts_.coverage);
        }
        if (earth) {
            out.earth_rate_deg_h = earth->deg_h();
        }
        if (runs.size() != 6) {
            flag("k_runs", "7.1 asks for six runs; " + std::to_string(runs.size()) + " given");
        }
        result_.k = std::move(out);
    }

    // 7.3
    void analyze_bs(const std::vector<const RawReading*>& rows) {
        if (rows.size() < feeds(results::ItemId::Bs).minimum) {
            error(*rows.front(), Column::item,
                  "7.3 needs at least two zero-stability readings; only this one is given");
            return;
        }
        std::vector<metrology::ZeroReading> readings;
        double t_min = *rows.front()->t_s;
        double t_max = t_min;
        for (const auto* r : rows) {
            readings.push_back({*r->t_s, Angle::degrees(*r->gyro_deg)});
            t_min = std::min(t_min, *r->t_s);
            t_max = std::max(t_max, *r->t_s);
        }
        if (!(t_max > t_min)) {
            error(*rows.back(), Column::t_s,
                  "the Bs readings all have the same time: T = 0 (7.3: Bs = s(M)/T)");
            return;
        }
        result_.bs = metrology::zero_stability(readings);
        // Issue 23.4: the readings' resolution is one count, 1/K degrees, when 7.1 gave K;
        // without it the model has the Bessel term alone (the sentence says so).
        const double resolution_deg =
            result_.k && result_.k->result.k != 0.0 ? 1.0 / std::abs(result_.k->result.k) : 0.0;
        result_.bs->u_bs = metrology::zero_stability_uncertainty(
            result_.bs->bs.deg_h(), result_.bs->span_h, result_.bs->readings, resolution_deg,
            opts_.coverage);
        if (resolution_deg == 0.0) {
            result_.bs->u_bs->model += "; no K was measured, so the resolution term is left out";
        }
        if (rows.size() != 15) {
            flag("bs_readings",
                 "7.3 asks for 15 readings 5 min apart; " + std::to_string(rows.size()) + " given");
        }
    }

    // 7.4–7.7
    void analyze_e(const std::vector<const RawReading*>& rows) {
        Conditions conditions;
        for (const auto* r : rows) {
            const ConditionKey key{rate_key(*r->rate_deg_s), *r->pointing};
            Sequence& seq = conditions[key][*r->repeat];
            seq.rate_deg_s = *r->rate_deg_s;
            seq.pointing = *r->pointing;
            seq.repeat = *r->repeat;
            const auto [it, inserted] = seq.points.emplace(point_key(*r->point_deg), r);
            if (!inserted) {
                error(*r, Column::point_deg,
                      "duplicate reading: point " + number_text(*r->point_deg) + "° at " +
                          rate_label(*r->rate_deg_s) + ", " +
                          std::string{metrology::to_string(*r->pointing)} + ", repeat " +
                          std::to_string(*r->repeat) + " is already on line " +
                          std::to_string(it->second->row.line));
            }
        }
        const long long ref_rate = rate_key(opts_.reference_rate_deg_s);
        const Pointing ref_pointing = opts_.reference_pointing;
        const std::string ref_rate_text = rate_label(opts_.reference_rate_deg_s);
        const std::string ref_pointing_text{metrology::to_string(ref_pointing)};

        std::vector<const Sequence*> rate_sets;
        std::vector<const Sequence*> pointing_sets;
        for (const auto& [key, repeats] : conditions) {
            const bool ref_r = key.first == ref_rate;
            const bool ref_p = key.second == ref_pointing;
            if (!ref_r && !ref_p) {
                const RawReading& r = *first_repeat(repeats).points.begin()->second;
                error(r, Column::rate_deg_s,
                      "these E readings feed no item: Cv (7.6) compares rates with the axis " +
                          ref_pointing_text + ", Cg (7.7) compares pointings at " + ref_rate_text +
                          "; this sequence is at " + rate_label(*r.rate_deg_s) + " pointing " +
                          std::string{metrology::to_string(*r.pointing)});
            } else if (!ref_r) {
                rate_sets.push_back(&first_repeat(repeats));
            } else if (!ref_p) {
                pointing_sets.push_back(&first_repeat(repeats));
            }
        }
        const auto ref_it = conditions.find({ref_rate, ref_pointing});
        if (ref_it == conditions.end()) {
            if (!rate_sets.empty()) {
                error(*rate_sets.front()->points.begin()->second, Column::rate_deg_s,
                      "Cv (7.6) needs the reference sequence at " + ref_rate_text + " pointing " +
                          ref_pointing_text + ", and the file has none");
            }
            if (!pointing_sets.empty()) {
                error(*pointing_sets.front()->points.begin()->second, Column::pointing,
                      "Cg (7.7) needs the reference sequence pointing " + ref_pointing_text +
                          " at " + ref_rate_text + ", and the file has none");
            }
            return;
        }
        if (!sink_.empty()) {
            return;
        }
        // Appendix A's read delay, for every E reading in file order, on one convention with
        // the runner (docs/metrology.md "Read delay"): t_s is the mean of the reading's latch
        // times.
        for (const auto* r : rows) {
            check_read_delay(*r);
        }
        check_rotation_bound(conditions);
        const auto& ref_repeats = ref_it->second;
        const Sequence& ref = first_repeat(ref_repeats);
        for (const auto& [rep, seq] : ref_repeats) {
            for (const auto& [key, row] : seq.points) {
                if (row->t_s) {
                    max_reference_delay_s_ =
                        std::max(max_reference_delay_s_.value_or(0.0), *row->t_s);
                }
            }
        }

        // 7.4: E from the first repeat at the reference conditions.
        {
            std::vector<metrology::CalibrationPoint> points;
            for (const auto& [key, row] : ref.points) {
                points.push_back({Angle::degrees(*row->point_deg), Angle::degrees(*row->table_deg),
                                  Angle::degrees(*row->gyro_deg)});
            }
            DeviationOutcome out;
            out.result = metrology::angular_position_deviation(points);
            out.repeat = ref.repeat;
            result_.e = std::move(out);
        }

        // 7.5: R from every repeat at the reference conditions, when there are as many as
        // the catalogue's row asks for.
        if (ref_repeats.size() >= feeds(results::ItemId::R).minimum) {
            analyze_r(ref_repeats);
        }
        if (!rate_sets.empty()) {
            result_.cv = compare(ref, rate_sets, ref_rate_text, "Cv (7.6)", true);
        }
        if (!pointing_sets.empty()) {
            result_.cg = compare(ref, pointing_sets, ref_pointing_text, "Cg (7.7)", false);
        }
    }

    // Issue 11.3: 7.4's bound 2 s + θ/v holds a move of θ/v + v/a only when a ≥ v/2. Said once,
    // naming every rate of the data where the station's table is too slow for it.
    void check_rotation_bound(const Conditions& conditions) {
        const double a = result_.station.accel_deg_s2;
        std::string rates;
        long long last_key = 0;
        bool any = false;
        for (const auto& [key, repeats] : conditions) {
            const double v = first_repeat(repeats).rate_deg_s;
            if (a < v / 2.0 && !(any && key.first == last_key)) {
                rates += (any ? ", " : "") + number_text(v);
                any = true;
                last_key = key.first;
            }
        }
        if (any) {
            flag("rotation_bound",
                 "at " + rates + " deg/s the table's acceleration (" + number_text(a) +
                     " deg/s^2) is below v/2, so 7.4's literal bound 2 s + θ/v cannot be met; "
                     "the bound the procedure declares applies there (the session's records "
                     "state it)");
        }
    }

    void check_read_delay(const RawReading& row) {
        const double limit = result_.station.max_read_delay_s;
        if (row.t_s && *row.t_s > limit) {
            flag("read_delay", "point " + number_text(*row.point_deg) + "° (line " +
                                   std::to_string(row.row.line) + ") was read " +
                                   number_text(*row.t_s) + " s after its run started; " +
                                   "Appendix A bounds the drift for " + number_text(limit) + " s");
        }
    }

    void analyze_r(const std::map<int, Sequence>& repeats) {
        std::map<long long, metrology::PointRepeats> by_point;
        std::map<long long, const RawReading*> first_row;
        for (const auto& [rep, seq] : repeats) {
            for (const auto& [key, row] : seq.points) {
                auto& pr = by_point[key];
                pr.nominal = Angle::degrees(*row->point_deg);
                pr.deviations.push_back(Angle::degrees(*row->gyro_deg - *row->table_deg));
                first_row.emplace(key, row);
            }
        }
        std::vector<metrology::PointRepeats> points;
        for (auto& [key, pr] : by_point) {
            if (pr.deviations.size() < 2) {
                error(*first_row[key], Column::repeat,
                      "R (7.5) needs at least two repeats at every point; point " +
                          number_text(pr.nominal.deg()) + "° has only one");
            }
            points.push_back(std::move(pr));
        }
        if (!sink_.empty()) {
            return;
        }
        result_.r = metrology::repeatability(points);
        {
            // Issue 23.4: u(R) from the worst point's own degrees of freedom.
            const auto& rp = result_.r->points;
            const auto worst = std::find_if(rp.begin(), rp.end(),
                                            [&](const auto& p) { return p.r == result_.r->r; });
            const std::size_t worst_repeats =
                worst != rp.end() ? worst->repeats : result_.r->min_repeats;
            result_.r->u_r = metrology::repeatability_uncertainty(result_.r->r.arcsec(),
                                                                  worst_repeats, opts_.coverage);
        }
        // Supplementary to 7.4 (SPEC Decision): E over the mean of the repeats at each point.
        double worst = 0.0;
        for (const auto& pr : points) {
            std::vector<double> e_arcsec;
            for (Angle e : pr.deviations) {
                e_arcsec.push_back(e.arcsec());
            }
            worst = std::max(worst, std::abs(metrology::mean(e_arcsec)));
        }
        result_.e->mean_over_repeats_arcsec = worst;
        if (result_.r->min_repeats < 10) {
            flag("r_repeats", "7.5 asks for ten repeats; the fewest at any point is " +
                                  std::to_string(result_.r->min_repeats));
        }
    }

    std::optional<ConsistencyOutcome> compare(const Sequence& ref,
                                              const std::vector<const Sequence*>& others,
                                              const std::string& ref_label, const char* item,
                                              bool by_rate) {
        const std::size_t before = sink_.size();
        for (const Sequence* seq : others) {
            for (const auto& [key, row] : seq->points) {
                const auto ref_row = ref.points.find(key);
                if (ref_row == ref.points.end()) {
                    error(*row, Column::point_deg,
                          std::string{item} + ": no reference reading (" + ref_label +
                              ") at point " + number_text(*row->point_deg) + "°");
                } else if (std::abs(*row->point_deg) < kMinRelativePointDeg ||
                           std::abs(*ref_row->second->gyro_deg) < kMinRelativePointDeg) {
                    // 7.6/7.7 divide by |M_ref,i|: at (or next to) 0° that is no relative
                    // change but noise over nothing.
                    error(*ref_row->second, Column::gyro_deg,
                          std::string{item} + ": the reference reading at point " +
                              number_text(*row->point_deg) +
                              "° is zero or within 1″ of it, so no relative change can be "
                              "formed (use calibration points away from 0°)");
                }
            }
        }
        if (sink_.size() != before) {
            return std::nullopt;
        }
        ConsistencyOutcome out;
        out.variant = opts_.consistency;
        out.reference = ref_label;
        std::vector<metrology::ConsistencySet> sets;
        for (const Sequence* seq : others) {
            std::string label = by_rate ? rate_label(seq->rate_deg_s)
                                        : std::string{metrology::to_string(seq->pointing)};
            out.conditions.push_back(label);
            sets.push_back(consistency_set(*seq, std::move(label)));
        }
        out.result = metrology::consistency(consistency_set(ref, ref_label), sets);
        consistency_uncertainty(out, ref, others);
        return out;
    }

    // The tilt-coupled Earth rate in the difference of the two readings at `key`: the part of
    // Ωe perpendicular to the axis, √(Ωe² − Ω_along²) (up: Ωe·cos φ, north: Ωe·sin φ, east:
    // Ωe), through sin ψ, over each reading's delay, /√3. At one pointing (Cv) both readings
    // share the tilt's azimuth, so the term is over the difference of their delays; at two
    // pointings (Cg) the terms are taken as independent and combined in quadrature.
    double earth_term_arcsec(const ConsistencyOutcome& out, const Sequence& ref,
                             const std::vector<const Sequence*>& others, long long key) const {
        if (!result_.station.latitude_deg) {
            return 0.0;
        }
        const double phi = *result_.station.latitude_deg;
        const double sin_psi = std::sin(result_.station.tilt_deg * std::numbers::pi / 180.0);
        const double omega = metrology::kEarthRate.deg_s() * kArcsecPerDeg;
        const auto perpendicular = [&](Pointing p) {
            const double along = metrology::earth_rate_along(p, phi).deg_s() * kArcsecPerDeg;
            return std::sqrt(std::max(0.0, omega * omega - along * along)) * sin_psi;
        };
        const auto ref_row = ref.points.find(key);
        for (std::size_t i = 0; i < others.size(); ++i) {
            if (out.conditions[i] != out.result.worst_condition) {
                continue;
            }
            const auto row = others[i]->points.find(key);
            if (row == others[i]->points.end() || !row->second->t_s || !ref_row->second->t_s) {
                return 0.0;
            }
            const double t_c = *row->second->t_s;
            const double t_ref = *ref_row->second->t_s;
            if (others[i]->pointing == ref.pointing) {
                return perpendicular(ref.pointing) * std::abs(t_c - t_ref) / std::sqrt(3.0);
            }
            return std::hypot(perpendicular(others[i]->pointing) * t_c,
                              perpendicular(ref.pointing) * t_ref) /
                   std::sqrt(3.0);
        }
        return 0.0;
    }

    // u(Cv) or u(Cg) at the worst point (issue 11.6), when R is known: the two single readings'
    // repeatability and the Earth-rate term above. A result below its expanded uncertainty
    // cannot be told from zero and is marked below resolution.
    void consistency_uncertainty(ConsistencyOutcome& out, const Sequence& ref,
                                 const std::vector<const Sequence*>& others) const {
        if (!result_.r) {
            return;
        }
        const long long key = point_key(out.result.worst_point.deg());
        const auto ref_row = ref.points.find(key);
        if (ref_row == ref.points.end()) {
            return;
        }
        const Angle earth = Angle::arcseconds(earth_term_arcsec(out, ref, others, key));
        out.earth_term_arcsec = earth.arcsec();
        const Angle drift = drift_term(out, ref, others, key);
        out.drift_term_arcsec = drift.arcsec();
        const Angle m_ref = Angle::degrees(*ref_row->second->gyro_deg);
        out.u_percent =
            metrology::consistency_uncertainty_percent(result_.r->r, earth, m_ref, drift);
        // Welch–Satterthwaite (JJF 1059.1 §4.5.3.3): √2·R carries R's ν; the Earth and drift
        // bounds are Type B, ν = ∞.
        const double u_r =
            std::sqrt(2.0) * result_.r->r.arcsec() / std::abs(m_ref.arcsec()) * 100.0;
        const double nu_r = static_cast<double>(result_.r->min_repeats - 1);
        const double u4 = std::pow(*out.u_percent, 4);
        out.nu_eff = u_r > 0.0 ? u4 / (std::pow(u_r, 4) / nu_r) : metrology::kInfiniteDof;
        out.k = coverage_k(out.nu_eff);
        out.below_resolution = out.value() < out.k * *out.u_percent;
    }

    // Issue 23.4: the zero drift over the two compared readings' runs, with the drift bound
    // of Appendix A's u(θz) (the station's, or the session's range-based Bs if larger). A
    // reading without its time is taken at 7.4's rotation bound, 2 s + θ/v.
    Angle drift_term(const ConsistencyOutcome& out, const Sequence& ref,
                     const std::vector<const Sequence*>& others, long long key) const {
        double d_deg_h = result_.station.drift_deg_h;
        if (result_.bs) {
            d_deg_h = std::max(d_deg_h, result_.bs->range_based.deg_h());
        }
        const auto delay = [](const Sequence& seq, const RawReading& row) {
            return row.t_s ? *row.t_s : 2.0 + std::abs(*row.point_deg) / seq.rate_deg_s;
        };
        const auto ref_row = ref.points.find(key);
        for (std::size_t i = 0; i < others.size(); ++i) {
            if (out.conditions[i] != out.result.worst_condition) {
                continue;
            }
            const auto row = others[i]->points.find(key);
            if (row == others[i]->points.end() || ref_row == ref.points.end()) {
                return Angle{};
            }
            return metrology::consistency_drift_term(AngularRate::deg_per_h(d_deg_h),
                                                     delay(*others[i], *row->second),
                                                     delay(ref, *ref_row->second));
        }
        return Angle{};
    }

    // The coverage factor of an item with ν_eff (issue 23.7): the fixed k in use, or
    // t95(⌊ν_eff⌋) under Welch–Satterthwaite, as metrology::expand does for E.
    double coverage_k(double nu_eff) const {
        if (opts_.coverage.method == metrology::Coverage::Method::fixed_k) {
            return opts_.coverage.k;
        }
        const double nu = std::isfinite(nu_eff) ? std::max(std::floor(nu_eff), 1.0) : nu_eff;
        return metrology::student_t_coverage_factor(opts_.coverage.probability, nu);
    }

    // Conformity (JJF 1059.1, ILAC-G8, CNAS-GL015) where the station gives a limit and the
    // item's uncertainty is known; without limits, no statement.
    void assess_conformity() {
        const auto rule = result_.station.guarded_acceptance
                              ? metrology::DecisionRule::guarded_acceptance
                              : metrology::DecisionRule::simple_acceptance;
        const StationInputs& st = result_.station;
        if (st.mpe_e_arcsec && result_.e && result_.uncertainty) {
            const auto& u = *result_.uncertainty;
            // The signed extreme Eᵢ is the value judged against ±MPE, with U as reported.
            // With U from the Monte Carlo, its u(y) is the PDF's standard deviation.
            const double sd = u.u_from_monte_carlo && u.monte_carlo
                                  ? u.monte_carlo->standard_uncertainty
                                  : u.expanded.uc;
            const metrology::MeasuredValue y{result_.e->result.signed_extreme.arcsec(), sd,
                                             u.u_reported, u.expanded.k};
            const auto limits = metrology::ToleranceLimits::symmetric_mpe(*st.mpe_e_arcsec);
            AnalysisResult::Conformity c{"E",
                                         "±" + number_text(*st.mpe_e_arcsec) + "″",
                                         metrology::assess_conformity(y, limits, rule),
                                         std::nullopt,
                                         {}};
            // Issue 23.7: every point at once, not only the extreme one.
            std::vector<double> e_i;
            for (const auto& p : result_.e->result.points) {
                e_i.push_back(p.deviation.arcsec());
            }
            c.probability_all_points = metrology::joint_probability_of_conformance(e_i, sd, limits);
            c.probability_all_points_method =
                "the probability that every |E_i| <= MPE: the product over the " +
                std::to_string(e_i.size()) +
                " points of each one's probability of conformance, each E_i normal with u = " +
                number_text(sd) + "″ and the points taken as independent";
            result_.conformity.push_back(std::move(c));
        }
        // A maximum with the value's u and k; the guard band is U = k·u rounded up to two
        // significant digits, as a reported U is (JJF 1059.1 §5.3.8; issue 23.7).
        const auto at_most = [&](const char* item, const std::string& unit, double value, double u,
                                 double k, const std::optional<double>& max) {
            if (!max || !(u > 0.0)) {
                return;
            }
            metrology::ToleranceLimits limits;
            limits.upper = *max;
            const double band = metrology::round_up_significant(k * u, 2);
            result_.conformity.push_back(
                {item,
                 "≤ " + number_text(*max) + " " + unit,
                 metrology::assess_conformity({value, u, band, k}, limits, rule),
                 std::nullopt,
                 {}});
        };
        const auto one_sided = [&](const char* item, const std::optional<ConsistencyOutcome>& c,
                                   const std::optional<double>& max) {
            if (c && c->u_percent) {
                at_most(item, "%", c->value(), *c->u_percent, c->k, max);
            }
        };
        one_sided("Cv", result_.cv, st.max_cv_percent);
        one_sided("Cg", result_.cg, st.max_cg_percent);
        // Kl, Bs and R with the uncertainty of their own model (item_uncertainty.hpp).
        const auto item = [&](const char* name, const std::string& unit, double value,
                              const std::optional<metrology::ItemUncertainty>& u,
                              const std::optional<double>& max) {
            if (u) {
                at_most(name, unit, value, u->u, u->k, max);
            }
        };
        if (result_.k && result_.k->result.linearity_percent) {
            item("Kl", "%", *result_.k->result.linearity_percent, result_.k->result.u_linearity,
                 st.max_kl_percent);
        }
        if (result_.bs) {
            item("Bs", "°/h", result_.bs->bs.deg_h(), result_.bs->u_bs, st.max_bs_deg_h);
        }
        if (result_.r) {
            item("R", "″", result_.r->r.arcsec(), result_.r->u_r, st.max_r_arcsec);
        }
    }

    // The result value every output renders (issue 23.1): the seven items, then each
    // supplementary item's formula over the same readings.
    void build_results() {
        std::vector<results::ItemResult> extra;
        if (opts_.static_record) {
            allan_items(extra);
        }
        for (const auto& s : opts_.supplementary) {
            const auto measured = s.formula ? s.formula(data_, result_) : std::nullopt;
            extra.push_back(measured ? results::make_item(s.row, *measured)
                                     : results::unmeasured_item(s.row));
        }
        result_.results = build_result_set(result_, extra);
    }

    // Issue 27: the static record's Allan deviation and its five noise terms, each a
    // supplementary item with the slope-method fit's u and k = 2; a term the record does not
    // resolve is an item "not resolved" (analysed, no value), never "not measured".
    void allan_items(std::vector<results::ItemResult>& extra) {
        try {
            result_.allan = metrology::allan_analysis(*opts_.static_record);
        } catch (const std::invalid_argument& e) {
            throw InputError(Diagnostic{{}, "static_record", e.what()});
        }
        const auto& n = result_.allan->noise;
        const std::array<const std::optional<metrology::NoiseCoefficient>*, 5> terms = {
            &n.quantization_arcsec, &n.arw_deg_sqrt_h, &n.bias_instability_deg_h,
            &n.rrw_deg_h_sqrt_h, &n.rate_ramp_deg_h2};
        const auto& rows = results::allan_rows();
        for (std::size_t i = 0; i < rows.size(); ++i) {
            const auto& c = *terms[i];
            if (!c) {
                extra.push_back(results::unresolved_item(rows[i]));
                continue;
            }
            results::Measured m;
            m.value = c->value;
            m.u = c->u;
            m.k = 2.0;
            char model[160];
            std::snprintf(model, sizeof model,
                          "%s; the line fitted over τ = %g to %g s (%zu points)",
                          std::string{rows[i].uncertainty_model}.c_str(), c->tau_first_s,
                          c->tau_last_s, c->points);
            m.model = model;
            extra.push_back(results::make_item(rows[i], m));
        }
    }

    // Appendix A, with Type A from this session's R, its largest read delay and its Bs.
    void analyze_uncertainty() {
        metrology::AppendixAInputs in;
        in.table_mpe_arcsec = result_.station.table_mpe_arcsec;
        in.tilt_deg = result_.station.tilt_deg;
        in.drift_deg_h = result_.station.drift_deg_h;
        in.max_read_delay_s = result_.station.max_read_delay_s;
        if (max_reference_delay_s_ && *max_reference_delay_s_ > 0.0) {
            in.max_read_delay_s = *max_reference_delay_s_;
            in.read_delay_measured = true;
        }
        if (result_.bs) {
            in.measured_drift_deg_h = result_.bs->range_based.deg_h();
        }
        in.latitude_deg = result_.station.latitude_deg;
        in.repeatability_arcsec = result_.r->r.arcsec();
        in.repeats = result_.r->min_repeats;
        result_.uncertainty =
            report_uncertainty(metrology::appendix_a_budget(in), opts_.coverage, opts_.mc_seed);
    }

    const RawDataSet& data_;
    AnalysisOptions opts_;
    std::optional<double> max_reference_delay_s_;  // the largest t_s behind E and R
    AnalysisResult result_;
    DiagnosticSink sink_;
};

}  // namespace

UncertaintyOutcome report_uncertainty(metrology::UncertaintyBudget budget,
                                      const metrology::Coverage& coverage, std::uint64_t seed) {
    UncertaintyOutcome out;
    out.budget = std::move(budget);
    out.expanded = metrology::expand(out.budget, coverage);
    out.uc_reported = metrology::round_up_significant(out.expanded.uc, 2);
    double u = out.expanded.u_expanded;
    try {
        metrology::MonteCarloOptions mc;
        mc.probability = out.expanded.probability.value_or(0.95);
        mc.seed = seed;
        mc.tolerance_scale = kValidationToleranceScale;
        out.monte_carlo = metrology::propagate_monte_carlo(out.budget, mc);
        // The budget's errors are centred on zero: the GUM estimate is 0 in that frame.
        out.validation = metrology::validate_gum(0.0, out.expanded, *out.monte_carlo);
        if (!out.validation->validated) {
            out.u_from_monte_carlo = true;
            u = out.monte_carlo->centred_half_width;
        }
    } catch (const std::invalid_argument& e) {
        out.monte_carlo.reset();
        out.validation.reset();
        out.monte_carlo_note = e.what();
    }
    out.u_reported = metrology::round_up_significant(u, 2);
    // JJF 1059.1 §5.3.8: U has at most two significant digits, and the result and the
    // components are given to U's last digit; u_c keeps its own two digits.
    out.quantum = metrology::last_digit_quantum(out.u_reported, 2);
    out.uc_quantum = metrology::last_digit_quantum(out.uc_reported, 2);
    for (const auto& c : out.budget.components) {
        out.components_reported.push_back(
            metrology::round_up_to(c.standard_uncertainty(), out.quantum));
    }
    return out;
}

AnalysisResult analyze(const RawDataSet& data, const StationInputs& station,
                       const AnalysisOptions& options) {
    return Analyzer(data, station, options).run();
}

}  // namespace gyrocal::analysis
