#include "gyrocal/report/certificate_pdf.hpp"

#include <cairo-pdf.h>
#include <cairo.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "format.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "statements.hpp"

namespace gyrocal::report {

namespace {

using detail::conformity_text;
using detail::consistency_text;
using detail::decimals_for;
using detail::fixed;
using detail::fmt;
using detail::kNotMeasured;
using detail::kPositioningStatement;
using detail::monte_carlo_text;
using detail::u_statement;

// A4 in PostScript points, 20 mm margins.
constexpr double kPageW = 595.276;
constexpr double kPageH = 841.890;
constexpr double kMargin = 56.69;
constexpr double kContentW = kPageW - 2.0 * kMargin;
constexpr double kBottom = kPageH - kMargin - 18.0;  // above the page footer
constexpr const char* kFont = "DejaVu Sans";
constexpr int kPlotsPerPage = 3;

// ---------------------------------------------------------------- data for the plots

struct Series {
    std::string label;
    std::vector<double> x;
    std::vector<double> y;
    std::vector<double> err;  // ± half-length of an error bar at each point; empty for none
};

struct Plot {
    std::string title;
    std::string x_label;
    std::string y_label;
    std::vector<Series> series;
    std::string note;         // one line under the title
    bool angle_axis = false;  // x is a calibration point: 0…360° in 60° steps
};

std::string condition_text(double rate_deg_s) {
    return fmt("%g °/s", rate_deg_s);
}

// The first repeat (the smallest repeat number) at one condition, by point: what analyze()
// compares for Cv and Cg (SPEC "Which readings feed which item").
using PointMap = std::map<long long, const analysis::RawReading*>;
long long point_key(double deg) {
    return std::llround(deg * 1e6);
}

struct ConditionData {
    int repeat = std::numeric_limits<int>::max();
    PointMap points;
};

// Relative change |M_c,i − M_ref,i| / |M_ref,i| × 100 % per point, one series per condition
// other than the reference, over the conditions `pick` accepts.
template <class Pick, class Label>
std::vector<Series> relative_changes(const analysis::RawDataSet& raw, Pick pick, Label label,
                                     const std::string& reference_label) {
    std::map<std::string, ConditionData> by_condition;
    std::vector<std::string> order;
    for (const auto& r : raw.readings) {
        if (r.item != analysis::Item::E || !r.rate_deg_s || !r.pointing || !r.point_deg ||
            !r.gyro_deg || !r.repeat || !pick(r)) {
            continue;
        }
        const std::string c = label(r);
        auto [it, inserted] = by_condition.try_emplace(c);
        if (inserted) {
            order.push_back(c);
        }
        ConditionData& d = it->second;
        if (*r.repeat < d.repeat) {
            d.repeat = *r.repeat;
            d.points.clear();
        }
        if (*r.repeat == d.repeat) {
            d.points.emplace(point_key(*r.point_deg), &r);
        }
    }
    std::vector<Series> out;
    const auto ref = by_condition.find(reference_label);
    if (ref == by_condition.end()) {
        return out;
    }
    for (const auto& c : order) {
        if (c == reference_label) {
            continue;
        }
        Series s;
        s.label = c;
        for (const auto& [key, reading] : by_condition[c].points) {
            const auto m = ref->second.points.find(key);
            if (m == ref->second.points.end() || *m->second->gyro_deg == 0.0) {
                continue;
            }
            const double m_ref = *m->second->gyro_deg;
            s.x.push_back(*reading->point_deg);
            s.y.push_back(std::fabs(*reading->gyro_deg - m_ref) / std::fabs(m_ref) * 100.0);
        }
        if (!s.x.empty()) {
            out.push_back(std::move(s));
        }
    }
    return out;
}

std::vector<Plot> make_plots(const CertificateInput& in) {
    const analysis::AnalysisResult& r = *in.result;
    std::vector<Plot> plots;
    if (r.e) {
        Plot p;
        Series s;
        s.label = "Eᵢ";
        const bool bars = r.uncertainty.has_value();
        for (const auto& pt : r.e->result.points) {
            s.x.push_back(pt.nominal.deg());
            s.y.push_back(pt.deviation.arcsec());
            if (bars) {
                s.err.push_back(r.uncertainty->u_reported);
            }
        }
        p.title = "Angular position deviation Eᵢ = Mᵢ − Sᵢ (7.4)";
        p.note = bars ? "error bars ±U = ±" +
                            fixed(r.uncertainty->u_reported, decimals_for(r.uncertainty->quantum)) +
                            "″ (k = " + fmt("%.3g", r.uncertainty->expanded.k) + ")"
                      : "U not evaluated (needs the 7.5 repeats): no error bars";
        p.x_label = "calibration point / °";
        p.angle_axis = true;
        p.y_label = "Eᵢ / ″";
        p.series.push_back(std::move(s));
        plots.push_back(std::move(p));
    }
    if (r.r) {
        Plot p;
        Series s;
        s.label = "Rᵢ";
        for (const auto& pt : r.r->points) {
            s.x.push_back(pt.nominal.deg());
            s.y.push_back(pt.r.arcsec());
        }
        p.title = "Repeatability Rᵢ per calibration point (7.5)";
        p.note = "Bessel standard deviation of Eᵢ,ⱼ over " + std::to_string(r.r->min_repeats) +
                 " or more repeats; R = max Rᵢ";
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
            p.note = "Bs = s(M) / T = " + fmt("%.3g", r.bs->bs.deg_h()) +
                     " °/h over T = " + fmt("%.3g", r.bs->span_h) + " h, " +
                     std::to_string(r.bs->readings) + " readings";
            p.x_label = "t from the first reading / min";
            p.y_label = "Mᵤ / ″";
            p.series.push_back(std::move(s));
            plots.push_back(std::move(p));
        }
    }
    const auto ref_rate = r.options.reference_rate_deg_s;
    const auto ref_pointing = r.options.reference_pointing;
    if (r.cv && in.raw != nullptr) {
        auto series = relative_changes(
            *in.raw, [&](const analysis::RawReading& rd) { return *rd.pointing == ref_pointing; },
            [](const analysis::RawReading& rd) { return condition_text(*rd.rate_deg_s); },
            condition_text(ref_rate));
        if (!series.empty()) {
            Plot p;
            p.title = "Rate consistency: change against " + condition_text(ref_rate) + " (7.6)";
            p.note = "|Mᵥ,ᵢ − M₆₀,ᵢ| / |M₆₀,ᵢ| per point and rate, axis " +
                     std::string{to_string(ref_pointing)} + "; Cv = " + fmt("%.3g", r.cv->value()) +
                     " %";
            p.x_label = "calibration point / °";
            p.angle_axis = true;
            p.y_label = "relative change / %";
            p.series = std::move(series);
            plots.push_back(std::move(p));
        }
    }
    if (r.cg && in.raw != nullptr) {
        const auto ref_key = std::llround(ref_rate * 1e6);
        auto series = relative_changes(
            *in.raw,
            [&](const analysis::RawReading& rd) {
                return std::llround(*rd.rate_deg_s * 1e6) == ref_key;
            },
            [](const analysis::RawReading& rd) { return std::string{to_string(*rd.pointing)}; },
            std::string{to_string(ref_pointing)});
        if (!series.empty()) {
            Plot p;
            p.title = "Pointing consistency: change against axis " +
                      std::string{to_string(ref_pointing)} + " (7.7)";
            p.note = "|M_g,ᵢ − M_up,ᵢ| / |M_up,ᵢ| per point and pointing, at " +
                     condition_text(ref_rate) + "; Cg = " + fmt("%.3g", r.cg->value()) + " %";
            p.x_label = "calibration point / °";
            p.angle_axis = true;
            p.y_label = "relative change / %";
            p.series = std::move(series);
            plots.push_back(std::move(p));
        }
    }
    return plots;
}

// ---------------------------------------------------------------- drawing

struct Rgb {
    double r, g, b;
};
constexpr Rgb kPalette[] = {{0.00, 0.27, 0.60}, {0.80, 0.20, 0.10}, {0.10, 0.55, 0.20},
                            {0.55, 0.25, 0.65}, {0.90, 0.55, 0.00}, {0.00, 0.60, 0.65},
                            {0.60, 0.45, 0.25}, {0.85, 0.30, 0.60}};
constexpr std::size_t kPaletteSize = sizeof kPalette / sizeof kPalette[0];

class Writer {
  public:
    Writer(cairo_t* cr, const CertificateInput& in, int pages) : cr_(cr), in_(in), pages_(pages) {}

