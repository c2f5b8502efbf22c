#include "gyrocal/report/certificate_pdf.hpp"

#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "format.hpp"
#include "gyrocal/api/file_io.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "gyrocal/report/flag_text.hpp"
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
// DejaVu Sans has the ″ ° ᵢ ₆₀ glyphs; Noto Sans CJK SC (fonts-noto-cjk) the Chinese. cairo's
// text API takes one face at a time, so text is drawn in runs, each in the face that has it.
constexpr const char* kFont = "DejaVu Sans";
constexpr const char* kFontCjk = "Noto Sans CJK SC";

// The code point at s[i] and its length in bytes (a malformed byte counts as one).
std::pair<char32_t, std::size_t> decode(const std::string& s, std::size_t i) {
    const auto b = static_cast<unsigned char>(s[i]);
    const std::size_t n = b < 0x80           ? 1
                          : (b >> 5) == 0x6  ? 2
                          : (b >> 4) == 0xE  ? 3
                          : (b >> 3) == 0x1E ? 4
                                             : 1;
    if (n == 1 || i + n > s.size()) {
        return {b, 1};
    }
    char32_t c = b & (0x7F >> n);
    for (std::size_t k = 1; k < n; ++k) {
        c = (c << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    }
    return {c, n};
}

// CJK radicals to ideographs, CJK punctuation, compatibility ideographs, full-width forms.
bool is_cjk(char32_t c) {
    return (c >= 0x2E80 && c <= 0x9FFF) || (c >= 0xF900 && c <= 0xFAFF) ||
           (c >= 0xFE30 && c <= 0xFE4F) || (c >= 0xFF00 && c <= 0xFFEF);
}

// The text in runs of one face: {run, is CJK}.
std::vector<std::pair<std::string, bool>> face_runs(const std::string& s) {
    std::vector<std::pair<std::string, bool>> runs;
    for (std::size_t i = 0; i < s.size();) {
        const auto [c, n] = decode(s, i);
        const bool cjk = is_cjk(c);
        if (runs.empty() || runs.back().second != cjk) {
            runs.emplace_back(std::string{}, cjk);
        }
        runs.back().first.append(s, i, n);
        i += n;
    }
    return runs;
}
constexpr int kPlotsPerPage = 3;
constexpr double kKeyWidth = 165.0;  // the key column of the certificate's fields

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
        size_ = size;
        bold_ = bold;
        face(false);
    }
    double width(const std::string& s) {
        double w = 0.0;
        for (const auto& [run, cjk] : face_runs(s)) {
            face(cjk);
            cairo_text_extents_t e;
            cairo_text_extents(cr_, run.c_str(), &e);
            w += e.x_advance;
        }
        face(false);
        return w;
    }
    // Draws `s` at the current point, run by run (each run advances the point).
    void show(const std::string& s) {
        for (const auto& [run, cjk] : face_runs(s)) {
            face(cjk);
            cairo_show_text(cr_, run.c_str());
        }
        face(false);
    }
    void text(double x, double baseline, const std::string& s) {
        cairo_move_to(cr_, x, baseline);
        show(s);
    }
    void text_right(double x, double baseline, const std::string& s) {
        text(x - width(s), baseline, s);
    }
    void text_centred(double x, double baseline, const std::string& s) {
        text(x - width(s) / 2.0, baseline, s);
    }

    // Splits text into lines no wider than `w` at the current font: at spaces, between Chinese
    // characters (which take no spaces), and inside a word wider than a line (a hash, a path),
    // so no line runs past the margin whatever the text.
    std::vector<std::string> wrap(const std::string& s, double w) {
        struct Piece {
            std::string text;
            bool space_before;
        };
        std::vector<Piece> pieces;
        std::size_t pos = 0;
        while (pos <= s.size()) {
            std::size_t end = s.find(' ', pos);
            if (end == std::string::npos) {
                end = s.size();
            }
            bool first = true;
            std::string part;
            const auto flush = [&] {
                if (!part.empty()) {
                    pieces.push_back({part, first && pos != 0});
                    first = false;
                    part.clear();
                }
            };
            for (std::size_t i = pos; i < end;) {
                const auto [c, n] = decode(s, i);
                if (is_cjk(c)) {
                    flush();
                    part.assign(s, i, n);
                    flush();
                } else {
                    if (!part.empty() && width(part + s.substr(i, n)) > w) {
                        flush();
                    }
                    part.append(s, i, n);
                }
                i += n;
            }
            flush();
            pos = end + 1;
        }
        std::vector<std::string> lines;
        std::string line;
        for (const auto& p : pieces) {
            const std::string candidate =
                line.empty() ? p.text : line + (p.space_before ? " " : "") + p.text;
            if (!line.empty() && width(candidate) > w) {
                lines.push_back(line);
                line = p.text;
            } else {
                line = candidate;
            }
        }
        if (!line.empty() || lines.empty()) {
            lines.push_back(line);
        }
        return lines;
    }

    // Noto Sans CJK's boxes are 1.45 em tall (DejaVu's 1.16): lines holding Chinese are set
    // at 1.5 em, so no line's glyphs reach into the next one's.
    double line_height() const { return size_ * (chinese() ? 1.5 : 1.35); }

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
            need(line_height() * static_cast<double>(wrap(v, kContentW - key_w).size()));
            font(9.5, true);
            y_ += line_height();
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
    // A label in the certificate's language(s): "校准日期 Calibration date", or one of them.
    std::string L(const char* zh, const std::string& en) const {
        switch (in_.language) {
            case Language::zh:
                return zh;
            case Language::en:
                return en;
            case Language::zh_en:
                break;
        }
        return std::string{zh} + " " + en;
    }
    bool chinese() const { return in_.language != Language::en; }
    // `s` cut, with an ellipsis, to fit `w` at the current font.
    std::string fit(std::string s, double w) {
        if (width(s) <= w) {
            return s;
        }
        while (!s.empty() && width(s + "…") > w) {
            do {
                s.pop_back();
            } while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80);
            if (!s.empty() && static_cast<unsigned char>(s.back()) >= 0xC0) {
                s.pop_back();
            }
        }
        return s + "…";
    }
    bool english() const { return in_.language != Language::zh; }

    // "No. GC-2026-0001", or the draft's name: every page carries it (17025 7.8.2.1 d).
    std::string document_id() const {
        if (in_.status.issued) {
            return L("证书编号", "Certificate No.") + " " + in_.status.number;
        }
        return L("草稿", "DRAFT") + " · " + L("会话", "session") + " " + in_.identity.session_id;
    }
    std::string page_of(int n) const {
        const std::string i = std::to_string(n);
        const std::string total = std::to_string(pages_);
        std::string out;
        if (chinese()) {
            out = "第 " + i + " 页 共 " + total + " 页";
        }
        if (english()) {
            out += (out.empty() ? "" : " · ") + std::string{"page "} + i + " of " + total;
        }
        return out;
    }

    // Starts page `n` (1-based): the running header (the certificate's number) and footer
    // ("page i of n" with the number again, the laboratory and the instrument).
    void begin_page(int n) {
        page_ = n;
        y_ = kMargin;
        cairo_set_source_rgb(cr_, 0.35, 0.35, 0.35);
        font(7.5);
        text(kMargin, kMargin - 18.0,
             L("校准证书", "Calibration certificate") + " · " + document_id());
        text_right(kMargin + kContentW, kMargin - 18.0, page_of(n));
        const std::string right = document_id() + " · " + page_of(n);
        text_right(kMargin + kContentW, kPageH - kMargin + 4.0, right);
        std::string left =
            (in_.laboratory.name.empty() ? std::string{} : in_.laboratory.name + " · ") +
            in_.identity.instrument_model + " " + in_.identity.instrument_serial;
        text(kMargin, kPageH - kMargin + 4.0, fit(left, kContentW - width(right) - 12.0));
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
    bool bold_ = false;

    void face(bool cjk) {
        cairo_select_font_face(cr_, cjk ? kFontCjk : kFont, CAIRO_FONT_SLANT_NORMAL,
                               bold_ ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
        cairo_set_font_size(cr_, size_);
    }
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

std::string dates_text(const CertificateIdentity& id) {
    if (id.calibration_first.empty()) {
        return or_unknown(id.calibration_last);
    }
    if (id.calibration_last.empty() || id.calibration_last == id.calibration_first) {
        return id.calibration_first;
    }
    return id.calibration_first + " – " + id.calibration_last;
}

std::string rates_text(const CertificateInput& in) {
    std::string out;
    for (const double r : in.rates_deg_s) {
        out += (out.empty() ? "" : ", ") + fmt("%g", r);
    }
    return out.empty() ? "not recorded" : out + " °/s";
}

std::string join(const std::vector<std::string>& parts, const char* sep) {
    std::string out;
    for (const auto& p : parts) {
        out += (out.empty() ? "" : sep) + p;
    }
    return out;
}

// 17025 7.8.4.1 c): how the results are traceable. The laboratory's own statement when it
// gives one.
std::string traceability_text(const Writer& w, const CertificateInput& in) {
    if (!in.laboratory.traceability.empty()) {
        return in.laboratory.traceability;
    }
    return w.L(
        "本次校准所用测量标准（转台、计时器、环境传感器）经上表所列证书溯源至国家计量基准"
        "（JJG 2057 平面角计量器具检定系统）。",
        "The results are traceable to the national standards of plane angle (JJG 2057) "
        "through the calibration certificates of the standards listed above.");
}

// The deviations from the method, summarised where a reader of page 1 sees them: the overrides,
// and the flags by kind (each one, with its reading, is on the budget page).
std::vector<std::string> deviations(const Writer& w, const CertificateInput& in) {
    std::vector<std::string> out;
    for (const auto& o : in.overrides) {
        out.push_back(w.L("规则被覆盖：", "Override: ") + o.what +
                      (w.english() ? "; reason: " : "；原因：") + o.reason +
                      (o.by.empty() ? "" : " (" + o.by + ")"));
    }
    const auto& flags = in.result->flags;
    if (!flags.empty()) {
        std::string text;
        if (w.chinese()) {
            text = "测量中标记 " + std::to_string(flags.size()) + " 项（" +
                   flag_summary(flags, true) + "），逐项见“偏离与标记”。";
        }
        if (w.english()) {
            text += (text.empty() ? "" : " ") + std::to_string(flags.size()) + " flag" +
                    (flags.size() == 1 ? "" : "s") + " raised while measuring (" +
                    flag_summary(flags, false) +
                    "), each listed with its reading under \"Deviations and flags\".";
        }
        out.push_back(text);
    }
    return out;
}

void page_results(Writer& w, const CertificateInput& in) {
    const analysis::AnalysisResult& r = *in.result;
    const auto& id = in.identity;
    const auto& lab = in.laboratory;
    // The issuer first (17025 7.8.2.1 b), then what and for whom, then the results: page 1
    // holds Appendix B's inner page and the summary of every deviation, whatever follows.
    if (!lab.name.empty()) {
        w.paragraph(lab.name, 11.0, true);
        std::string line = lab.address;
        if (!lab.accreditation.empty()) {
            line += (line.empty() ? "" : " · ") + lab.accreditation;
        }
        if (!line.empty()) {
            w.paragraph(line, 8.0);
        }
        w.y() += 4.0;
    }
    w.paragraph(w.L("光学陀螺测角仪校准证书", "Calibration certificate — optical gyro goniometer"),
                15.0, true);
    if (!in.status.issued) {
        w.paragraph(w.L("草稿：尚未签发，不作为校准证书使用。",
                        "DRAFT: not issued; not valid as a calibration certificate until a "
                        "signatory issues it."),
                    9.5, true);
    } else if (!in.status.replaces.empty()) {
        const bool amend = in.status.correction == "amendment";
        w.paragraph((amend ? w.L("本证书修改证书", "This certificate amends certificate")
                           : w.L("本证书替代证书", "This certificate replaces certificate")) +
                        " " + in.status.replaces + ": " + in.status.correction_reason,
                    9.5, true);
    }
    w.y() += 2.0;
    w.paragraph(w.L(kSpecificationZh, "Calibrated after") + " " +
                    (w.english() ? std::string{kSpecificationEn} +
                                       ", clause 7, with the "
                                       "uncertainty of Appendix A; the results are Appendix B's "
                                       "inner page."
                                 : std::string{"第 7 章，不确定度按附录 A。"}),
                8.0);
    w.y() += 2.0;
    const auto customer = in.customer.address.empty()
                              ? or_unknown(in.customer.name)
                              : or_unknown(in.customer.name) + ", " + in.customer.address;
    w.fields(
        {{w.L("证书编号", "Certificate No."),
          in.status.issued ? in.status.number : w.L("草稿，未编号", "draft, no number yet")},
         {w.L("委托方", "Customer"), customer},
         {w.L("被校仪器", "Instrument"),
          w.L("光学陀螺测角仪", "optical gyro goniometer") + ", " +
              join({or_unknown(id.instrument_manufacturer), or_unknown(id.instrument_model)}, " ") +
              ", " + w.L("编号", "serial") + " " + or_unknown(id.instrument_serial)},
         {w.L("校准日期", "Calibrated on"), dates_text(id)},
         {w.L("签发日期", "Issued on"),
          in.status.issued ? or_unknown(in.status.issue_date) : w.L("未签发", "not issued")}},
        kKeyWidth);

    w.heading(w.L("校准结果（附录 B）", "Calibration results (Appendix B)"));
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
        rows.push_back(
            {"1", w.L("标度因数 K", "scale factor K"), fmt("%.7g counts/°", r.k->result.k), note});
    } else {
        rows.push_back({"1", w.L("标度因数 K", "scale factor K"), w.L("未测", kNotMeasured), ""});
    }
    if (r.k && r.k->result.linearity_percent) {
        rows.push_back({"2", w.L("标度因数线性度 Kl", "scale-factor linearity Kl"),
                        fmt("%.3g %%", *r.k->result.linearity_percent),
                        std::to_string(r.k->runs) + " runs"});
    } else {
        rows.push_back({"2", w.L("标度因数线性度 Kl", "scale-factor linearity Kl"),
                        w.L("未测", kNotMeasured), ""});
    }
    if (r.bs) {
        rows.push_back({"3", w.L("零位漂移 Bs", "zero drift Bs"), fmt("%.3g °/h", r.bs->bs.deg_h()),
                        fmt("range-based %.3g °/h; ", r.bs->range_based.deg_h()) +
                            std::to_string(r.bs->readings) + " readings"});
    } else {
        rows.push_back({"3", w.L("零位漂移 Bs", "zero drift Bs"), w.L("未测", kNotMeasured), ""});
    }
    rows.push_back({"4", w.L("角位置测量偏差 E", "angular position deviation E"),
                    r.e ? "±" + fixed(r.e->result.e.arcsec(), d) + "″" : w.L("未测", kNotMeasured),
                    r.e ? "repeat " + std::to_string(r.e->repeat) + " at " +
                              condition_text(r.options.reference_rate_deg_s) + ", axis " +
                              std::string{to_string(r.options.reference_pointing)}
                        : ""});
    rows.push_back({"5", w.L("角位置测量重复性 R", "angular position repeatability R"),
                    r.r ? fixed(r.r->r.arcsec(), d) + "″" : w.L("未测", kNotMeasured),
                    r.r ? "max Rᵢ over " + std::to_string(r.r->points.size()) + " points" +
                              fmt("; pooled %.2g″", r.r->pooled.arcsec()) +
                              fmt(" (ν = %.0f)", static_cast<double>(r.r->pooled_dof))
                        : ""});
    rows.push_back({"6", w.L("速率一致性 Cv", "rate consistency Cv"),
                    r.cv ? consistency_text(*r.cv) : w.L("未测", kNotMeasured),
                    r.cv ? "worst at " + condition_label(r.cv->result.worst_condition) + ", " +
                               fmt("%g°", r.cv->result.worst_point.deg())
                         : ""});
    rows.push_back({"7", w.L("指向一致性 Cg", "pointing consistency Cg"),
                    r.cg ? consistency_text(*r.cg) : w.L("未测", kNotMeasured),
                    r.cg ? "worst at " + r.cg->result.worst_condition + ", " +
                               fmt("%g°", r.cg->result.worst_point.deg())
                         : ""});
    w.table({18.0, 170.0, 120.0, kContentW - 308.0},
            {"#", w.L("校准项目", "item"), w.L("校准结果", "result"), w.L("说明", "remarks")}, rows,
            9.5);

    w.y() += 4.0;
    // Appendix B's footer, with the coverage probability 17025 7.8.4.1 a) and JJF 1059.1 ask
    // beside k: k = 2 is taken for about 95 %.
    const std::string coverage =
        w.L("包含概率约为 95 %", "coverage probability approximately 95 %");
    if (r.uncertainty) {
        w.paragraph(w.L("角位置测量偏差的测量不确定度：",
                        "Measurement uncertainty of the angular position deviation: ") +
                        u_statement(*r.uncertainty) + ", " + coverage,
                    10.0, true);
    } else {
        w.paragraph(w.L("角位置测量偏差的测量不确定度：未评定（需 7.5 的重复测量）",
                        "Measurement uncertainty of the angular position deviation: not evaluated "
                        "(needs the 7.5 repeats)"),
                    10.0, true);
    }
    if (!r.conformity.empty()) {
        w.y() += 4.0;
        w.paragraph(w.L("符合性声明", "Statement of conformity") +
                        " (the probabilities take the measurand's PDF as N(y, u_c²)):",
                    9.0, true);
        for (const auto& c : r.conformity) {
            w.paragraph(conformity_text(c), 8.5);
        }
    }

    w.heading(w.L("偏离", "Deviations from the method"));
    const auto devs = deviations(w, in);
    if (devs.empty()) {
        w.paragraph(
            w.L("无：校准按第 7 章和附录 A 进行，无偏离。",
                "none: the calibration followed clause 7 and Appendix A without deviation."),
            9.0);
    }
    for (const auto& line : devs) {
        w.paragraph("• " + line, 9.0);
    }

    w.heading(w.L("校准", "Calibration"));
    w.fields({{w.L("校准地点", "Place"), or_unknown(id.place)},
              {w.L("测量站", "Station"), or_unknown(id.station_name)},
              {w.L("校准员", "Operator"), or_unknown(id.operator_name)},
              {w.L("速率", "Rates used"), rates_text(in)},
              {w.L("指向", "Pointings used"),
               in.pointings.empty() ? std::string{"not recorded"} : join(in.pointings, ", ")},
              {w.L("会话", "Session"), or_unknown(id.session_id)},
              {w.L("程序", "Procedure"),
               or_unknown(id.procedure) + " (" + or_unknown(id.procedure_hash) + ")"},
              {w.L("原始数据", "Raw data"),
               (r.source.empty() ? std::string{"—"} : r.source) + ", " + std::to_string(r.rows) +
                   (w.english() ? " readings, sha256:" : " 个读数，sha256:") +
                   or_unknown(id.raw_sha256)},
              {w.L("软件", "Software"), or_unknown(id.software)}},
             kKeyWidth);

    w.heading(w.L("校准环境条件", "Conditions during the calibration"));
    w.fields({{w.L("温度", "Temperature"),
               range_text(in.conditions.temperature_min_c, in.conditions.temperature_max_c, "°C")},
              {w.L("相对湿度", "Relative humidity"),
               range_text(in.conditions.humidity_min_pct, in.conditions.humidity_max_pct, "%")}},
             kKeyWidth);

    w.heading(w.L("所用测量标准", "Standards used"));
    if (in.standards.empty()) {
        w.paragraph(w.L("未记录", "none recorded"), 9.5);
    } else {
        std::vector<std::vector<std::string>> standards;
        for (const auto& st : in.standards) {
            standards.push_back({st.name, join({st.manufacturer, st.model}, " "),
                                 or_unknown(st.serial),
                                 or_unknown(st.certificate) +
                                     (st.calibrated_by.empty() ? "" : ", " + st.calibrated_by),
                                 or_unknown(st.due)});
        }
        w.table({130.0, 90.0, 70.0, kContentW - 350.0, 60.0},
                {w.L("标准", "standard"), w.L("型号", "model"), w.L("编号", "serial"),
                 w.L("证书", "certificate, by"), w.L("有效期至", "due")},
                standards, 8.5);
    }
    w.paragraph(traceability_text(w, in), 8.5);

    w.heading(w.L("签发", "Authorisation"));
    if (in.status.issued) {
        w.fields({{w.L("签发人", "Signatory"),
                   in.status.signatory.name + (in.status.signatory.function.empty()
                                                   ? ""
                                                   : ", " + in.status.signatory.function)},
                  {w.L("签发日期", "Date of issue"), in.status.issue_date}},
                 kKeyWidth);
    } else {
        w.paragraph(w.L("尚未签发（草稿）。", "Not issued (draft)."), 9.0);
    }
    w.y() += 4.0;
    w.paragraph(
        w.L("校准结果仅对被校仪器在所述时间和条件下有效。建议复校时间间隔不超过 12 个月（第 9 "
            "章）。",
            "The results relate only to the instrument calibrated, at the time and under the "
            "conditions stated. Recommended recalibration interval: at most 12 months (clause 9)."),
        8.0);
}

// ---------------------------------------------------------------- page 2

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
        w.table({62.0, kContentW - 62.0 - 36.0 - 72.0 - 62.0, 36.0, 72.0, 62.0},
                {w.L("分量", "component"), w.L("来源", "source"), w.L("类别", "type"),
                 w.L("分布", "distribution"), "u(xᵢ)"},
                rows);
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

    w.heading(w.L("B 类评定的输入", "Type B inputs"));
    std::vector<std::vector<std::string>> inputs;
    for (const auto& p : r.station.provenance()) {
        inputs.push_back({p.key, fmt("%g", p.value),
                          p.from_station ? "station config" : "Appendix A's own figure"});
    }
    w.table({170.0, 80.0, kContentW - 250.0}, {"input", "value", "from"}, inputs);
    if (!r.station.source.empty()) {
        w.paragraph("station file: " + r.station.source, 8.0);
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
        for (const auto& f : r.flags) {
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

    if (!r.records.empty()) {
        std::string heading = "Records: Earth-rate compensation (clause 7), rotation-time bounds";
        if (std::any_of(r.records.begin(), r.records.end(), [](const analysis::Flag& f) {
                return f.code == "readings_not_analysed";
            })) {
            heading += ", readings not analysed";
        }
        w.heading(w.L("记录", heading));
        for (const auto& f : r.records) {
            w.paragraph(f.message, 9.0);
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

// ---------------------------------------------------------------- output

// cairo's stream sink: the PDF's bytes, in memory.
cairo_status_t append_to(void* closure, const unsigned char* data, unsigned int length) {
    auto* bytes = static_cast<std::vector<std::uint8_t>*>(closure);
    bytes->insert(bytes->end(), data, data + length);
    return CAIRO_STATUS_SUCCESS;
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

// cairo keeps every font face it has used, and with them FreeType's faces over the font files:
// Noto Sans CJK's two weights are 2 × 19 MB collections, whose pages, once the PDF's subset is
// taken from them, stay in the daemon's resident memory for good (54 MB measured after one
// certificate, against 18 MB in English). So each drawing holds this lock, the process's only
// use of cairo, and lets cairo's caches go when it is done: a certificate costs a few
// milliseconds of font loading more, and the daemon returns to its idle size.
class DrawingLock {
  public:
    DrawingLock() : lock_(mutex()) {}
    ~DrawingLock() { cairo_debug_reset_static_data(); }
    DrawingLock(const DrawingLock&) = delete;
    DrawingLock& operator=(const DrawingLock&) = delete;

  private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    std::lock_guard<std::mutex> lock_;
};

}  // namespace

int certificate_page_count(const CertificateInput& in) {
    if (in.result == nullptr) {
        return 0;
    }
    const DrawingLock drawing;
    return measure_pages(in);
}

Result<std::vector<std::uint8_t>> render_certificate_pdf(const CertificateInput& in) {
    if (in.result == nullptr) {
        return make_error(Errc::invalid_state, "certificate without analysis results");
    }
    std::vector<std::uint8_t> bytes;
    std::optional<DrawingLock> drawing(std::in_place);
    cairo_surface_t* surface =
        cairo_pdf_surface_create_for_stream(append_to, &bytes, kPageW, kPageH);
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
    drawing.reset();  // every cairo object is gone: its caches may go
    if (status != CAIRO_STATUS_SUCCESS) {
        return make_error(Errc::io, std::string{"cannot draw the certificate: "} +
                                        cairo_status_to_string(status));
    }
    return bytes;
}

Result<void> write_certificate_pdf(const CertificateInput& in, const std::filesystem::path& file) {
    auto pdf = render_certificate_pdf(in);
    if (!pdf) {
        return pdf.error();
    }
    const auto& bytes = pdf.value();
    return write_file_atomically(
        file, std::string_view{reinterpret_cast<const char*>(bytes.data()), bytes.size()});
}

}  // namespace gyrocal::report
