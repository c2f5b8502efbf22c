#include <algorithm>
#include <string>
#include <vector>

#include "format.hpp"
#include "gyrocal/report/flag_text.hpp"
#include "pdf_pages.hpp"
#include "statements.hpp"

namespace gyrocal::report::pdf {

using detail::condition_text;
using detail::decimals_for;
using detail::fixed;
using detail::fmt;
using detail::kPositioningStatement;
using detail::monte_carlo_text;

void page_budget(Writer& w, const CertificateInput& in) {
    const analysis::AnalysisResult& r = *in.result;
    w.heading(w.L("角位置测量偏差的测量不确定度评定（附录 A）",
                  "Uncertainty budget of the angular position deviation (Appendix A)"));
    if (r.uncertainty) {
        const auto& u = *r.uncertainty;
        const int d = decimals_for(u.quantum);
        w.paragraph("Model Δ = θψ + θz + θE − p; every sensitivity coefficient is ±1.", 9.0);
        w.y() += 4.0;
        std::vector<std::vector<std::string>> rows;
        for (std::size_t i = 0; i < u.budget.components.size(); ++i) {
            const auto& c = u.budget.components[i];
            rows.push_back({c.name, c.source, std::string{metrology::to_string(c.type)},
                            std::string{metrology::to_string(c.distribution)},
                            fixed(u.components_reported[i], d) + "″"});
        }
        // Each header word whole in its column, in both languages ("component" at 9 pt bold
        // needs some 56 pt; "distribution" 66).
        w.table({84.0, kContentW - 84.0 - 40.0 - 84.0 - 50.0, 40.0, 84.0, 50.0},
                {w.L("分量", "component"), w.L("来源", "source"), w.L("类别", "type"),
                 w.L("分布", "distribution"), "u(xᵢ)"},
                rows);
        w.y() += 2.0;
        w.fields(
            {{"Combined u_c", fixed(u.uc_reported, decimals_for(u.uc_quantum)) + "″ (" +
                                  fmt("%.4f", u.expanded.uc) + "″ unrounded)"},
             // A U taken from the Monte Carlo has no k (JCGM 101 7.7): the GUM's k·u_c
             // is named as what failed its validation, not as U.
             {"Expanded U",
              u.u_from_monte_carlo
                  ? "the GUM's k·u_c = " + fmt("%.3g", u.expanded.k) + " × " +
                        fmt("%.4f", u.expanded.uc) + "″ = " + fmt("%.4f", u.expanded.u_expanded) +
                        "″ did not validate; U = " + fixed(u.u_reported, d) +
                        "″ is the Monte Carlo's " +
                        fmt("%.0f %%", u.monte_carlo ? u.monte_carlo->probability * 100.0 : 95.0) +
                        " interval"
                  : "U = k·u_c = " + fmt("%.3g", u.expanded.k) + " × " +
                        fmt("%.4f", u.expanded.uc) + "″ = " + fmt("%.4f", u.expanded.u_expanded) +
                        "″, reported " + fixed(u.u_reported, d) + "″"}});
        w.y() += 2.0;
        std::string mc = monte_carlo_text(u);
        std::replace(mc.begin(), mc.end(), '\n', ' ');
        w.paragraph(mc, 8.0);
        w.y() += 2.0;
        w.paragraph(
            "u_c and U are rounded up to two significant digits from their unrounded values "
            "(JJF 1059.1 §5.3.8), the components up to U's last digit, and the result given "
            "to it. The GUM's k = 2 interval is compared with the Monte Carlo's 95 % interval, as "
            "JJF 1059.1 takes k = 2 for about 95 %. " +
                std::string{kPositioningStatement},
            8.0);
    } else {
        w.paragraph("Not evaluated: the budget's Type A component needs the 7.5 repeats.", 9.5);
    }

    w.heading(w.L("B 类评定的输入", "Type B inputs"));
    std::vector<std::vector<std::string>> inputs;
    for (const auto& p : r.station.provenance()) {
        inputs.push_back({p.key, fmt("%g", p.value),
                          p.from_station ? "station config" : "Appendix A's own figure"});
    }
    w.table({170.0, 80.0, kContentW - 250.0}, {"input", "value", "from"}, inputs);
    if (!r.station.source.empty()) {
        // The file's name: no output names a folder of the station's machine (issue 23.5).
        w.paragraph("station file: " + without_paths(r.station.source), 8.0);
    }

    w.heading(w.L("偏离与标记", "Deviations and flags"));
    for (const auto& o : in.overrides) {
        w.paragraph("• " + w.L("规则被覆盖", "Override") + ": " + o.what + "; " + o.reason +
                        (o.by.empty() ? "" : " (" + o.by + ")"),
                    9.0);
    }
    if (r.flags.empty()) {
        w.paragraph(w.L("无标记：数据符合规范的条件。",
                        "no flags: the data follow the specification's conditions"),
                    9.5);
    } else {
        // The deviations first, then the notes the method itself causes (as on page 1).
        const double limit = r.station.max_read_delay_s;
        for (const FlagKind kind : {FlagKind::deviation, FlagKind::method_note}) {
            bool first = true;
            for (const auto& f : r.flags) {
                if (flag_kind(f, in.raw, limit) != kind) {
                    continue;
                }
                if (first && kind == FlagKind::method_note) {
                    w.paragraph(w.L("方法本身引起的说明：", "Notes the method itself causes:"), 8.5,
                                true);
                }
                first = false;
                const PlainFlag p = plain_flag(f);
                std::string head = w.L(p.title_zh.c_str(), p.title_en);
                if (p.reading) {
                    head += " — " + w.L("读数", "reading") + " " + std::to_string(*p.reading);
                }
                if (!p.where.empty()) {
                    head += " (" + p.where + ")";
                }
                w.paragraph("• " + head + ": " + p.detail, 8.5, false, 0.0);
            }
        }
    }

    if (!r.records.empty()) {
        std::string heading = "Records: Earth-rate compensation (clause 7), rotation-time bounds";
        if (std::any_of(r.records.begin(), r.records.end(), [](const analysis::Flag& f) {
                return f.code == "readings_not_analysed";
            })) {
            heading += ", readings not analysed";
        }
        w.heading(w.L("记录", heading));
        for (const auto& f : r.records) {
            w.paragraph(without_paths(f.message), 9.0);
        }
    }

    w.heading(w.L("方法说明", "Method notes (Decisions used)"));
    std::vector<std::string> notes;
    if (r.k) {
        notes.push_back("K (7.1): the mean of Kᵢ = Cᵢ / θᵢ over " + std::to_string(r.k->runs) +
                        " runs, each from 0° with both readings zeroed; the least-squares slope "
                        "of C on θ beside it. " +
                        (r.k->result.earth_rate_corrected
                             ? std::string{"θᵢ is taken in inertial space (Earth rate corrected)."}
                             : std::string{"The Earth rate is not corrected (no site latitude)."}));
    } else {
        notes.push_back("K (7.1): the mean of Kᵢ = Cᵢ / θᵢ (not measured in this session).");
    }
    notes.push_back(
        "Kl (7.2): (max Kᵢ − min Kᵢ) / K × 100 %. Bs (7.3): the Bessel (n − 1) standard "
        "deviation of the Mᵤ over T, the time from the first to the last reading; the "
        "range-based figure of 3.3 beside it.");
    notes.push_back(
        "E (7.4): from the first repeat at the reference rate and pointing; R (7.5): the "
        "largest Bessel standard deviation over every repeat there.");
    const auto variant_text = [](const analysis::ConsistencyOutcome& c) {
        return c.variant == metrology::ConsistencyVariant::range
                   ? std::string{"range variant, maxᵢ (max_c M_c,ᵢ − min_c M_c,ᵢ) / |M_ref,ᵢ|"}
                   : std::string{"from-reference variant, max |M_c,ᵢ − M_ref,ᵢ| / |M_ref,ᵢ|"};
    };
    analysis::ConsistencyOutcome neither;
    neither.variant = r.options.consistency;
    const auto variant =
        r.cv ? variant_text(*r.cv) : (r.cg ? variant_text(*r.cg) : variant_text(neither));
    notes.push_back("Cv (7.6) and Cg (7.7): " + variant + " × 100 %, against " +
                    condition_text(r.options.reference_rate_deg_s) + " and axis " +
                    std::string{to_string(r.options.reference_pointing)} +
                    "; the first repeat of each condition.");
    notes.push_back(
        r.options.coverage.method == metrology::Coverage::Method::welch_satterthwaite
            // fmt's buffer is 64 bytes: the sentence is joined around the figure.
            ? "Coverage: k = t(ν_eff) for p = " + fmt("%.2f", r.options.coverage.probability) +
                  ", ν_eff by Welch–Satterthwaite."
            : fmt("Coverage: a fixed coverage factor k = %g", r.options.coverage.k) +
                  (r.uncertainty && r.uncertainty->u_from_monte_carlo
                       ? std::string{" for the items with a GUM uncertainty; E's U is the Monte "
                                     "Carlo's interval, which has no k."}
                       : std::string{"."}));
    for (const auto& n : notes) {
        w.paragraph("• " + n, 9.0);
        w.y() += 2.0;
    }
}

}  // namespace gyrocal::report::pdf
