#include "gyrocal/analysis/result_set.hpp"

#include <cmath>
#include <map>

#include "gyrocal/analysis/analyze.hpp"

namespace gyrocal::analysis {

namespace {

using results::ItemId;
using results::Measured;

// The coverage factor of the items without a ν_eff of their own (K, Cv, Cg): the fixed k in use,
// or 2 under Welch–Satterthwaite (as the analysis's consistency_uncertainty).
double item_k(const AnalysisResult& a) {
    return a.options.coverage.method == metrology::Coverage::Method::fixed_k ? a.options.coverage.k
                                                                             : 2.0;
}

// An item whose uncertainty is metrology's ItemUncertainty (Kl, Bs, R; issue 23.4): carried
// when set, else the value alone ("U not evaluated").
// ν_eff is stated only where it chose k (--welch), not beside a fixed k.
bool welch(const AnalysisResult& a) {
    return a.options.coverage.method != metrology::Coverage::Method::fixed_k;
}

Measured with_item_uncertainty(double value, const std::optional<metrology::ItemUncertainty>& u,
                               bool state_nu) {
    Measured m{value, std::nullopt, 2.0, std::nullopt, std::nullopt, {}};
    if (u) {
        m.u = u->u;
        m.k = u->k;
        if (state_nu && std::isfinite(u->nu_eff)) {
            m.nu_eff = u->nu_eff;
        }
        m.model = u->model;
    }
    return m;
}

// E's uncertainty is the Appendix A budget's U as reported (rounded up, JJF 1059.1 §5.3.8),
// from the GUM or, where the GUM failed its validation, the Monte Carlo's interval.
results::ItemResult e_item(const results::ItemDefinition& row, const AnalysisResult& a) {
    const double value = a.e->result.e.arcsec();
    if (!a.uncertainty) {
        return results::make_item(row, {value, std::nullopt, 2.0, std::nullopt, std::nullopt, {}});
    }
    const UncertaintyOutcome& u = *a.uncertainty;
    results::ItemResult item =
        results::make_item(row, {value, u.expanded.uc, u.expanded.k, u.expanded.probability,
                                 std::nullopt, std::string{row.uncertainty_model}});
    results::ItemUncertainty& iu = *item.uncertainty;
    iu.expanded = u.u_reported;
    // ν_eff is stated where it chose k (Welch–Satterthwaite gives a probability), not beside a
    // fixed k.
    if (u.expanded.probability && std::isfinite(u.expanded.nu_eff)) {
        iu.nu_eff = u.expanded.nu_eff;
    }
    if (u.u_from_monte_carlo && u.monte_carlo) {
        iu.source = results::UncertaintySource::monte_carlo;
        iu.standard = u.monte_carlo->standard_uncertainty;
        iu.probability = u.monte_carlo->probability;
        // The half-width of the centred interval that holds p (issue 23.3), as U's source.
        iu.unrounded = u.monte_carlo->centred_half_width;
    } else {
        iu.unrounded = u.expanded.u_expanded;
    }
    item.quantum = u.quantum;
    item.decimals = results::decimals_for(u.quantum);
    item.below_u = std::abs(value) < iu.expanded;
    return item;
}

std::optional<results::ItemResult> clause5_item(const results::ItemDefinition& row,
                                                const AnalysisResult& a) {
    const ItemId id = row.id;
    if (id == ItemId::K && a.k) {
        return results::make_item(
            row, {a.k->result.k, a.k->result.u_k, item_k(a), std::nullopt, std::nullopt, {}});
    }
    if (id == ItemId::Kl && a.k && a.k->result.linearity_percent) {
        return results::make_item(row, with_item_uncertainty(*a.k->result.linearity_percent,
                                                             a.k->result.u_linearity, welch(a)));
    }
    if (id == ItemId::Bs && a.bs) {
        return results::make_item(row,
                                  with_item_uncertainty(a.bs->bs.deg_h(), a.bs->u_bs, welch(a)));
    }
    if (id == ItemId::E && a.e) {
        return e_item(row, a);
    }
    if (id == ItemId::R && a.r) {
        return results::make_item(row, with_item_uncertainty(a.r->r.arcsec(), a.r->u_r, welch(a)));
    }
    const auto consistency = [&](const ConsistencyOutcome& c) {
        // Under --welch k is t95(ν_eff), stated beside it.
        const std::optional<double> nu =
            welch(a) && std::isfinite(c.nu_eff) ? std::optional<double>{c.nu_eff} : std::nullopt;
        return results::make_item(row, {c.value(), c.u_percent, c.k, std::nullopt, nu, {}});
    };
    if (id == ItemId::Cv && a.cv) {
        return consistency(*a.cv);
    }
    if (id == ItemId::Cg && a.cg) {
        return consistency(*a.cg);
    }
    return std::nullopt;
}

// The flags that bear on one item, by their code (analyze.cpp raises them).
bool flag_bears_on(const std::string& code, ItemId id) {
    static const std::map<std::string, ItemId> kOwner = {
        {"k_runs", ItemId::K},        {"k_earth_rate", ItemId::K}, {"bs_readings", ItemId::Bs},
        {"r_repeats", ItemId::R},     {"read_delay", ItemId::E},   {"rotation_bound", ItemId::E},
        {"k_plausibility", ItemId::K}};
    const auto it = kOwner.find(code);
    return it != kOwner.end() && it->second == id;
}

void attach(results::ItemResult& item, const AnalysisResult& a) {
    for (const auto& c : a.conformity) {
        if (c.item != item.id().symbol()) {
            continue;
        }
        const auto& s = c.statement;
        item.conformity = results::ItemConformity{c.limit_text,
                                                  std::string{metrology::to_string(s.rule)},
                                                  std::string{metrology::to_string(s.verdict)},
                                                  s.within_limits,
                                                  s.guard_band,
                                                  s.probability_of_conformance};
    }
    for (const auto& f : a.flags) {
        if (flag_bears_on(f.code, item.id())) {
            item.flags.push_back(f.code);
        }
    }
}

// Points on a nano-degree grid, as the analysis keys them.
long long point_key(double point_deg) {
    return std::llround(point_deg * 1e9);
}

}  // namespace

results::ResultSet build_result_set(const AnalysisResult& a,
                                    const std::vector<results::ItemResult>& supplementary) {
    results::ResultSet set;
    for (const auto& row : results::Catalogue::appendix_b().items()) {
        auto item = clause5_item(row, a);
        set.items.push_back(item ? std::move(*item) : results::unmeasured_item(row));
        attach(set.items.back(), a);
    }
    for (const auto& item : supplementary) {
        set.items.push_back(item);
        attach(set.items.back(), a);
    }
    if (a.e) {
        std::map<long long, const metrology::PointRepeatability*> r_at;
        if (a.r) {
            for (const auto& p : a.r->points) {
                r_at[point_key(p.nominal.deg())] = &p;
            }
        }
        for (const auto& p : a.e->result.points) {
            results::PointResult point;
            point.nominal_deg = p.nominal.deg();
            point.e_arcsec = p.deviation.arcsec();
            point.repeats = 1;
            if (const auto it = r_at.find(point_key(point.nominal_deg)); it != r_at.end()) {
                point.r_arcsec = it->second->r.arcsec();
                point.repeats = it->second->repeats;
            }
            set.points.push_back(point);
        }
        set.point_decimals = set.at(ItemId::E).uncertainty ? set.at(ItemId::E).decimals : 2;
    }
    for (const auto& f : a.flags) {
        set.flags.push_back({f.code, f.message});
    }
    return set;
}

}  // namespace gyrocal::analysis