    void font(double size, bool bold = false) {
        cairo_select_font_face(cr_, kFont, CAIRO_FONT_SLANT_NORMAL,
                               bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
        cairo_set_font_size(cr_, size);
        size_ = size;
    }
    double width(const std::string& s) {
        cairo_text_extents_t e;
        cairo_text_extents(cr_, s.c_str(), &e);
        return e.x_advance;
    }
    void text(double x, double baseline, const std::string& s) {
        cairo_move_to(cr_, x, baseline);
        cairo_show_text(cr_, s.c_str());
    }
    void text_right(double x, double baseline, const std::string& s) {
        text(x - width(s), baseline, s);
    }
    void text_centred(double x, double baseline, const std::string& s) {
        text(x - width(s) / 2.0, baseline, s);
    }

    // Splits text into lines no wider than `w` at the current font, breaking at spaces.
    std::vector<std::string> wrap(const std::string& s, double w) {
        std::vector<std::string> lines;
        std::string line;
        std::size_t pos = 0;
        while (pos <= s.size()) {
            std::size_t end = s.find(' ', pos);
            if (end == std::string::npos) {
                end = s.size();
            }
            const std::string word = s.substr(pos, end - pos);
            const std::string candidate = line.empty() ? word : line + " " + word;
            if (!line.empty() && width(candidate) > w) {
                lines.push_back(line);
                line = word;
            } else {
                line = candidate;
            }
            pos = end + 1;
        }
        if (!line.empty() || lines.empty()) {
            lines.push_back(line);
        }
        return lines;
    }

    double line_height() const { return size_ * 1.35; }

    // A paragraph at the left margin from y_, wrapped to the content width.
    void paragraph(const std::string& s, double size, bool bold = false, double indent = 0.0) {
        font(size, bold);
        for (const auto& l : wrap(s, kContentW - indent)) {
            need(line_height());
            y_ += line_height();
            text(kMargin + indent, y_, l);
        }
    }
    void heading(const std::string& s) {
        need(60.0);  // a heading with at least a few lines under it, never alone at the foot
        y_ += 8.0;
        paragraph(s, 11.5, true);
        y_ += 3.0;
        rule(0.6);
        y_ += 2.0;
    }
    void rule(double w) {
        cairo_set_line_width(cr_, w);
        cairo_move_to(cr_, kMargin, y_ + 2.0);
        cairo_line_to(cr_, kMargin + kContentW, y_ + 2.0);
        cairo_stroke(cr_);
    }

    // A table: column widths (summing to at most the content width), a bold header and rows
    // whose cells wrap within their column.
    void table(const std::vector<double>& widths, const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows, double size = 9.0) {
        const auto draw_row = [&](const std::vector<std::string>& cells, bool bold) {
            font(size, bold);
            std::vector<std::vector<std::string>> wrapped;
            std::size_t n = 1;
            for (std::size_t c = 0; c < cells.size(); ++c) {
                wrapped.push_back(wrap(cells[c], widths[c] - 6.0));
                n = std::max(n, wrapped.back().size());
            }
            need(line_height() * static_cast<double>(n) + 2.0);
            double x = kMargin;
            for (std::size_t c = 0; c < cells.size(); ++c) {
                for (std::size_t l = 0; l < wrapped[c].size(); ++l) {
                    text(x, y_ + line_height() * static_cast<double>(l + 1), wrapped[c][l]);
                }
                x += widths[c];
            }
            y_ += line_height() * static_cast<double>(n) + 2.0;
        };
        draw_row(header, true);
        rule(0.5);
        y_ += 1.0;
        for (const auto& r : rows) {
            draw_row(r, false);
        }
        rule(0.3);
        y_ += 2.0;
    }

    // Key/value lines: keys in a column of width `key_w`.
    void fields(const std::vector<std::pair<std::string, std::string>>& kv, double key_w = 120.0) {
        for (const auto& [k, v] : kv) {
            font(9.5);
            need(9.5 * 1.35 * static_cast<double>(wrap(v, kContentW - key_w).size()));
            font(9.5, true);
            y_ += 9.5 * 1.35;
            text(kMargin, y_, k);
            font(9.5);
            const auto lines = wrap(v, kContentW - key_w);
            for (std::size_t l = 0; l < lines.size(); ++l) {
                if (l > 0) {
                    y_ += line_height();
                }
                text(kMargin + key_w, y_, lines[l]);
            }
        }
    }

    // Starts page `n` (1-based): the running header and footer.
    void begin_page(int n) {
        page_ = n;
        y_ = kMargin;
        cairo_set_source_rgb(cr_, 0.35, 0.35, 0.35);
        font(7.5);
        text(kMargin, kMargin - 18.0,
             "gyrocal calibration certificate · session " + in_.identity.session_id);
        text_right(kMargin + kContentW, kMargin - 18.0, in_.identity.date);
        const std::string foot = "instrument " + in_.identity.instrument_model + ", serial " +
                                 in_.identity.instrument_serial + " · page " + std::to_string(n) +
                                 " of " + std::to_string(pages_);
        text(kMargin, kPageH - kMargin + 4.0, foot);
        cairo_set_source_rgb(cr_, 0.0, 0.0, 0.0);
    }
    void end_page() { cairo_show_page(cr_); }

    // Continues on a new page when `height` more would run into the footer: a page of text
    // that grows (more flags, a longer budget) flows on, and the footer's "page i of n"
    // counts it (draw() measures the pages in a first pass).
    void need(double height) {
        if (y_ + height > kBottom) {
            end_page();
            begin_page(page_ + 1);
        }
    }
    int page() const { return page_; }

    double& y() { return y_; }
    cairo_t* cr() { return cr_; }

  private:
    cairo_t* cr_;
    const CertificateInput& in_;
    int pages_;
    int page_ = 0;
    double y_ = kMargin;
    double size_ = 10.0;
};

std::string range_text(const std::optional<double>& lo, const std::optional<double>& hi,
                       const char* unit) {
    if (!lo && !hi) {
        return "not recorded";
    }
    if (lo && hi) {
        return fmt("%.1f", *lo) + " " + unit + " to " + fmt("%.1f", *hi) + " " + unit;
    }
    return (lo ? "from " + fmt("%.1f", *lo) : "up to " + fmt("%.1f", *hi)) + " " + unit;
}

// The analysis names a rate condition "10 deg/s"; the certificate writes °/s.
std::string condition_label(std::string s) {
    const std::string ascii = " deg/s";
    if (s.size() >= ascii.size() && s.compare(s.size() - ascii.size(), ascii.size(), ascii) == 0) {
        s.replace(s.size() - ascii.size(), ascii.size(), " °/s");
    }
    return s;
}

std::string or_unknown(const std::string& s) {
    return s.empty() ? "not stated" : s;
}

// ---------------------------------------------------------------- page 1

void page_results(Writer& w, const CertificateInput& in) {
    const analysis::AnalysisResult& r = *in.result;
    const auto& id = in.identity;
    w.paragraph("Calibration certificate — optical gyro goniometer", 17.0, true);
    w.y() += 2.0;
    w.paragraph(
        "Calibrated after the calibration specification for optical gyro goniometers (JJF, "
        "“Calibration Specification for Optical Gyro Goniometers”), clause 7, with the "
        "uncertainty of Appendix A; this page is the inner page of Appendix B.",
        9.0);

    w.heading("Identity");
    w.fields({{"Instrument model", or_unknown(id.instrument_model)},
              {"Serial number", or_unknown(id.instrument_serial)},
              {"Station", or_unknown(id.station_name)},
              {"Operator", or_unknown(id.operator_name)},
              {"Date", or_unknown(id.date)},
              {"Session", or_unknown(id.session_id)},
              {"Procedure", or_unknown(id.procedure)},
              {"Procedure hash", or_unknown(id.procedure_hash)},
              {"Raw readings", (r.source.empty() ? std::string{"—"} : r.source) + " (" +
                                   std::to_string(r.rows) + " readings)"}});

    w.heading("Conditions during the session");
    w.fields({{"Temperature",
               range_text(in.conditions.temperature_min_c, in.conditions.temperature_max_c, "°C")},
              {"Relative humidity",
               range_text(in.conditions.humidity_min_pct, in.conditions.humidity_max_pct, "%")}});

    w.heading("Standards used");
    if (in.standards.empty()) {
        w.paragraph("none recorded", 9.5);
    } else {
        std::vector<std::vector<std::string>> rows;
        for (const auto& s : in.standards) {
            rows.push_back({s.name, s.model, s.serial, s.certificate});
        }
        w.table({150.0, 110.0, 90.0, kContentW - 350.0},
                {"standard", "model", "serial", "certificate"}, rows);
    }

    w.heading("Calibration results (Appendix B)");
    const int d = r.uncertainty ? decimals_for(r.uncertainty->quantum) : 2;
    std::vector<std::vector<std::string>> rows;
    if (r.k) {
        std::string note = r.k->result.lsq
                               ? fmt("least squares %.7g counts/°", r.k->result.lsq->slope)
                               : std::string{};
        note += r.k->result.earth_rate_corrected
                    ? (r.k->earth_rate_deg_h
                           ? fmt("; Earth rate %.4g °/h corrected", *r.k->earth_rate_deg_h)
                           : std::string{"; Earth rate corrected"})
                    : std::string{"; Earth rate not corrected"};
        note += fmt("; u(K) = %.2g counts/°", metrology::round_up_significant(r.k->result.u_k, 2));
        rows.push_back({"1", "scale factor K", fmt("%.7g counts/°", r.k->result.k), note});
    } else {
        rows.push_back({"1", "scale factor K", kNotMeasured, ""});
    }
    if (r.k && r.k->result.linearity_percent) {
        rows.push_back({"2", "scale-factor linearity Kl",
                        fmt("%.3g %%", *r.k->result.linearity_percent),
                        std::to_string(r.k->runs) + " runs"});
    } else {
        rows.push_back({"2", "scale-factor linearity Kl", kNotMeasured, ""});
    }
    if (r.bs) {
        rows.push_back({"3", "zero drift Bs", fmt("%.3g °/h", r.bs->bs.deg_h()),
                        fmt("range-based %.3g °/h; ", r.bs->range_based.deg_h()) +
                            std::to_string(r.bs->readings) + " readings"});
    } else {
        rows.push_back({"3", "zero drift Bs", kNotMeasured, ""});
    }
    rows.push_back({"4", "angular position deviation E",
                    r.e ? "±" + fixed(r.e->result.e.arcsec(), d) + "″" : kNotMeasured,
                    r.e ? "repeat " + std::to_string(r.e->repeat) + " at " +
                              condition_text(r.options.reference_rate_deg_s) + ", axis " +
                              std::string{to_string(r.options.reference_pointing)}
                        : ""});
    rows.push_back({"5", "angular position repeatability R",
                    r.r ? fixed(r.r->r.arcsec(), d) + "″" : kNotMeasured,
                    r.r ? "max Rᵢ over " + std::to_string(r.r->points.size()) + " points" +
                              fmt("; pooled %.2g″", r.r->pooled.arcsec()) +
                              fmt(" (ν = %.0f)", static_cast<double>(r.r->pooled_dof))
                        : ""});
    rows.push_back({"6", "rate consistency Cv", r.cv ? consistency_text(*r.cv) : kNotMeasured,
                    r.cv ? "worst at " + condition_label(r.cv->result.worst_condition) + ", " +
                               fmt("%g°", r.cv->result.worst_point.deg())
                         : ""});
    rows.push_back({"7", "pointing consistency Cg", r.cg ? consistency_text(*r.cg) : kNotMeasured,
                    r.cg ? "worst at " + r.cg->result.worst_condition + ", " +
                               fmt("%g°", r.cg->result.worst_point.deg())
                         : ""});
    w.table({18.0, 170.0, 120.0, kContentW - 308.0}, {"#", "item", "result", "remarks"}, rows, 9.5);

    w.y() += 4.0;
    if (r.uncertainty) {
        w.paragraph("Measurement uncertainty of the angular position deviation: " +
                        u_statement(*r.uncertainty),
                    10.0, true);
    } else {
        w.paragraph(
            "Measurement uncertainty of the angular position deviation: not evaluated (needs "
            "the 7.5 repeats)",
            10.0, true);
    }
    if (!r.conformity.empty()) {
        w.y() += 4.0;
        w.paragraph(
            "Statement of conformity (the probabilities take the measurand's PDF as "
            "N(y, u_c²)):",
            9.0, true);
        for (const auto& c : r.conformity) {
            w.paragraph(conformity_text(c), 8.5);
        }
    }
    w.y() += 6.0;
    w.paragraph(
        "The results relate only to the instrument calibrated, at the time and under the "
        "conditions stated. Recommended recalibration interval: at most 12 months (clause 9).",
        8.0);
}

// ---------------------------------------------------------------- page 2

void page_budget(Writer& w, const CertificateInput& in) {
    const analysis::AnalysisResult& r = *in.result;
    w.heading("Uncertainty budget of the angular position deviation (Appendix A)");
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
        w.table({62.0, kContentW - 62.0 - 36.0 - 72.0 - 62.0, 36.0, 72.0, 62.0},
                {"component", "source", "type", "distribution", "u(xᵢ)"}, rows);
        w.y() += 2.0;
        w.fields({{"Combined u_c", fixed(u.uc_reported, decimals_for(u.uc_quantum)) + "″ (" +
                                       fmt("%.4f", u.expanded.uc) + "″ unrounded)"},
                  {"Expanded U",
                   "U = k·u_c = " + fmt("%.3g", u.expanded.k) + " × " + fmt("%.4f", u.expanded.uc) +
                       "″ = " + fmt("%.4f", u.expanded.u_expanded) + "″, reported " +
                       fixed(u.u_reported, d) + "″" +
                       (u.u_from_monte_carlo ? " (the Monte Carlo's interval)" : "")}});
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

    w.heading("Type B inputs");
    std::vector<std::vector<std::string>> inputs;
    for (const auto& p : r.station.provenance()) {
        inputs.push_back({p.key, fmt("%g", p.value),
                          p.from_station ? "station config" : "Appendix A's own figure"});
    }
    w.table({170.0, 80.0, kContentW - 250.0}, {"input", "value", "from"}, inputs);
    if (!r.station.source.empty()) {
        w.paragraph("station file: " + r.station.source, 8.0);
    }

    w.heading("Flags");
    if (r.flags.empty()) {
        w.paragraph("none: the data follow the specification's conditions", 9.5);
    } else {
        for (const auto& f : r.flags) {
            w.paragraph("[" + f.code + "] " + f.message, 9.0);
        }
    }

    if (!r.records.empty()) {
        std::string heading = "Records: Earth-rate compensation (clause 7), rotation-time bounds";
        if (std::any_of(r.records.begin(), r.records.end(), [](const analysis::Flag& f) {
                return f.code == "readings_not_analysed";
            })) {
            heading += ", readings not analysed";
        }
        w.heading(heading);
        for (const auto& f : r.records) {
            w.paragraph(f.message, 9.0);
        }
    }

    w.heading("Method notes (Decisions used)");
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
    notes.push_back(r.options.coverage.method == metrology::Coverage::Method::welch_satterthwaite
                        ? fmt("Coverage: k = t(ν_eff) for p = %.2f, ν_eff by Welch–Satterthwaite.",
                              r.options.coverage.probability)
                        : fmt("Coverage: a fixed coverage factor k = %g.", r.options.coverage.k));
    for (const auto& n : notes) {
        w.paragraph("• " + n, 9.0);
        w.y() += 2.0;
    }
}

// ---------------------------------------------------------------- plots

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
    cairo_show_text(cr, p.y_label.c_str());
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

// ---------------------------------------------------------------- output

// cairo's stream sink: a FILE* whose first write error is kept.
struct Sink {
    std::FILE* file = nullptr;
    int error = 0;
};

cairo_status_t write_to_sink(void* closure, const unsigned char* data, unsigned int length) {
    auto* sink = static_cast<Sink*>(closure);
    if (sink->error != 0) {
        return CAIRO_STATUS_WRITE_ERROR;
    }
    if (std::fwrite(data, 1, length, sink->file) != length) {
        sink->error = errno != 0 ? errno : EIO;
        return CAIRO_STATUS_WRITE_ERROR;
    }
    return CAIRO_STATUS_SUCCESS;
}

Error io_error(const std::filesystem::path& file, const std::string& what) {
    return make_error(Errc::io, "cannot write certificate " + file.string() + ": " + what);
}

// Draws the certificate with "page i of `pages`" in the footers; returns the pages drawn.
int draw(cairo_surface_t* surface, const CertificateInput& in, int pages) {
    const auto plots = make_plots(in);
    cairo_t* cr = cairo_create(surface);
    Writer w(cr, in, pages);
    w.begin_page(1);
    page_results(w, in);
    w.end_page();
    w.begin_page(w.page() + 1);
    page_budget(w, in);
    w.end_page();
    const int first_plot_page = w.page() + 1;
    int drawn = w.page();
    const double slot = (kBottom - kMargin) / kPlotsPerPage;
    for (std::size_t i = 0; i < plots.size(); ++i) {
        const auto on_page = static_cast<int>(i % kPlotsPerPage);
        if (on_page == 0) {
            w.begin_page(first_plot_page + static_cast<int>(i / kPlotsPerPage));
            drawn = w.page();
        }
        draw_plot(w, plots[i], kMargin + slot * on_page, slot);
        if (on_page == kPlotsPerPage - 1 || i + 1 == plots.size()) {
            w.end_page();
        }
    }
    cairo_destroy(cr);
    return drawn;
}

// Two passes: the text pages grow with the session (flags, records), so the first pass, on a
// recording surface that writes nothing, counts the pages for the second's footers.
int measure_pages(const CertificateInput& in) {
    cairo_surface_t* measure = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, nullptr);
    const int pages = draw(measure, in, 0);
    cairo_surface_destroy(measure);
    return pages;
}

void draw(cairo_surface_t* surface, const CertificateInput& in) {
    draw(surface, in, measure_pages(in));
}

}  // namespace

