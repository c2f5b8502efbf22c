#include "gyrocal/metrology/consistency.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

namespace gyrocal::metrology {

namespace {

constexpr double kPointToleranceDeg = 1e-9;

const ConsistencyReading* find_point(const ConsistencySet& set, Angle nominal) {
    for (const auto& r : set.readings) {
        if (std::abs(r.nominal.deg() - nominal.deg()) <= kPointToleranceDeg) {
            return &r;
        }
    }
    return nullptr;
}

std::string point_name(Angle a) {
    std::string text = std::to_string(a.deg());
    text.erase(text.find_last_not_of('0') + 1);
    if (!text.empty() && text.back() == '.') {
        text.pop_back();
    }
    return text + "°";
}

}  // namespace

ConsistencyResult consistency(const ConsistencySet& reference,
                              std::span<const ConsistencySet> others) {
    if (reference.readings.empty()) {
        throw std::invalid_argument("reference condition '" + reference.condition +
                                    "' has no readings");
    }
    ConsistencyResult result;
    result.worst_condition = reference.condition;
    result.worst_point = reference.readings.front().nominal;
    std::vector<std::vector<ConsistencyChange>> per_condition(others.size());
    for (const auto& ref : reference.readings) {
        // The range variant spans every condition at this point, the reference included.
        double lo = ref.gyro.deg();
        double hi = ref.gyro.deg();
        bool compared = false;
        for (const auto& set : others) {
            const ConsistencyReading* r = find_point(set, ref.nominal);
            if (r == nullptr) {
                continue;
            }
            compared = true;
            if (ref.gyro.deg() == 0.0) {
                throw std::invalid_argument("reference reading at " + point_name(ref.nominal) +
                                            " is zero: no relative change can be formed");
            }
            const double denom = std::abs(ref.gyro.deg());
            // 7.6/7.7 (Decision): |M_c,i − M_ref,i| / |M_ref,i| × 100 %
            const double change = std::abs(r->gyro.deg() - ref.gyro.deg()) / denom * 100.0;
            per_condition[static_cast<std::size_t>(&set - others.data())].push_back(
                {set.condition, ref.nominal, change});
            if (change > result.from_reference_percent) {
                result.from_reference_percent = change;
                result.worst_condition = set.condition;
                result.worst_point = ref.nominal;
            }
            lo = std::min(lo, r->gyro.deg());
            hi = std::max(hi, r->gyro.deg());
        }
        if (compared) {
            // Alternative: (max_c M_c,i − min_c M_c,i) / |M_ref,i| × 100 %
            result.range_percent =
                std::max(result.range_percent, (hi - lo) / std::abs(ref.gyro.deg()) * 100.0);
        }
    }
    for (const auto& set : others) {
        for (const auto& r : set.readings) {
            if (find_point(reference, r.nominal) == nullptr) {
                throw std::invalid_argument("condition '" + set.condition + "' has a reading at " +
                                            point_name(r.nominal) + " but the reference '" +
                                            reference.condition + "' has none there");
            }
        }
    }
    for (auto& changes : per_condition) {
        result.changes.insert(result.changes.end(), std::make_move_iterator(changes.begin()),
                              std::make_move_iterator(changes.end()));
    }
    return result;
}

double consistency_uncertainty_percent(Angle repeatability, Angle earth_term, Angle reference,
                                       Angle drift_term) {
    const double r = repeatability.arcsec();
    const double e = earth_term.arcsec();
    const double z = drift_term.arcsec();
    const double m = std::abs(reference.arcsec());
    if (!(std::isfinite(r) && r >= 0.0) || !(std::isfinite(e) && e >= 0.0) ||
        !(std::isfinite(z) && z >= 0.0)) {
        throw std::invalid_argument(
            "Cv/Cg uncertainty: R, the Earth term and the drift term must be >= 0");
    }
    if (!(m > 0.0) || !std::isfinite(m)) {
        throw std::invalid_argument("Cv/Cg uncertainty: the reference reading must be non-zero");
    }
    return std::sqrt(2.0 * r * r + e * e + z * z) / m * 100.0;
}

Angle consistency_drift_term(AngularRate drift_bound, double t_c_s, double t_ref_s) {
    const double d = drift_bound.deg_s();
    if (!(std::isfinite(d) && d >= 0.0) || !(std::isfinite(t_c_s) && t_c_s >= 0.0) ||
        !(std::isfinite(t_ref_s) && t_ref_s >= 0.0)) {
        throw std::invalid_argument("Cv/Cg drift term: D and the delays must be finite and >= 0");
    }
    return Angle::degrees(std::hypot(d * t_c_s, d * t_ref_s) / std::sqrt(3.0));
}

}  // namespace gyrocal::metrology
