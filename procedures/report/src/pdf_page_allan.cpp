// Issue 27: the supplementary page of the Allan deviation (pdf_page_allan.hpp).

#include "pdf_page_allan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/metrology/allan.hpp"

namespace gyrocal::report::pdf {

namespace {

using metrology::AllanAnalysis;
using metrology::NoiseCoefficient;

struct Term {
    const char* zh;
    const char* en;
    const char* unit;
    double slope;    // of log σ against log τ
    double to_line;  // C = value · to_line, σ(τ) = C·τ_h^slope (IEEE 952 C.1)
    const std::optional<NoiseCoefficient>* c;
};

std::array<Term, 5> terms(const AllanAnalysis& a) {
    const double floor = std::sqrt(2.0 * std::numbers::ln2 / std::numbers::pi);
    return {{
        {"量化噪声 Q", "quantization Q", "″", -1.0, std::sqrt(3.0) / 3600.0,
         &a.noise.quantization_arcsec},
        {"角度随机游走 N", "angle random walk N", "°/√h", -0.5, 1.0, &a.noise.arw_deg_sqrt_h},
        {"零偏不稳定性 B", "bias instability B", "°/h", 0.0, floor,
         &a.noise.bias_instability_deg_h},
        {"速率随机游走 K", "rate random walk K", "°/h/√h", 0.5, 1.0 / std::sqrt(3.0),
         &a.noise.rrw_deg_h_sqrt_h},
        {"速率斜坡 R", "rate ramp R", "°/h²", 1.0, 1.0 / std::sqrt(2.0), &a.noise.rate_ramp_deg_h2},
    }};
}

// Three significant digits, fixed-point (the certificate never writes e-notation): 8192,
// 0.0500, 0.0000658.
std::string number(double v) {
    if (v == 0.0 || !std::isfinite(v)) {
        return v == 0.0 ? "0" : "-";
    }
    const int magnitude = static_cast<int>(std::floor(std::log10(std::abs(v))));
    const int decimals = std::clamp(2 - magnitude, 0, 12);
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// A decade's label: 0.001 … 100000 written out, beyond that 1e-4, 1e6.
std::string decade_text(int k) {
    if (k >= -3 && k <= 5) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.*f", std::max(0, -k), std::pow(10.0, k));
        return buf;
    }
    return "1e" + std::to_string(k);
}

constexpr std::array<std::array<double, 3>, 5> kLineColours = {{{0.55, 0.25, 0.65},
                                                                {0.80, 0.20, 0.10},
                                                                {0.10, 0.55, 0.20},
                                                                {0.90, 0.55, 0.00},
                                                                {0.00, 0.60, 0.65}}};

void draw_loglog(Writer& w, const AllanAnalysis& a, double top, double height) {
    cairo_t* cr = w.cr();
    const double left = kMargin + 52.0;
    const double right = kMargin + kContentW - 96.0;
    const double ptop = top;
    const double pbottom = top + height - 30.0;

    double tlo = std::numeric_limits<double>::infinity(), thi = 0.0;
    double slo = std::numeric_limits<double>::infinity(), shi = 0.0;
    for (const auto& p : a.points) {
        if (p.adev_deg_h <= 0.0) {
            continue;  // a log axis has no zero
        }
        tlo = std::min(tlo, p.tau_s);
        thi = std::max(thi, p.tau_s);
        slo = std::min(slo, p.ci68_low_deg_h);
        shi = std::max(shi, p.ci68_high_deg_h);
    }
    if (!(thi > 0.0) || !(shi > 0.0)) {
        w.y() = top;
        w.paragraph(w.L("记录无噪声：σ(τ) 处处为零，无对数图。",
                        "The record has no noise: σ(τ) is zero at every τ, no log-log plot."),
                    9.0);
        return;
    }
    const int xk0 = static_cast<int>(std::floor(std::log10(tlo)));
    const int xk1 = std::max(xk0 + 1, static_cast<int>(std::ceil(std::log10(thi))));
    const int yk0 = static_cast<int>(std::floor(std::log10(slo)));
    const int yk1 = std::max(yk0 + 1, static_cast<int>(std::ceil(std::log10(shi))));
    const auto px = [&](double t) {
        return left + (std::log10(t) - xk0) / (xk1 - xk0) * (right - left);
    };
    const auto py = [&](double s) {
        return pbottom - (std::log10(s) - yk0) / (yk1 - yk0) * (pbottom - ptop);
    };

    // Decade grid, with the 2…9 of each decade fainter.
    w.font(7.5);
    cairo_set_line_width(cr, 0.3);
    for (int k = xk0; k <= xk1; ++k) {
        for (int j = 1; j <= (k < xk1 ? 9 : 1); ++j) {
            const double x = px(j * std::pow(10.0, k));
            const double grey = j == 1 ? 0.75 : 0.9;
            cairo_set_source_rgb(cr, grey, grey, grey);
            cairo_move_to(cr, x, ptop);
            cairo_line_to(cr, x, pbottom);
            cairo_stroke(cr);
        }
        cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
        w.text_centred(px(std::pow(10.0, k)), pbottom + 11.0, decade_text(k));
    }
    for (int k = yk0; k <= yk1; ++k) {
        for (int j = 1; j <= (k < yk1 ? 9 : 1); ++j) {
            const double y = py(j * std::pow(10.0, k));
            const double grey = j == 1 ? 0.75 : 0.9;
            cairo_set_source_rgb(cr, grey, grey, grey);
            cairo_move_to(cr, left, y);
            cairo_line_to(cr, right, y);
            cairo_stroke(cr);
        }
        cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
        w.text_right(left - 5.0, py(std::pow(10.0, k)) + 2.6, decade_text(k));
    }
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    cairo_set_line_width(cr, 0.8);
    cairo_rectangle(cr, left, ptop, right - left, pbottom - ptop);
    cairo_stroke(cr);
    w.font(8.5);
    w.text_centred((left + right) / 2.0, pbottom + 24.0, "τ / s");
    const std::string ylabel = "σ(τ) / (°/h)";
    cairo_save(cr);
    cairo_move_to(cr, kMargin + 8.0, (ptop + pbottom) / 2.0 + w.width(ylabel) / 2.0);
    cairo_rotate(cr, -std::numbers::pi / 2.0);
    w.show(ylabel);
    cairo_restore(cr);

    // The fitted lines, inside the frame: solid over the stretch each was fitted on, dashed
    // one decade beyond it each way.
    cairo_save(cr);
    cairo_rectangle(cr, left, ptop, right - left, pbottom - ptop);
    cairo_clip(cr);
    const auto ts = terms(a);
    int legend_row = 0;
    for (std::size_t i = 0; i < ts.size(); ++i) {
        const auto& c = *ts[i].c;
        if (!c) {
            continue;
        }
        const double line_c = c->value * ts[i].to_line;
        const auto sigma = [&](double tau_s) {
            return line_c * std::pow(tau_s / 3600.0, ts[i].slope);
        };
        cairo_set_source_rgb(cr, kLineColours[i][0], kLineColours[i][1], kLineColours[i][2]);
        cairo_set_line_width(cr, 1.2);
        cairo_move_to(cr, px(c->tau_first_s), py(sigma(c->tau_first_s)));
        cairo_line_to(cr, px(c->tau_last_s), py(sigma(c->tau_last_s)));
        cairo_stroke(cr);
        const double dash[] = {3.0, 2.0};
        cairo_set_dash(cr, dash, 2, 0.0);
        cairo_set_line_width(cr, 0.7);
        cairo_move_to(cr, px(c->tau_first_s / 10.0), py(sigma(c->tau_first_s / 10.0)));
        cairo_line_to(cr, px(c->tau_first_s), py(sigma(c->tau_first_s)));
        cairo_move_to(cr, px(c->tau_last_s), py(sigma(c->tau_last_s)));
        cairo_line_to(cr, px(c->tau_last_s * 10.0), py(sigma(c->tau_last_s * 10.0)));
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0.0);
        ++legend_row;
    }
    cairo_restore(cr);