int certificate_page_count(const CertificateInput& in) {
    return in.result == nullptr ? 0 : measure_pages(in);
}

Result<void> write_certificate_pdf(const CertificateInput& in, const std::filesystem::path& file) {
    if (in.result == nullptr) {
        return make_error(Errc::invalid_state, "certificate without analysis results");
    }
    const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
    const std::filesystem::path tmp = dir / ("." + file.filename().string() + ".tmp");

    Sink sink;
    sink.file = std::fopen(tmp.c_str(), "wb");
    if (sink.file == nullptr) {
        return io_error(file, std::strerror(errno));
    }
    const auto fail = [&](const std::string& what) -> Result<void> {
        if (sink.file != nullptr) {
            std::fclose(sink.file);
        }
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        return io_error(file, what);
    };

    cairo_surface_t* surface =
        cairo_pdf_surface_create_for_stream(write_to_sink, &sink, kPageW, kPageH);
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_TITLE,
                                   "Calibration certificate — optical gyro goniometer");
    cairo_pdf_surface_set_metadata(
        surface, CAIRO_PDF_METADATA_SUBJECT,
        ("session " + in.identity.session_id + ", serial " + in.identity.instrument_serial)
            .c_str());
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "gyrocal");
    // The creation date is the certificate's own date, not the moment it was drawn: the same
    // session's readings give the same bytes, whenever (and however often) it is drawn.
    if (in.identity.date.size() == 10) {
        cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATE_DATE,
                                       (in.identity.date + "T00:00:00Z").c_str());
    }
    draw(surface, in);
    cairo_surface_finish(surface);
    const cairo_status_t status = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (status != CAIRO_STATUS_SUCCESS) {
        return fail(sink.error != 0 ? std::strerror(sink.error)
                                    : std::string{cairo_status_to_string(status)});
    }
    if (std::fflush(sink.file) != 0 || ::fsync(::fileno(sink.file)) != 0) {
        return fail(std::strerror(errno));
    }
    const int closed = std::fclose(sink.file);
    sink.file = nullptr;
    if (closed != 0) {
        return fail(std::strerror(errno));
    }
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) {
        return fail(ec.message());
    }
    return {};
}

}  // namespace gyrocal::report
