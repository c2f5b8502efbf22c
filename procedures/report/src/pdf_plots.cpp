#include "pdf_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "format.hpp"
#include "gyrocal/results/result_set.hpp"

namespace gyrocal::report::pdf {

namespace {

using detail::condition_text;
using detail::decimals_for;
using detail::fixed;
using detail::fmt;

// The relative changes the analysis compared for Cv or Cg, one series per compared condition in
// the analysis's order (issue 23.1: the plot draws the result's own figures, on its grid).
std::vector<Series> relative_changes(const analysis::ConsistencyOutcome& outcome) {
    std::vector<Series> out;
    for (const auto& condition : outcome.conditions) {
        Series s;
        s.label = condition;
        // The analysis names rates "1 deg/s"; the certificate writes the degree sign.
        if (const auto at = s.label.find(" deg/s"); at != std::string::npos) {
            s.label.replace(at, 6, " °/s");
        }
        for (const auto& change : outcome.result.changes) {
            if (change.condition == condition) {
                s.x.push_back(change.nominal.deg());
                s.y.push_back(change.percent);
            }
        }
        if (!s.x.empty()) {
            out.push_back(std::move(s));
        }
    }
    return out;
}

}  // namespace

std::vector<Plot> make_plots(const CertificateInput& in) {
    const analysis::AnalysisResult& r = *in.result;
    std::vector<Plot> plots;
    // E and R from the result value's point table, their headlines its statements (issue
    // 23.2): the same figures, U and k (or the Monte Carlo's p) as page 1.
    const results::ResultSet& set = r.results;
    const auto statement = [&](results::ItemId id) {
        const results::ItemResult* item = set.find(id);
        return item == nullptr ? std::string{} : results::statement(*item, results::Language::en);
    };
    const results::ItemResult* e_item = set.find(results::ItemId::E);
    if (e_item != nullptr && e_item->value && !set.points.empty()) {
        Plot p;
        Series s;
        s.label = "Eᵢ";
        const bool bars = e_item->uncertainty.has_value();
        for (const auto& pt : set.points) {
            s.x.push_back(pt.nominal_deg);
            s.y.push_back(pt.e_arcsec);
            if (bars) {
                s.err.push_back(e_item->uncertainty->expanded);
            }
        }
        p.title = "Angular position deviation Eᵢ = Mᵢ − Sᵢ (7.4)";
        p.note = bars ? "E = " + statement(results::ItemId::E) + "; error bars ±U"
                      : "U not evaluated (needs the 7.5 repeats): no error bars";
        p.x_label = "calibration point / °";
        p.angle_axis = true;
        p.y_label = "Eᵢ / ″";
        p.series.push_back(std::move(s));
        plots.push_back(std::move(p));
    }
    const results::ItemResult* r_item = set.find(results::ItemId::R);
    if (r_item != nullptr && r_item->value && r.r) {
        Plot p;
        Series s;
        s.label = "Rᵢ";
        for (const auto& pt : set.points) {
            if (pt.r_arcsec) {
                s.x.push_back(pt.nominal_deg);
                s.y.push_back(*pt.r_arcsec);
            }
        }
        p.title = "Repeatability Rᵢ per calibration point (7.5)";
        p.note = "Bessel standard deviation of Eᵢ,ⱼ over " + std::to_string(r.r->min_repeats) +
                 " or more repeats; R = max Rᵢ = " + statement(results::ItemId::R);
        p.x_label = "calibration point / °";
        p.angle_axis = true;
        p.y_label = "Rᵢ / ″";
        p.series.push_back(std::move(s));
        plots.push_back(std::move(p));
    }
    if (r.bs && in.raw != nullptr) {
        Series s;
        s.label = "Mᵤ";
        double t0 = std::numeric_limits<double>::infinity();
        for (const auto& rd : in.raw->readings) {
            if (rd.item == analysis::Item::Bs && rd.t_s && rd.gyro_deg) {
                t0 = std::min(t0, *rd.t_s);
            }
        }
        std::vector<std::pair<double, double>> pts;
        for (const auto& rd : in.raw->readings) {
            if (rd.item == analysis::Item::Bs && rd.t_s && rd.gyro_deg) {
                pts.emplace_back((*rd.t_s - t0) / 60.0, *rd.gyro_deg * 3600.0);
            }
        }
        std::sort(pts.begin(), pts.end());
        for (const auto& [t, m] : pts) {
            s.x.push_back(t);
            s.y.push_back(m);
        }
        if (!s.x.empty()) {
            Plot p;
            p.title = "Zero drift: gyro readings Mᵤ at rest (7.3)";
            p.note = "Bs = s(M) / T = " + statement(results::ItemId::Bs) +
                     " over T = " + fmt("%.3g", r.bs->span_h) + " h, " +
                     std::to_string(r.bs->readings) + " readings";
            p.x_label = "t from the first reading / min";
            p.y_label = "Mᵤ / ″";
            p.series.push_back(std::move(s));
            plots.push_back(std::move(p));
        }
    }
    const auto ref_rate = r.options.reference_rate_deg_s;
    const auto ref_pointing = r.options.reference_pointing;
    if (r.cv) {
        auto series = relative_changes(*r.cv);
        if (!series.empty()) {
            Plot p;
            p.title = "Rate consistency: change against " + condition_text(ref_rate) + " (7.6)";
            p.note = "|Mᵥ,ᵢ − M₆₀,ᵢ| / |M₆₀,ᵢ| per point and rate, axis " +
                     std::string{to_string(ref_pointing)} +
                     "; Cv = " + statement(results::ItemId::Cv);
            p.x_label = "calibration point / °";
            p.angle_axis = true;
            p.y_label = "relative change / %";
            p.series = std::move(series);
            plots.push_back(std::move(p));
        }
    }
    if (r.cg) {
        auto series = relative_changes(*r.cg);
        if (!series.empty()) {
            Plot p;
            p.title = "Pointing consistency: change against axis " +
                      std::string{to_string(ref_pointing)} + " (7.7)";
            p.note = "|M_g,ᵢ − M_up,ᵢ| / |M_up,ᵢ| per point and pointing, at " +
                     condition_text(ref_rate) + "; Cg = " + statement(results::ItemId::Cg);
            p.x_label = "calibration point / °";
            p.angle_axis = true;
            p.y_label = "relative change / %";
            p.series = std::move(series);
            plots.push_back(std::move(p));
        }
    }
    return plots;
}

namespace {

struct Rgb {
    double r, g, b;
};
constexpr Rgb kPalette[] = {{0.00, 0.27, 0.60}, {0.80, 0.20, 0.10}, {0.10, 0.55, 0.20},
                            {0.55, 0.25, 0.65}, {0.90, 0.55, 0.00}, {0.00, 0.60, 0.65},
                            {0.60, 0.45, 0.25}, {0.85, 0.30, 0.60}};
constexpr std::size_t kPaletteSize = sizeof kPalette / sizeof kPalette[0];

struct Axis {
    double lo = 0.0;
    double hi = 1.0;
    double step = 0.2;
};

// Ticks at 1, 2 or 5 × 10ⁿ, about `target` of them, enclosing [lo, hi].
Axis nice_axis(double lo, double hi, int target = 6) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
        return {};
    }
    if (hi - lo <= std::fabs(hi) * 1e-12 || hi == lo) {
        const double pad = lo == 0.0 ? 1.0 : std::fabs(lo) * 0.1;
        lo -= pad;
        hi += pad;
    }
    const double raw = (hi - lo) / target;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / mag;
    const double step = (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * mag;
    return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step, step};
}