    // σ(τ) with its 68 % interval bars.
    cairo_set_source_rgb(cr, 0.00, 0.27, 0.60);
    cairo_set_line_width(cr, 0.8);
    for (const auto& p : a.points) {
        if (p.adev_deg_h <= 0.0) {
            continue;
        }
        const double x = px(p.tau_s);
        cairo_move_to(cr, x, py(p.ci68_low_deg_h));
        cairo_line_to(cr, x, py(p.ci68_high_deg_h));
        cairo_move_to(cr, x - 2.5, py(p.ci68_low_deg_h));
        cairo_line_to(cr, x + 2.5, py(p.ci68_low_deg_h));
        cairo_move_to(cr, x - 2.5, py(p.ci68_high_deg_h));
        cairo_line_to(cr, x + 2.5, py(p.ci68_high_deg_h));
    }
    cairo_stroke(cr);
    for (const auto& p : a.points) {
        if (p.adev_deg_h > 0.0) {
            cairo_arc(cr, px(p.tau_s), py(p.adev_deg_h), 1.8, 0.0, 2.0 * std::numbers::pi);
            cairo_fill(cr);
        }
    }

    // Legend: σ(τ), then each fitted line.
    w.font(7.5);
    double ly = ptop + 8.0;
    cairo_arc(cr, right + 10.0, ly - 2.5, 2.0, 0.0, 2.0 * std::numbers::pi);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
    w.text(right + 17.0, ly, "σ(τ), 68 %");
    for (std::size_t i = 0; i < ts.size(); ++i) {
        if (!*ts[i].c) {
            continue;
        }
        ly += 11.0;
        cairo_set_source_rgb(cr, kLineColours[i][0], kLineColours[i][1], kLineColours[i][2]);
        cairo_set_line_width(cr, 1.2);
        cairo_move_to(cr, right + 5.0, ly - 2.5);
        cairo_line_to(cr, right + 15.0, ly - 2.5);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
        w.text(right + 17.0, ly,
               std::string{ts[i].en}.substr(std::string{ts[i].en}.rfind(' ') + 1) + " line");
    }
    cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
}

}  // namespace

