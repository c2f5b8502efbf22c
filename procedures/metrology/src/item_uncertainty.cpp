// The uncertainty models of Kl, Bs and R (issue 23.4); see item_uncertainty.hpp.

#include "gyrocal/metrology/item_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "gyrocal/api/units.hpp"

namespace gyrocal::metrology {

namespace {

UncertaintyComponent standard(std::string name, std::string source, EvaluationType type, double u,
                              double sensitivity, double dof) {
    UncertaintyComponent c;
    c.name = std::move(name);
    c.source = std::move(source);
    c.type = type;
    c.distribution = Distribution::normal;  // u is already a standard uncertainty
    c.half_width = u;
    c.sensitivity = sensitivity;
    c.dof = dof;
    return c;
}

}  // namespace

ItemUncertainty item_uncertainty(const UncertaintyBudget& budget, const Coverage& coverage,
                                 std::string model) {
    const ExpandedUncertainty e = expand(budget, coverage);
    ItemUncertainty out;
    out.u = e.uc;
    out.k = e.k;
    out.expanded = e.u_expanded;
    out.nu_eff = e.nu_eff;
    out.model = std::move(model);
    return out;
}

ItemUncertainty linearity_uncertainty(std::span<const double> k_i, std::span<const double> u_k_i,
                                      std::span<const double> theta_deg, double table_mpe_arcsec,
                                      const Coverage& coverage) {
    const std::size_t n = k_i.size();
    if (n < 2 || u_k_i.size() != n || theta_deg.size() != n) {
        throw std::invalid_argument("u(Kl): needs at least two runs, each with u(K_i) and theta");
    }
    if (!(table_mpe_arcsec >= 0.0) || !std::isfinite(table_mpe_arcsec)) {
        throw std::invalid_argument("u(Kl): the table's MPE must be finite and >= 0");
    }
    double sum = 0.0;
    for (const double v : k_i) {
        sum += v;
    }
    const double k = sum / static_cast<double>(n);
    if (!(k != 0.0) || !std::isfinite(k)) {
        throw std::invalid_argument("u(Kl): K must be finite and non-zero");
    }
    const auto [lo, hi] = std::minmax_element(k_i.begin(), k_i.end());
    const auto i_lo = static_cast<std::size_t>(lo - k_i.begin());
    const auto i_hi = static_cast<std::size_t>(hi - k_i.begin());
    const double kl = 100.0 * (*hi - *lo) / k;
    // 6.1 / Appendix A u(p): the stop's positioning, MPE/√3, in degrees.
    const double u_theta_deg = table_mpe_arcsec / kArcsecPerDeg / std::sqrt(3.0);

    UncertaintyBudget b;
    b.measurand = "scale-factor linearity Kl";
    b.unit = "%";
    for (std::size_t j = 0; j < n; ++j) {
        if (!(theta_deg[j] != 0.0) || !std::isfinite(theta_deg[j])) {
            throw std::invalid_argument("u(Kl): a run's angle is zero or not finite");
        }
        const double u_pos = std::abs(k_i[j]) * u_theta_deg / std::abs(theta_deg[j]);
        const double u_kj = std::hypot(u_k_i[j], u_pos);
        const double c = 100.0 * ((j == i_hi ? 1.0 : 0.0) - (j == i_lo ? 1.0 : 0.0)) / k -
                         kl / (static_cast<double>(n) * k);
        b.components.push_back(standard("u(K" + std::to_string(j + 1) + ")",
                                        "count resolution and table positioning", EvaluationType::B,
                                        u_kj, c, kInfiniteDof));
    }
    return item_uncertainty(
        b, coverage,
        "u(Kl) propagates each K_i's count resolution (1/√6 count over θ_i) and the table's "
        "positioning (MPE/√3 at the stop) through Kl = (max K_i − min K_i)/K × 100 %, the runs "
        "independent (JJF 1059.1 4.4.2)");
}

ItemUncertainty zero_stability_uncertainty(double bs_deg_h, double span_h, std::size_t readings,
                                           double resolution_deg, const Coverage& coverage) {
    if (!(bs_deg_h >= 0.0) || !std::isfinite(bs_deg_h) || !(span_h > 0.0) ||
        !std::isfinite(span_h) || readings < 2 || !(resolution_deg >= 0.0) ||
        !std::isfinite(resolution_deg)) {
        throw std::invalid_argument(
            "u(Bs): needs Bs >= 0, T > 0, two readings and a resolution >= 0");
    }
    const double nu = static_cast<double>(readings - 1);
    UncertaintyBudget b;
    b.measurand = "zero stability Bs";
    b.unit = "deg/h";
    // GUM E.4.3: the relative standard deviation of a Bessel s is ≈ 1/√(2ν).
    b.components.push_back(standard("u(s)/T", "Bessel s of the readings, nu = n - 1",
                                    EvaluationType::A, bs_deg_h / std::sqrt(2.0 * nu), 1.0, nu));
    if (resolution_deg > 0.0) {
        b.components.push_back(
            standard("u(res)/T", "reading resolution, uniform within ±δ/2", EvaluationType::B,
                     resolution_deg / std::sqrt(12.0) / span_h, 1.0, kInfiniteDof));
    }
    return item_uncertainty(
        b, coverage,
        "u(Bs) combines the uncertainty of a Bessel standard deviation of n readings, "
        "s/√(2(n − 1)) with n − 1 degrees of freedom (GUM E.4.3), and the readings' "
        "resolution of one count, δ/√12, both over T (JJF 1059.1 4.4.2)");
}

ItemUncertainty repeatability_uncertainty(double r_arcsec, std::size_t repeats,
                                          const Coverage& coverage) {
    if (!(r_arcsec >= 0.0) || !std::isfinite(r_arcsec) || repeats < 2) {
        throw std::invalid_argument("u(R): needs R >= 0 and at least two repeats");
    }
    const double nu = static_cast<double>(repeats - 1);
    UncertaintyBudget b;
    b.measurand = "angular position repeatability R";
    b.unit = "arcsec";
    b.components.push_back(standard("u(R)", "Bessel s at the worst point, nu = n - 1",
                                    EvaluationType::A, r_arcsec / std::sqrt(2.0 * nu), 1.0, nu));
    return item_uncertainty(
        b, coverage,
        "u(R) is that of the Bessel standard deviation at the worst point, R/√(2(n − 1)) with "
        "n − 1 degrees of freedom, n its repeats (GUM E.4.3, JJF 1059.1 4.3.2)");
}

}  // namespace gyrocal::metrology