std::string tick_text(double v, double step) {
    const int dec = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    if (std::fabs(v) < step * 1e-6) {
        v = 0.0;
    }
    return fixed(v, dec);
}

}  // namespace

void draw_plot(Writer& w, const Plot& p, double top, double height) {
    cairo_t* cr = w.cr();
    w.y() = top;
    w.paragraph(p.title, 10.5, true);
    w.paragraph(p.note, 8.0);
    const bool legend = p.series.size() > 1;
    const double left = kMargin + 52.0;
    const double right = kMargin + kContentW - (legend ? 78.0 : 6.0);
    const double ptop = w.y() + 10.0;
    const double pbottom = top + height - 30.0;

    double xlo = std::numeric_limits<double>::infinity();
    double xhi = -xlo;
    double ylo = xlo;
    double yhi = -xlo;
    for (const auto& s : p.series) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            const double e = i < s.err.size() ? s.err[i] : 0.0;
            xlo = std::min(xlo, s.x[i]);
            xhi = std::max(xhi, s.x[i]);
            ylo = std::min(ylo, s.y[i] - e);
            yhi = std::max(yhi, s.y[i] + e);
        }
    }
    const Axis xa =
        p.angle_axis && xlo >= 0.0 && xhi <= 360.0 ? Axis{0.0, 360.0, 60.0} : nice_axis(xlo, xhi);
    const Axis ya = nice_axis(std::min(ylo, 0.0), std::max(yhi, 0.0), 5);
    // A margin of 3 % each side keeps the end points and their bars clear of the frame.
    const double xpad = 0.03 * (xa.hi - xa.lo);
    const auto px = [&](double x) {
        return left + (x - xa.lo + xpad) / (xa.hi - xa.lo + 2.0 * xpad) * (right - left);
    };
    const auto py = [&](double y) {
        return pbottom - (y - ya.lo) / (ya.hi - ya.lo) * (pbottom - ptop);
    };

    // Grid, ticks and labels.
    w.font(7.5);
    cairo_set_line_width(cr, 0.3);
    for (double t = xa.lo; t <= xa.hi + xa.step * 1e-6; t += xa.step) {
        cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
        cairo_move_to(cr, px(t), ptop);
        cairo_line_to(cr, px(t), pbottom);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
        cairo_move_to(cr, px(t), pbottom);
        cairo_line_to(cr, px(t), pbottom + 3.0);
        cairo_stroke(cr);
        w.text_centred(px(t), pbottom + 11.0, tick_text(t, xa.step));
    }
    for (double t = ya.lo; t <= ya.hi + ya.step * 1e-6; t += ya.step) {
        cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
        cairo_move_to(cr, left, py(t));
        cairo_line_to(cr, right, py(t));
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
        cairo_move_to(cr, left - 3.0, py(t));
        cairo_line_to(cr, left, py(t));
        cairo_stroke(cr);
        w.text_right(left - 5.0, py(t) + 2.6, tick_text(t, ya.step));
    }
    if (ya.lo < 0.0 && ya.hi > 0.0) {
        cairo_set_line_width(cr, 0.6);
        cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
        cairo_move_to(cr, left, py(0.0));
        cairo_line_to(cr, right, py(0.0));
        cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    cairo_set_line_width(cr, 0.8);
    cairo_rectangle(cr, left, ptop, right - left, pbottom - ptop);
    cairo_stroke(cr);

    w.font(8.5);
    w.text_centred((left + right) / 2.0, pbottom + 24.0, p.x_label);
    cairo_save(cr);
    cairo_move_to(cr, kMargin + 8.0, (ptop + pbottom) / 2.0 + w.width(p.y_label) / 2.0);
    cairo_rotate(cr, -std::numbers::pi / 2.0);
    w.show(p.y_label);
    cairo_restore(cr);

    // Data: error bars, lines, markers.
    for (std::size_t k = 0; k < p.series.size(); ++k) {
        const auto& s = p.series[k];
        const Rgb c = kPalette[k % kPaletteSize];
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_set_line_width(cr, 0.8);
        for (std::size_t i = 0; i < s.err.size() && i < s.x.size(); ++i) {
            const double x = px(s.x[i]);
            cairo_move_to(cr, x, py(s.y[i] - s.err[i]));
            cairo_line_to(cr, x, py(s.y[i] + s.err[i]));
            cairo_move_to(cr, x - 3.0, py(s.y[i] - s.err[i]));
            cairo_line_to(cr, x + 3.0, py(s.y[i] - s.err[i]));
            cairo_move_to(cr, x - 3.0, py(s.y[i] + s.err[i]));
            cairo_line_to(cr, x + 3.0, py(s.y[i] + s.err[i]));
        }
        cairo_stroke(cr);
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (i == 0) {
                cairo_move_to(cr, px(s.x[i]), py(s.y[i]));
            } else {
                cairo_line_to(cr, px(s.x[i]), py(s.y[i]));
            }
        }
        cairo_stroke(cr);
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            cairo_arc(cr, px(s.x[i]), py(s.y[i]), 2.0, 0.0, 2.0 * std::numbers::pi);
            cairo_fill(cr);
        }
        if (legend) {
            const double ly = ptop + 8.0 + 11.0 * static_cast<double>(k);
            cairo_arc(cr, right + 10.0, ly - 2.5, 2.5, 0.0, 2.0 * std::numbers::pi);
            cairo_fill(cr);
            cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
            w.font(7.5);
            w.text(right + 17.0, ly, s.label);
        }
    }
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
}

}  // namespace gyrocal::report::pdf