void page_allan(Writer& w, const CertificateInput& in) {
    const AllanAnalysis& a = *in.result->allan;
    w.heading(w.L("补充项目：阿伦方差分析（规范之外）",
                  "Supplementary: Allan-deviation analysis (outside the specification)"));
    const std::string samples = std::to_string(a.samples);
    w.paragraph(
        w.L(("本页不属于校准规范的校准项目，仅供参考。静态记录的重叠阿伦方差（IEEE Std 952 "
             "附录 C，IEEE Std 647）：" +
             samples + " 个样本，τ₀ = " + number(a.tau0_s) +
             " s；误差棒为按各 τ 主导噪声的 Howe 等效自由度给出的 68 % 区间，直线为斜率法拟合。")
                .c_str(),
            "This page is not a calibration item of the specification; it is given for "
            "information. Overlapping Allan deviation of the static record (IEEE Std 952 "
            "Annex C, IEEE Std 647): " +
                samples + " samples, τ₀ = " + number(a.tau0_s) +
                " s; bars: the 68 % interval from Howe's EDF for the noise dominant at "
                "each τ; lines: the slope method's fits."),
        9.0);
    const double top = w.y() + 6.0;
    const double height = 330.0;
    draw_loglog(w, a, top, height);
    w.y() = top + height + 4.0;

    std::vector<std::vector<std::string>> rows;
    for (const auto& t : terms(a)) {
        const auto& c = *t.c;
        if (c) {
            rows.push_back({w.L(t.zh, t.en), number(c->value) + " " + t.unit,
                            number(c->u) + " " + t.unit,
                            number(c->tau_first_s) + " … " + number(c->tau_last_s) + " s"});
        } else {
            rows.push_back({w.L(t.zh, t.en), w.L("未分辨", "not resolved"), "", ""});
        }
    }
    w.table({150.0, 110.0, 100.0, kContentW - 360.0},
            {w.L("噪声项", "noise term"), w.L("值", "value"), w.L("标准不确定度", "u (fit)"),
             w.L("拟合区间", "fitted over τ")},
            rows);
}

}  // namespace gyrocal::report::pdf
