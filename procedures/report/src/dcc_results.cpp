// The DCC's dcc:measurementResults: the methods, the software, the standards, the influence
// conditions, one result per item measured, and the flags and records (dcc_xml.hpp).

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "dcc_writer.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "gyrocal/report/flag_text.hpp"
#include "gyrocal/results/result_set.hpp"
#include "statements.hpp"

namespace gyrocal::report::dcc {

namespace {

// A method of the specification, with the guides it follows beside it, if any.
void used_method(Doc& d, Label name, const std::string& description,
                 std::initializer_list<const char*> guides = {}) {
    d.x.open("dcc:usedMethod");
    label(d, "dcc:name", name);
    text(d, "dcc:description", "method", description);
    if (d.langs.zh) {
        d.x.leaf("dcc:norm", "norm", kSpecificationZh);
    }
    if (d.langs.en) {
        d.x.leaf("dcc:norm", "norm", kSpecificationEn);
    }
    for (const char* g : guides) {
        d.x.leaf("dcc:norm", "norm", g);
    }
    d.x.close();
}

// A method's name from the catalogue's names (the ones the PDF and results.json print):
// "标度因数线性度 Kl（7.2）" / "scale-factor linearity Kl (clause 7.2)".
struct MethodName {
    MethodName(results::ItemId id, const char* clause) {
        const auto& row = results::Catalogue::appendix_b().at(id);
        const std::string sym{row.id.symbol()};
        zh = std::string{row.name_zh} + " " + sym + "（" + clause + "）";
        en = std::string{row.name_en} + " " + sym + " (clause " + clause + ")";
    }
    Label label() const { return {zh.c_str(), en.c_str()}; }
    std::string zh;
    std::string en;
};

void used_methods(Doc& d) {
    const auto& r = *d.in.result;
    d.x.open("dcc:usedMethods");
    if (r.k) {
        used_method(d, MethodName{results::ItemId::K, "7.1"}.label(),
                    "K = mean of Ki = Ci / θi over " + std::to_string(r.k->runs) +
                        " runs, each from 0° with both readings zeroed" +
                        (r.k->result.earth_rate_corrected ? "; θi in inertial space (Earth rate "
                                                            "corrected)."
                                                          : "; the Earth rate not corrected."));
        if (r.k->result.linearity_percent) {
            used_method(d, MethodName{results::ItemId::Kl, "7.2"}.label(),
                        "Kl = (max Ki − min Ki) / K × 100 %.");
        }
    }
    if (r.bs) {
        used_method(d, MethodName{results::ItemId::Bs, "7.3"}.label(),
                    "Bs = s(M) / T: the Bessel standard deviation of the readings at rest over "
                    "T, the time from the first reading to the last.");
    }
    if (r.e) {
        used_method(d, MethodName{results::ItemId::E, "7.4"}.label(),
                    "E = ± max |Ei|, Ei = Mi − Si, from the first repeat at the reference rate "
                    "and pointing.");
    }
    if (r.r) {
        used_method(d, MethodName{results::ItemId::R, "7.5"}.label(),
                    "R = max Ri, Ri the Bessel standard deviation of Ei,j over the repeats at "
                    "the reference rate and pointing.");
    }
    const auto consistency = [](const analysis::ConsistencyOutcome& c) {
        return std::string{c.variant == metrology::ConsistencyVariant::range
                               ? "max over points of (max M − min M) / |M_ref| × 100 %"
                               : "max over conditions and points of |M − M_ref| / |M_ref| × "
                                 "100 %"} +
               ", against " + c.reference + "; the first repeat of each condition.";
    };
    if (r.cv) {
        used_method(d, MethodName{results::ItemId::Cv, "7.6"}.label(), consistency(*r.cv));
    }
    if (r.cg) {
        used_method(d, MethodName{results::ItemId::Cg, "7.7"}.label(), consistency(*r.cg));
    }
    if (r.uncertainty) {
        const auto& u = *r.uncertainty;
        used_method(d,
                    {"测量不确定度评定（附录A，GUM）",
                     "measurement uncertainty, Appendix A (GUM, JJF 1059.1)"},
                    "The budget's components combined by the law of propagation for "
                    "uncorrelated inputs; " +
                        detail::u_statement(u) + ". " + detail::kPositioningStatement,
                    {"JJF 1059.1-2012", "JCGM 100:2008 (GUM)"});
        if (u.monte_carlo) {
            used_method(d, {"蒙特卡洛法（JCGM 101）", "Monte Carlo method (JCGM 101, JJF 1059.2)"},
                        detail::monte_carlo_text(u), {"JJF 1059.2-2012", "JCGM 101:2008"});
        }
    }
    if (!r.k && !r.bs && !r.e && !r.r && !r.cv && !r.cg) {
        used_method(d, {"校准规范第7章", "clause 7 of the specification"}, "No item was measured.");
    }
    d.x.close();
}

void used_software(Doc& d) {
    const auto& id = d.in.identity;
    d.x.open("dcc:usedSoftware");
    software(d);
    if (!trimmed(id.procedure).empty()) {
        d.x.open("dcc:software");
        text(d, "dcc:name", "identity.procedure", trimmed(id.procedure));
        d.x.leaf("dcc:release", "identity.procedure_hash", or_not_stated(id.procedure_hash));
        d.x.leaf("dcc:type", "type", "other");
        text(d, "dcc:description", "label",
             "The station's procedure file, as compiled; its release is the hash of the "
             "procedure files.");
        d.x.close();
    }
    d.x.close();
}

void measuring_equipments(Doc& d) {
    if (d.in.standards.empty()) {
        return;
    }
    d.x.open("dcc:measuringEquipments");
    for (std::size_t i = 0; i < d.in.standards.size(); ++i) {
        const auto& s = d.in.standards[i];
        const std::string f = "standards[" + std::to_string(i) + "]";
        d.x.open("dcc:measuringEquipment");
        text(d, "dcc:name", f + ".name",
             trimmed(s.name).empty() ? or_not_stated(s.role) : trimmed(s.name));
        const auto chain = detail::standard_traceability(s, d.in.laboratory);
        std::string about =
            "role: " + or_not_stated(s.role) + "; calibrated by " + or_not_stated(s.calibrated_by) +
            ", certificate " + or_not_stated(s.certificate) + ", calibration due " +
            or_not_stated(s.due) + "; traceability: " + (d.langs.en ? chain.en : chain.zh) + ".";
        text(d, "dcc:description", f, about);
        if (!trimmed(s.manufacturer).empty()) {
            d.x.open("dcc:manufacturer");
            text(d, "dcc:name", f + ".manufacturer", trimmed(s.manufacturer));
            d.x.close();
        }
        if (!trimmed(s.model).empty()) {
            d.x.leaf("dcc:model", f + ".model", trimmed(s.model));
        }
        d.x.open("dcc:identifications");
        identification(d, "manufacturer", f + ".serial", s.serial, "serial number");
        if (!trimmed(s.certificate).empty()) {
            identification(
                d, "other", f + ".certificate", s.certificate,
                ("calibration certificate, issued by " + or_not_stated(s.calibrated_by)).c_str());
        }
        if (!trimmed(s.due).empty()) {
            identification(d, "calibrationLaboratory", f + ".due", date(f + ".due", s.due),
                           "calibration due date");
        }
        d.x.close();
        d.x.close();
    }
    d.x.close();
}

// dcc:quantity with one si:real; `unc` writes its uncertainty, if any.
template <class Unc>
void real_quantity_with(Doc& d, Label name, std::string_view field, const char* symbol,
                        double value, const char* unit, Unc unc,
                        const std::string& description = {}) {
    d.x.open("dcc:quantity");
    label(d, "dcc:name", name);
    if (!description.empty()) {
        text(d, "dcc:description", field, description);
    }
    d.x.open("si:real");
    d.x.leaf("si:label", "label", symbol);
    d.x.leaf("si:value", field, number(field, value));
    d.x.leaf("si:unit", "unit", unit);
    unc();
    d.x.close();
    d.x.close();
}

void real_quantity(Doc& d, Label name, std::string_view field, const char* symbol, double value,
                   const char* unit, const std::string& description = {}) {
    real_quantity_with(
        d, name, field, symbol, value, unit, [] {}, description);
}

void expanded_unc(Doc& d, std::string_view field, double u, double k, double p) {
    d.x.open("si:expandedUnc");
    d.x.leaf("si:uncertainty", field, number(field, u));
    d.x.leaf("si:coverageFactor", field, coverage_factor(field, k));
    d.x.leaf("si:coverageProbability", field, probability(field, p));
    d.x.close();
}

// A dcc:quantity with one si:realListXMLList, one unit for each value.
void real_list(Doc& d, Label name, std::string_view field, const std::vector<double>& values,
               const char* unit, const std::vector<double>& expanded = {}, double k = 0.0,
               double p = 0.0) {
    const auto join = [&](auto each) {
        std::string s;
        for (std::size_t i = 0; i < values.size(); ++i) {
            s += (i == 0 ? "" : " ") + each(i);
        }
        return s;
    };
    d.x.open("dcc:quantity");
    label(d, "dcc:name", name);
    d.x.open("si:realListXMLList");
    d.x.leaf("si:valueXMLList", field,
             join([&](std::size_t i) { return number(field, values[i]); }));
    d.x.leaf("si:unitXMLList", "unit", join([&](std::size_t) { return std::string{unit}; }));
    if (!expanded.empty()) {
        d.x.open("si:expandedUncXMLList");
        d.x.leaf("si:uncertaintyXMLList", field,
                 join([&](std::size_t i) { return number(field, expanded[i]); }));
        d.x.leaf("si:coverageFactorXMLList", field,
                 join([&](std::size_t) { return coverage_factor(field, k); }));
        d.x.leaf("si:coverageProbabilityXMLList", field,
                 join([&](std::size_t) { return probability(field, p); }));
        d.x.close();
    }
    d.x.close();
    d.x.close();
}

// One dcc:result holding the quantities `body` writes.
template <class Body>
void result(Doc& d, Label name, Body body) {
    d.x.open("dcc:result");
    label(d, "dcc:name", name);
    d.x.open("dcc:data");
    body();
    d.x.close();
    d.x.close();
}

// The D-SI unit of a catalogue unit as printed (dcc_xml.hpp); a count ratio is \one.
const char* dsi_unit(std::string_view unit) {
    if (unit == "counts/°") {
        return kDsiScaleFactorUnit;
    }
    if (unit == "%") {
        return kDsiPercent;
    }
    if (unit == "°/h") {
        return kDsiRateUnit;
    }
    if (unit == "″") {
        return kDsiArcsecond;
    }
    if (unit == "°") {
        return kDsiDegree;
    }
    // The Allan-deviation noise terms (issue 27): D-SI writes a root as a fractional power.
    if (unit == "°/√h") {
        return "\\degree\\hour\\tothe{-0.5}";
    }
    if (unit == "°/h/√h") {
        return "\\degree\\hour\\tothe{-1.5}";
    }
    if (unit == "°/h²") {
        return "\\degree\\hour\\tothe{-2}";
    }
    return "\\one";
}

// What the value is, beside it: how it was formed (context; the figures are the value's).
std::string item_description(const analysis::AnalysisResult& r, const results::ItemResult& item) {
    std::string about = item.uncertainty ? item.uncertainty->model : std::string{};
    const auto add = [&](const std::string& s) { about += (about.empty() ? "" : "; ") + s; };
    const auto id = item.id();
    if (id == results::ItemId::K && r.k) {
        add("gyro counts per degree");
    } else if (id == results::ItemId::Bs && r.bs) {
        add(std::to_string(r.bs->readings) +
            " readings over T = " + number("result.bs", r.bs->span_h) + " h");
    } else if (id == results::ItemId::E && r.e) {
        add("E = ± max |Ei|: the value is the magnitude; the Ei of largest magnitude is " +
            number("result.e", r.e->result.signed_extreme.arcsec()) + " arcsecond");
    } else if (id == results::ItemId::R && r.r) {
        add("R = max Ri; at least " + std::to_string(r.r->min_repeats) + " repeats at each point");
    } else if (id == results::ItemId::Cv && r.cv) {
        add("against " + r.cv->reference);
    } else if (id == results::ItemId::Cg && r.cg) {
        add("against " + r.cg->reference);
    }
    if (item.below_u) {
        add(results::below_u_remark(item, results::Language::en));
    }
    if (item.definition.supplementary) {
        add("supplementary item, outside the specification");
    }
    return about;
}

// An item's U as its statement gives it (issue 23.2): U with k and p, or the Monte Carlo's
// coverage interval about the value (JCGM 101 7.7), which has no k.
void item_uncertainty(Doc& d, const results::ItemResult& item, const std::string& field) {
    if (!item.uncertainty) {
        return;
    }
    const auto& u = *item.uncertainty;
    if (u.source == results::UncertaintySource::monte_carlo) {
        d.x.open("si:coverageInterval");
        d.x.leaf("si:standardUnc", field, number(field, u.standard));
        d.x.leaf("si:intervalMin", field, number(field, *item.value - u.expanded));
        d.x.leaf("si:intervalMax", field, number(field, *item.value + u.expanded));
        d.x.leaf("si:coverageProbability", field, probability(field, u.probability.value_or(0.95)));
        d.x.close();
        return;
    }
    expanded_unc(d, field, u.expanded, u.k,
                 u.probability.value_or(d.in.result->options.coverage.probability));
}

void results(Doc& d) {
    const auto& r = *d.in.result;
    const results::ResultSet& set = r.results;
    d.x.open("dcc:results");
    bool any = false;
    // Every item of the result value, supplementary ones included, with its catalogue names
    // (the PDF's), its value and its U (issue 23.1/23.2).
    for (const auto& item : set.items) {
        if (!item.value) {
            continue;  // not measured: left out
        }
        any = true;
        const auto& row = item.definition;
        const std::string sym{row.id.symbol()};
        const std::string zh = std::string{row.name_zh} + " " + sym;
        const std::string en = std::string{row.name_en} + " " + sym;
        const Label name{zh.c_str(), en.c_str()};
        const std::string field = "result." + sym;
        result(d, name, [&] {
            real_quantity_with(
                d, name, field, sym.c_str(), *item.value, dsi_unit(row.unit),
                [&] { item_uncertainty(d, item, field); }, item_description(r, item));
        });
        if (item.id() == results::ItemId::E && !set.points.empty()) {
            const Label ei{"各校准点的角位置测量偏差 Ei",
                           "angular position deviation Ei at each point"};
            result(d, ei, [&] {
                std::vector<double> points;
                std::vector<double> deviations;
                for (const auto& p : set.points) {
                    points.push_back(p.nominal_deg);
                    deviations.push_back(p.e_arcsec);
                }
                d.x.open("dcc:list");
                real_list(d, {"校准点", "calibration point"}, "result.e.points", points,
                          kDsiDegree);
                if (item.uncertainty &&
                    item.uncertainty->source == results::UncertaintySource::gum) {
                    const auto& u = *item.uncertainty;
                    real_list(d, {"角位置测量偏差 Ei", "Ei"}, "result.e.points", deviations,
                              kDsiArcsecond, std::vector<double>(deviations.size(), u.expanded),
                              u.k, u.probability.value_or(r.options.coverage.probability));
                } else {
                    real_list(d, {"角位置测量偏差 Ei", "Ei"}, "result.e.points", deviations,
                              kDsiArcsecond);
                }
                d.x.close();
            });
        }
    }
    if (r.uncertainty) {
        const auto& u = *r.uncertainty;
        const Label budget{"角位置偏差的不确定度分量（附录A）",
                           "uncertainty budget of E (Appendix A)"};
        result(d, budget, [&] {
            d.x.open("dcc:list");
            for (std::size_t i = 0; i < u.budget.components.size(); ++i) {
                const auto& c = u.budget.components[i];
                const std::string f = "result.uncertainty.budget[" + std::to_string(i) + "]";
                d.x.open("dcc:quantity");
                text(d, "dcc:name", f, c.name);
                text(d, "dcc:description", f,
                     c.source + "; Type " + std::string{metrology::to_string(c.type)} + ", " +
                         std::string{metrology::to_string(c.distribution)} +
                         "; the value is the contribution |ci|·u(xi)");
                d.x.open("si:real");
                d.x.leaf("si:value", f, number(f, c.contribution()));
                d.x.leaf("si:unit", "unit", kDsiArcsecond);
                d.x.close();
                d.x.close();
            }
            real_quantity(d, {"合成标准不确定度 uc", "combined standard uncertainty uc"},
                          "result.uncertainty.uc", "uc", u.expanded.uc, kDsiArcsecond);
            d.x.close();
        });
    }
    if (!any) {
        d.x.open("dcc:result");
        label(d, "dcc:name", {"校准结果", "results"});
        d.x.open("dcc:data");
        text(d, "dcc:text", "label", "No item was measured.");
        d.x.close();
        d.x.close();
    }
    d.x.close();
}

// Environment during the session (clause 6.2), each recorded bound as a quantity.
void influence_conditions(Doc& d) {
    const auto& c = d.in.conditions;
    const bool t = c.temperature_min_c || c.temperature_max_c;
    const bool h = c.humidity_min_pct || c.humidity_max_pct;
    if (!t && !h) {
        return;
    }
    const auto condition = [&](Label name, const char* field, const std::optional<double>& lo,
                               const std::optional<double>& hi, const char* unit) {
        d.x.open("dcc:influenceCondition");
        label(d, "dcc:name", name);
        d.x.open("dcc:data");
        if (lo) {
            real_quantity(d, {"最小值", "minimum"}, field, "min", *lo, unit);
        }
        if (hi) {
            real_quantity(d, {"最大值", "maximum"}, field, "max", *hi, unit);
        }
        d.x.close();
        d.x.close();
    };
    d.x.open("dcc:influenceConditions");
    if (t) {
        condition({"环境温度", "ambient temperature"}, "conditions.temperature",
                  c.temperature_min_c, c.temperature_max_c, kDsiCelsius);
    }
    if (h) {
        condition({"相对湿度", "relative humidity"}, "conditions.humidity", c.humidity_min_pct,
                  c.humidity_max_pct, kDsiPercent);
    }
    d.x.close();
}

// The analysis' flags (the data stray from the specification) and records (what the session
// did that the record must show), as the PDF lists them.
void measurement_meta_data(Doc& d) {
    const auto& r = *d.in.result;
    if (r.flags.empty() && r.records.empty()) {
        return;
    }
    d.x.open("dcc:measurementMetaData");
    // In the PDF's words (flag_text.hpp): a deviation or a note the method causes, without the
    // station's paths or raw.csv's lines (those stay in results.json).
    const double limit = r.station.max_read_delay_s;
    for (std::size_t i = 0; i < r.flags.size(); ++i) {
        const std::string f = "result.flags[" + std::to_string(i) + "]";
        const PlainFlag p = plain_flag(r.flags[i]);
        const bool note = flag_kind(r.flags[i], d.in.raw, limit) == FlagKind::method_note;
        std::string about = d.langs.en ? p.title_en : p.title_zh;
        if (p.reading) {
            about += "; reading " + std::to_string(*p.reading);
        }
        if (!p.where.empty()) {
            about += " (" + p.where + ")";
        }
        d.x.open("dcc:metaData");
        text(d, "dcc:name", f,
             std::string{note ? "note of the method " : "deviation "} + r.flags[i].code);
        text(d, "dcc:description", f, about + ": " + p.detail);
        d.x.close();
    }
    for (std::size_t i = 0; i < r.records.size(); ++i) {
        const std::string f = "result.records[" + std::to_string(i) + "]";
        d.x.open("dcc:metaData");
        text(d, "dcc:name", f, "record " + r.records[i].code);
        text(d, "dcc:description", f, without_paths(r.records[i].message));
        d.x.close();
    }
    d.x.close();
}

}  // namespace

void measurement_results(Doc& d) {
    d.x.open("dcc:measurementResults");
    d.x.open("dcc:measurementResult");
    label(d, "dcc:name", {"光学陀螺测角仪的校准结果", "calibration of an optical gyro goniometer"});
    used_methods(d);
    used_software(d);
    measuring_equipments(d);
    influence_conditions(d);
    results(d);
    measurement_meta_data(d);
    d.x.close();
    d.x.close();
}

}  // namespace gyrocal::report::dcc
