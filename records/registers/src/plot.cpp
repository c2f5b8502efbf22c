// An instrument's K and E over time (`gyrocal records instrument SERIAL --plot FILE`), drawn
// with cairo to a PDF or SVG surface as procedures/report draws the certificate's plots.
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include "gyrocal/records/render.hpp"

namespace gyrocal::records {

namespace {

constexpr double kWidth = 595.0;  // A4 portrait, points
constexpr double kHeight = 842.0;

// Days since 1970-01-01 of "YYYY-MM-DD", or nothing.
std::optional<double> day_of(const std::string& date) {
    int y = 0;
    unsigned m = 0;
    unsigned d = 0;
    if (std::sscanf(date.c_str(), "%d-%u-%u", &y, &m, &d) != 3) {
        return std::nullopt;
    }
    const std::chrono::year_month_day ymd{std::chrono::year{y}, std::chrono::month{m},
                                          std::chrono::day{d}};
    if (!ymd.ok()) {
        return std::nullopt;
    }
    return static_cast<double>(std::chrono::sys_days{ymd}.time_since_epoch().count());
}

struct Point {
    double day;
    double value;
    double expanded;
};

void text(cairo_t* cr, double x, double y, const std::string& s) {
    cairo_move_to(cr, x, y);
    cairo_show_text(cr, s.c_str());
}

std::string label(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", v);
    return buffer;
}

// One panel: the points with their U as bars, in the box (left, top, w, h).
void panel(cairo_t* cr, const std::string& title, const std::vector<Point>& points,
           const std::vector<std::string>& dates, double left, double top, double w, double h) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 11);
    text(cr, left, top - 8, title);
    cairo_set_line_width(cr, 0.6);
    cairo_rectangle(cr, left, top, w, h);
    cairo_stroke(cr);
    if (points.empty()) {
        cairo_set_font_size(cr, 9);
        text(cr, left + 8, top + h / 2, "no values");
        return;
    }
    double x0 = points.front().day;
    double x1 = points.back().day;
    double y0 = points.front().value - points.front().expanded;
    double y1 = points.front().value + points.front().expanded;
    for (const Point& p : points) {
        y0 = std::min(y0, p.value - p.expanded);
        y1 = std::max(y1, p.value + p.expanded);
    }
    if (x1 - x0 < 1.0) {
        x0 -= 1.0;
        x1 += 1.0;
    }
    if (y1 - y0 <= 0.0) {
        const double pad = std::max(std::abs(y0) * 1e-6, 1e-9);
        y0 -= pad;
        y1 += pad;
    }
    const double margin = 0.08;
    const auto px = [&](double d) {
        return left + w * (margin + (1 - 2 * margin) * (d - x0) / (x1 - x0));
    };
    const auto py = [&](double v) {
        return top + h * (1 - margin - (1 - 2 * margin) * (v - y0) / (y1 - y0));
    };
    cairo_set_font_size(cr, 8);
    text(cr, left - 2, top + h + 12, dates.front());
    text(cr, left + w - 50, top + h + 12, dates.back());
    text(cr, left + 4, py(y1) - 2, label(y1));
    text(cr, left + 4, py(y0) + 9, label(y0));
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.6);
    cairo_set_line_width(cr, 0.8);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Point& p = points[i];
        cairo_move_to(cr, px(p.day), py(p.value - p.expanded));
        cairo_line_to(cr, px(p.day), py(p.value + p.expanded));
        cairo_stroke(cr);
        cairo_arc(cr, px(p.day), py(p.value), 2.2, 0, 2 * M_PI);
        cairo_fill(cr);
        if (i > 0) {
            cairo_move_to(cr, px(points[i - 1].day), py(points[i - 1].value));
            cairo_line_to(cr, px(p.day), py(p.value));
            cairo_stroke(cr);
        }
    }
}

}  // namespace

bool plot_history(const std::string& serial, const std::vector<Calibration>& rows,
                  const std::filesystem::path& file, std::string& error) {
    const std::string ext = file.extension().string();
    cairo_surface_t* surface = nullptr;
    if (ext == ".pdf") {
        surface = cairo_pdf_surface_create(file.c_str(), kWidth, kHeight);
    } else if (ext == ".svg") {
        surface = cairo_svg_surface_create(file.c_str(), kWidth, kHeight);
    } else {
        error = file.string() + ": the plot is a .pdf or an .svg file";
        return false;
    }
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
        error = file.string() + ": " + cairo_status_to_string(cairo_surface_status(surface));
        cairo_surface_destroy(surface);
        return false;
    }
    std::vector<Point> k;
    std::vector<Point> e;
    std::vector<std::string> dates;
    for (const Calibration& c : rows) {
        const auto day = day_of(c.date);
        if (!day) {
            continue;
        }
        if (c.k.value) {
            k.push_back({*day, *c.k.value, c.k.expanded.value_or(0.0)});
        }
        if (c.e.value) {
            e.push_back({*day, *c.e.value, c.e.expanded.value_or(0.0)});
        }
        dates.push_back(c.date);
    }
    cairo_t* cr = cairo_create(surface);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 14);
    text(cr, 50, 50, "Instrument " + serial + ": " + std::to_string(rows.size()) + " calibrations");
    panel(cr, "K (counts/°), with U", k, dates, 50, 90, 495, 300);
    panel(cr, "E (″), with U", e, dates, 50, 460, 495, 300);
    cairo_show_page(cr);
    cairo_destroy(cr);
    cairo_surface_finish(surface);
    const cairo_status_t status = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (status != CAIRO_STATUS_SUCCESS) {
        error = file.string() + ": " + cairo_status_to_string(status);
        return false;
    }
    return true;
}

}  // namespace gyrocal::records
