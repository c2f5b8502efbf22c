#include "gyrocal/report/results_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "gyrocal/report/allan_json.hpp"
#include "gyrocal/results/result_set.hpp"

namespace gyrocal::report {

namespace {

using json = nlohmann::ordered_json;

json finite_or_null(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

json k_json(const analysis::ScaleFactorOutcome& k) {
    json ki = json::array();
    for (double v : k.result.k_i) {
        ki.push_back(v);
    }
    json j = {
        {"value", k.result.k},
        {"unit", "counts/deg"},
        {"Ki", ki},
        {"u_Ki", k.result.u_k_i},
        {"u", k.result.u_k},
        {"runs", k.runs},
        {"lsq", k.result.lsq ? json(k.result.lsq->slope) : json(nullptr)},
        {"lsq_intercept_counts", k.result.lsq ? json(k.result.lsq->intercept) : json(nullptr)},
        {"earth_rate_corrected", k.result.earth_rate_corrected},
        {"earth_rate_deg_h", k.earth_rate_deg_h ? json(*k.earth_rate_deg_h) : json(nullptr)}};
    return j;
}

json consistency_json(const analysis::ConsistencyOutcome& c) {
    return {
        {"value", c.value()},
        {"unit", "%"},
        {"variant", c.variant == metrology::ConsistencyVariant::range ? "range" : "from_reference"},
        {"from_reference", c.result.from_reference_percent},
        {"range", c.result.range_percent},
        {"reference", c.reference},
        {"conditions", c.conditions},
        {"worst",
         {{"condition", c.result.worst_condition}, {"point_deg", c.result.worst_point.deg()}}},
        {"u", c.u_percent ? json(*c.u_percent) : json(nullptr)},
        {"U", c.u_percent ? json(c.k * *c.u_percent) : json(nullptr)},
        {"k", c.k},
        {"nu_eff", finite_or_null(c.nu_eff)},
        {"earth_term_arcsec", c.earth_term_arcsec},
        {"drift_term_arcsec", c.drift_term_arcsec},
        {"below_resolution", c.below_resolution}};
}

// Issue 23.4: the uncertainty of Kl, Bs or R, in the item's unit, unrounded, with its model.
json item_u_json(const std::optional<metrology::ItemUncertainty>& u) {
    if (!u) {
        return nullptr;
    }
    return {{"u", u->u},
            {"k", u->k},
            {"U", u->expanded},
            {"nu_eff", finite_or_null(u->nu_eff)},
            {"model", u->model}};
}

json interval_json(const metrology::CoverageInterval& i) {
    return {{"low_arcsec", i.low}, {"high_arcsec", i.high}};
}

// JCGM 101: the propagation's figures and the GUM's validation (clause 8).
json monte_carlo_json(const analysis::UncertaintyOutcome& u) {
    if (!u.monte_carlo || !u.validation) {
        return {{"run", false}, {"reason", u.monte_carlo_note}};
    }
    const auto& m = *u.monte_carlo;
    const auto& v = *u.validation;
    return {
        {"run", true},
        {"method", "JCGM 101:2008 adaptive (7.9), JJF 1059.2"},
        {"estimate_arcsec", m.estimate},
        {"u_arcsec", m.standard_uncertainty},
        {"probability", m.probability},
        {"symmetric", interval_json(m.symmetric)},
        // Issue 23.3: the p-quantile of |y − ŷ|, U where the GUM does not validate; the
        // shortest interval only when it met the stopping rule.
        {"centred_half_width_arcsec", m.centred_half_width},
        {"shortest", m.shortest_converged ? interval_json(m.shortest) : json(nullptr)},
        {"trials", m.trials},
        {"batch_size", m.batch_size},
        {"batches", m.batches},
        {"seed", m.seed},
        {"converged", m.converged},
        {"tolerance_arcsec", m.tolerance},
        {"tolerance_scale", analysis::kValidationToleranceScale},
        {"validation",
         {{"compared", v.compared == metrology::IntervalKind::shortest ? "shortest" : "symmetric"},
          {"d_low_arcsec", v.d_low},
          {"d_high_arcsec", v.d_high},
          {"tolerance_arcsec", v.tolerance},
          {"validated", v.validated}}}};
}

json uncertainty_json(const analysis::UncertaintyOutcome& u) {
    json components = json::array();
    for (std::size_t i = 0; i < u.budget.components.size(); ++i) {
        const auto& c = u.budget.components[i];
        components.push_back({{"name", c.name},
                              {"source", c.source},
                              {"type", metrology::to_string(c.type)},
                              {"distribution", metrology::to_string(c.distribution)},
                              {"half_width_arcsec", c.half_width},
                              {"divisor", c.divisor()},
                              {"sensitivity", c.sensitivity},
                              {"dof", finite_or_null(c.dof)},
                              {"value_arcsec", c.standard_uncertainty()},
                              {"reported_arcsec", u.components_reported[i]}});
    }
    const bool welch = u.expanded.method == metrology::Coverage::Method::welch_satterthwaite;
    return {{"measurand", u.budget.measurand},
            {"components", components},
            {"uc_arcsec", u.expanded.uc},
            {"U_arcsec", u.expanded.u_expanded},
            {"k", u.expanded.k},
            {"coverage", welch ? "welch_satterthwaite" : "fixed"},
            {"probability", u.expanded.probability ? json(*u.expanded.probability) : json(nullptr)},
            {"nu_eff", finite_or_null(u.expanded.nu_eff)},
            {"reported",
             {{"uc_arcsec", u.uc_reported},
              {"U_arcsec", u.u_reported},
              {"resolution_arcsec", u.quantum},
              {"U_from", u.u_from_monte_carlo ? "monte_carlo" : "gum"}}},
            {"monte_carlo", monte_carlo_json(u)}};
}

json optional_json(const std::optional<double>& v) {
    return v ? json(*v) : json(nullptr);
}

// One item of the result value (issue 23.1/23.2): its catalogue row, its figures and its
// statement in both languages, exactly as every other output prints it.
json item_json(const results::ItemResult& item) {
    const auto& row = item.definition;
    json u = nullptr;
    if (item.uncertainty) {
        const auto& iu = *item.uncertainty;
        const bool mc = iu.source == results::UncertaintySource::monte_carlo;
        u = {{"u", iu.standard},
             {"U", iu.expanded},
             {"U_unrounded", iu.unrounded},
             {"k", mc ? json(nullptr) : json(iu.k)},
             {"probability", optional_json(iu.probability)},
             {"nu_eff", optional_json(iu.nu_eff)},
             {"from", mc ? "monte_carlo" : "gum"},
             {"model", iu.model}};
    }
    json conformity = nullptr;
    if (item.conformity) {
        const auto& c = *item.conformity;
        conformity = {{"limit", c.limit},
                      {"rule", c.rule},
                      {"verdict", c.verdict},
                      {"within_limits", c.within_limits},
                      {"guard_band", c.guard_band},
                      {"probability_of_conformance", c.probability_of_conformance}};
    }
    json out = {
        {"id", std::string{row.id.symbol()}},
        {"name_zh", std::string{row.name_zh}},
        {"name_en", std::string{row.name_en}},
        {"clause", std::string{row.clause}},
        {"supplementary", row.supplementary},
        {"unit", std::string{row.unit_ascii.empty() ? row.unit : row.unit_ascii}},
        {"value", optional_json(item.value)},
        {"resolution", item.value ? json(item.quantum) : json(nullptr)},
        {"uncertainty", u},
        {"U", item.uncertainty ? json(item.uncertainty->expanded) : json(nullptr)},
        {"k", item.uncertainty && item.uncertainty->source == results::UncertaintySource::gum
                  ? json(item.uncertainty->k)
                  : json(nullptr)},
        {"below_U", item.below_u},
        {"conformity", conformity},
        {"flags", item.flags},
        {"statement_zh", results::statement(item, results::Language::zh)},
        {"statement_en", results::statement(item, results::Language::en)}};
    if (row.supplementary) {
        // Issue 27: a supplementary term the data did not resolve (an Allan slope absent from
        // the record) is analysed, not unmeasured; only supplementary items carry the key, so
        // the seven items' schema stays as it was.
        out["resolved"] = !item.unresolved;
    }
    return out;
}

// The uncertainty of an item as the result value has it, for the per-item objects above the
// item list (Kl, Bs, R: issue 23.4); null when not evaluated.
json item_u(const analysis::AnalysisResult& r, results::ItemId id) {
    const auto* item = r.results.find(id);
    return item && item->uncertainty ? json(item->uncertainty->expanded) : json(nullptr);
}

}  // namespace

nlohmann::ordered_json results_json(const analysis::AnalysisResult& r) {
    json j = json::object();
    j["K"] = r.k ? k_json(*r.k) : json(nullptr);
    j["Kl"] = r.k && r.k->result.linearity_percent
                  ? json{{"value", *r.k->result.linearity_percent},
                         {"unit", "%"},
                         {"uncertainty", item_u_json(r.k->result.u_linearity)},
                         {"U", item_u(r, results::ItemId::Kl)}}
                  : json(nullptr);
    j["Bs"] = r.bs ? json{{"value", r.bs->bs.deg_h()},
                          {"unit", "deg/h"},
                          {"range_based", r.bs->range_based.deg_h()},
                          {"readings", r.bs->readings},
                          {"span_h", r.bs->span_h},
                          {"uncertainty", item_u_json(r.bs->u_bs)},
                          {"U", item_u(r, results::ItemId::Bs)}}
                   : json(nullptr);
    if (r.e) {
        json points = json::array();
        for (const auto& p : r.e->result.points) {
            points.push_back({{"point_deg", p.nominal.deg()}, {"E_arcsec", p.deviation.arcsec()}});
        }
        j["E"] = {
            {"value", r.e->result.e.arcsec()},
            {"unit", "arcsec"},
            {"signed_extreme", r.e->result.signed_extreme.arcsec()},
            {"repeat", r.e->repeat},
            {"points", points},
            {"mean_over_repeats",
             r.e->mean_over_repeats_arcsec ? json(*r.e->mean_over_repeats_arcsec) : json(nullptr)}};
    } else {
        j["E"] = nullptr;
    }
    if (r.r) {
        json points = json::array();
        for (const auto& p : r.r->points) {
            points.push_back({{"point_deg", p.nominal.deg()},
                              {"R_arcsec", p.r.arcsec()},
                              {"repeats", p.repeats}});
        }
        j["R"] = {{"value", r.r->r.arcsec()},
                  {"unit", "arcsec"},
                  {"points", points},
                  {"pooled", r.r->pooled.arcsec()},
                  {"pooled_dof", r.r->pooled_dof},
                  {"uncertainty", item_u_json(r.r->u_r)},
                  {"U", item_u(r, results::ItemId::R)}};
    } else {
        j["R"] = nullptr;
    }
    j["Cv"] = r.cv ? consistency_json(*r.cv) : json(nullptr);
    j["Cg"] = r.cg ? consistency_json(*r.cg) : json(nullptr);
    j["uncertainty"] = r.uncertainty ? uncertainty_json(*r.uncertainty) : json(nullptr);

    json conformity = json::array();
    for (const auto& c : r.conformity) {
        const auto& s = c.statement;
        const auto opt = [](const std::optional<double>& v) {
            return v ? json(*v) : json(nullptr);
        };
        conformity.push_back(
            {{"item", c.item},
             {"limit", c.limit_text},
             {"rule", metrology::to_string(s.rule)},
             {"rule_statement", metrology::decision_rule_statement(s.rule)},
             {"verdict", metrology::to_string(s.verdict)},
             {"within_limits", s.within_limits},
             {"guard_band", s.guard_band},
             {"acceptance",
              {{"lower", opt(s.acceptance_lower)}, {"upper", opt(s.acceptance_upper)}}},
             {"probability_of_conformance", s.probability_of_conformance},
             {"false_acceptance", opt(s.false_acceptance)},
             {"probability_all_points", opt(c.probability_all_points)},
             {"probability_all_points_method", c.probability_all_points_method}});
    }
    j["conformity"] = conformity;

    // The result value: every catalogue item, supplementary ones included, and the points.
    json items = json::array();
    for (const auto& item : r.results.items) {
        items.push_back(item_json(item));
    }
    j["items"] = items;
    json points = json::array();
    for (const auto& p : r.results.points) {
        points.push_back({{"point_deg", p.nominal_deg},
                          {"E_arcsec", p.e_arcsec},
                          {"R_arcsec", optional_json(p.r_arcsec)},
                          {"repeats", p.repeats}});
    }
    j["points"] = points;
    // Supplementary (issue 27): the Allan deviation of the static record, in `gyrocal allan
    // --json`'s shape. Absent without one, so a session without a static record keeps its
    // results.json byte for byte (tests/data/captures/k-short/results.json).
    if (r.allan) {
        j["allan"] = allan_json(*r.allan);
    }

    json flags = json::array();
    for (const auto& f : r.flags) {
        flags.push_back({{"code", f.code}, {"message", f.message}});
    }
    j["flags"] = flags;
    json records = json::array();
    for (const auto& f : r.records) {
        records.push_back({{"code", f.code}, {"message", f.message}});
    }
    j["records"] = records;
    json inputs = json::object();
    for (const auto& p : r.station.provenance()) {
        inputs[p.key] = {{"value", p.value}, {"from", p.from_station ? "station" : "Appendix A"}};
    }
    j["inputs"] = {{"data", r.source},
                   {"rows", r.rows},
                   {"station", r.station.source.empty() ? json(nullptr) : json(r.station.source)},
                   {"type_b", inputs}};
    return j;
}

}  // namespace gyrocal::report
