#include "gyrocal/report/appendix_b_table.hpp"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "format.hpp"
#include "gyrocal/results/result_set.hpp"
#include "statements.hpp"

namespace gyrocal::report {

namespace {

using detail::conformity_text;
using detail::decimals_for;
using detail::fixed;
using detail::fmt;
using detail::kPositioningStatement;
using detail::monte_carlo_text;
using results::ItemId;
using results::Language;

// Columns as a terminal shows them: a CJK character takes two, every other one (″, ±, °) one.
std::size_t display_width(const std::string& s) {
    std::size_t width = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto c = static_cast<unsigned char>(s[i]);
        if ((c & 0xC0U) == 0x80U) {
            continue;  // a continuation byte
        }
        // U+3000–U+9FFF and U+FF00–U+FFEF (lead bytes E3–E9, EF): wide.
        width += (c >= 0xE3U && c <= 0xE9U) || c == 0xEFU ? 2U : 1U;
    }
    return width;
}

// Pads to a width in columns, not bytes: names like u(θψ) and 标度因数 are UTF-8.
std::string pad(const std::string& s, std::size_t width) {
    const std::size_t w = display_width(s);
    return w >= width ? s + " " : s + std::string(width - w, ' ');
}

// What the table shows beside an item's statement: the supplementary figures of the analysis
// (the least-squares K, the range-based Bs, the pooled R), at the item's own digits.
std::string details(const results::ItemResult& item, const analysis::AnalysisResult& r) {
    const int d = item.decimals;
    std::string s;
    if (item.id() == ItemId::K && r.k) {
        if (r.k->result.lsq) {
            s += "  (least squares " + results::fixed_text(r.k->result.lsq->slope, d) + ")";
        }
        if (!r.k->result.earth_rate_corrected) {
            s += "  [Earth rate not corrected]";
        }
    } else if (item.id() == ItemId::Bs && r.bs) {
        s += "  (range-based " + results::fixed_text(r.bs->range_based.deg_h(), d) + " °/h)";
    } else if (item.id() == ItemId::R && r.r) {
        s += "  (pooled " + results::fixed_text(r.r->pooled.arcsec(), d) +
             "″, ν = " + std::to_string(r.r->pooled_dof) + ")";
    }
    return s;
}

}  // namespace

void write_appendix_b_table(std::ostream& out, const analysis::AnalysisResult& r) {
    const results::ResultSet& set = r.results;
    out << "Calibration results (Appendix B)\n";
    out << " #  " << pad("item", 36) << pad("项目", 18) << "result\n";
    bool any_below = false;
    int n = 0;
    for (const auto& item : set.items) {
        ++n;
        const std::string mark = item.below_u ? " *" : "";
        any_below = any_below || item.below_u;
        out << pad(" " + std::to_string(n), 4)
            << pad(results::name_text(item.definition, Language::en), 36)
            << pad(std::string{item.definition.name_zh}, 18)
            << results::statement(item, Language::en) << mark << details(item, r)
            << (item.definition.supplementary ? "  [supplementary]" : "") << "\n";
    }
    if (any_below) {
        out << " * " << results::below_u_note(Language::en) << "\n";
    }
    if (!set.points.empty()) {
        // 7.4 and 7.5 at each point: Eᵢ of the first repeat, Rᵢ over the repeats.
        out << "\nPoints (7.4, 7.5)\n  point      Eᵢ          Rᵢ          repeats\n";
        for (const auto& p : set.points) {
            out << "  " << pad(results::fixed_text(p.nominal_deg, 3) + "°", 11)
                << pad(results::fixed_text(p.e_arcsec, set.point_decimals) + "″", 12)
                << pad(p.r_arcsec ? results::fixed_text(*p.r_arcsec, set.point_decimals) + "″"
                                  : std::string{"—"},
                       12)
                << p.repeats << "\n";
        }
    }

    if (r.uncertainty) {
        const auto& u = *r.uncertainty;
        const int d = decimals_for(u.quantum);
        // The footer of Appendix B, in the words of E's statement (issue 23.2).
        out << "\nMeasurement uncertainty of the angular position deviation: "
            << results::uncertainty_text(set.at(ItemId::E), Language::en);
        out << "\n" << monte_carlo_text(u);
        out << "\n\nUncertainty budget (Appendix A)\n";
        out << "  component  type  distribution  u(xᵢ)     source\n";
        for (std::size_t i = 0; i < u.budget.components.size(); ++i) {
            const auto& c = u.budget.components[i];
            out << "  " << pad(c.name, 11) << pad(std::string{metrology::to_string(c.type)}, 6)
                << pad(std::string{metrology::to_string(c.distribution)}, 14)
                << pad(fixed(u.components_reported[i], d) + "″", 10) << c.source << "\n";
        }
        out << "  combined standard uncertainty u_c = "
            << fixed(u.uc_reported, decimals_for(u.uc_quantum)) << "″ ("
            << fmt("%.4f", u.expanded.uc) << "″ unrounded)\n"
            << (u.u_from_monte_carlo
                    // JCGM 101 8: the GUM's k·u_c failed its validation; U is not k·u_c.
                    ? "  the GUM's k·u_c = " + fmt("%.3g", u.expanded.k) + " × " +
                          fmt("%.4f", u.expanded.uc) + "″ = " + fmt("%.4f", u.expanded.u_expanded) +
                          "″ did not validate; U is the Monte Carlo's, reported " +
                          fixed(u.u_reported, d) + "″\n"
                    : "  expanded uncertainty U = k·u_c = " + fmt("%.3g", u.expanded.k) + " × " +
                          fmt("%.4f", u.expanded.uc) + "″ = " + fmt("%.4f", u.expanded.u_expanded) +
                          "″, reported " + fixed(u.u_reported, d) + "″\n")
            << "  (u_c and U are rounded up to two significant digits from their unrounded"
               " values, the components up to U's last digit, JJF 1059.1)\n"
            << "  " << kPositioningStatement << "\n";
    } else {
        out << "\nMeasurement uncertainty of the angular position deviation: not evaluated"
               " (needs the 7.5 repeats)\n";
    }
    if (!r.conformity.empty()) {
        out << "\nConformity (the normal PDF N(y, u_c²) for the probabilities)\n";
        for (const auto& c : r.conformity) {
            out << "  " << conformity_text(c) << "\n";
        }
    }
    if (!r.records.empty()) {
        out << "\nRecords\n";
        for (const auto& f : r.records) {
            out << "  [" << f.code << "] " << f.message << "\n";
        }
    }
    if (!r.flags.empty()) {
        out << "\nFlags\n";
        for (const auto& f : r.flags) {
            out << "  [" << f.code << "] " << f.message << "\n";
        }
    }
}

}  // namespace gyrocal::report
