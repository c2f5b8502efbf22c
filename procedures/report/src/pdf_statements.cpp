// The statements of the certificate's first pages that an assessor reads first (issue 23.5):
// the deviations from the method apart from the notes the method itself causes, the table of
// the twelve Eᵢ with their Rᵢ, and each standard's traceability.

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "format.hpp"
#include "gyrocal/report/flag_text.hpp"
#include "gyrocal/results/result_set.hpp"
#include "pdf_pages.hpp"
#include "statements.hpp"

namespace gyrocal::report::pdf {

namespace {

using detail::fmt;

std::string rates_list(const std::set<double>& rates) {
    std::string out;
    for (const double v : rates) {
        out += (out.empty() ? "" : ", ") + fmt("%g", v);
    }
    return out + " °/s";
}

// "× 3 (readings 142, 150, 166)": how often, and the readings where the runner named them.
std::string count_text(const Writer& w, const std::vector<const analysis::Flag*>& flags) {
    std::string readings;
    for (const auto* f : flags) {
        if (const auto p = plain_flag(*f); p.reading) {
            readings += (readings.empty() ? "" : ", ") + std::to_string(*p.reading);
        }
    }
    std::string out = " × " + std::to_string(flags.size());
    if (!readings.empty()) {
        out += " (" + w.L("读数", "readings") + " " + readings + ")";
    }
    return out;
}

}  // namespace

void deviations_and_notes(Writer& w, const CertificateInput& in) {
    const analysis::AnalysisResult& r = *in.result;
    const double limit = r.station.max_read_delay_s;
    std::vector<std::string> deviations;
    for (const auto& o : in.overrides) {
        deviations.push_back(w.L("规则被覆盖：", "Override: ") + o.what +
                             (w.english() ? "; reason: " : "；原因：") + o.reason +
                             (o.by.empty() ? "" : " (" + o.by + ")"));
    }
    // Deviations by kind, in the order first raised; the notes gathered apart.
    std::vector<std::pair<std::string, std::vector<const analysis::Flag*>>> by_code;
    std::set<double> late_rates;
    std::size_t late = 0;
    double latest_s = 0.0;
    std::vector<const analysis::Flag*> bound_notes;
    for (const auto& f : r.flags) {
        if (flag_kind(f, in.raw, limit) == FlagKind::method_note) {
            if (f.code == "read_delay") {
                // flag_kind found the reading and its rate.
                if (const analysis::RawReading* reading = flag_reading(f, in.raw);
                    reading != nullptr && reading->rate_deg_s) {
                    late_rates.insert(*reading->rate_deg_s);
                    latest_s = std::max(latest_s, reading->t_s.value_or(0.0));
                    ++late;
                }
            } else {
                bound_notes.push_back(&f);
            }
            continue;
        }
        auto it = std::find_if(by_code.begin(), by_code.end(),
                               [&](const auto& c) { return c.first == f.code; });
        if (it == by_code.end()) {
            by_code.push_back({f.code, {&f}});
        } else {
            it->second.push_back(&f);
        }
    }
    for (const auto& [code, flags] : by_code) {
        const PlainFlag p = plain_flag(*flags.front());
        deviations.push_back(w.L(p.title_zh.c_str(), p.title_en) + count_text(w, flags));
    }

    w.heading(w.L("偏离", "Deviations from the method"));
    if (deviations.empty()) {
        w.paragraph(
            w.L("无：校准按第 7 章和附录 A 进行，无偏离。",
                "none: the calibration followed clause 7 and Appendix A without deviation."),
            9.0);
    }
    for (const auto& line : deviations) {
        w.paragraph("• " + line, 9.0);
    }
    if (!by_code.empty()) {
        w.paragraph(w.L("各项标记逐项见“偏离与标记”。",
                        "Each flag is listed under \"Deviations and flags\"."),
                    8.0);
    }

    if (late == 0 && bound_notes.empty()) {
        return;
    }
    w.heading(w.L("方法本身引起的说明", "Notes the method itself causes"));
    if (late > 0) {
        const std::string rates = rates_list(late_rates);
        const std::string n = std::to_string(late);
        const std::string bound = fmt("%g", limit);
        w.paragraph(
            "• " +
                w.L(("在 " + rates +
                     "（7.6 规定的速率）下，转台转到较远的校准点所需时间超过附录 A "
                     "假定的 " +
                     bound + " s 读数时限，因此有 " + n + " 个读数晚于该时限（最晚在运行开始后 " +
                     fmt("%.0f", latest_s) +
                     " s）。这是方法本身的结果，不是故障；角位置测量偏差 E "
                     "及其不确定度（附录 A）取自 60 °/s 的读数。")
                        .c_str(),
                    "At " + rates + " (rates 7.6 prescribes) the table takes longer than the " +
                        bound +
                        " s within which Appendix A assumes a reading is taken to reach "
                        "the farther calibration points, so " +
                        n + " readings came later than that (the latest " + fmt("%.0f", latest_s) +
                        " s after the start of its run). This follows from the method, not from "
                        "a fault; the angular position deviation E and its uncertainty "
                        "(Appendix A) come from the readings at 60 °/s."),
            9.0);
    }
    for (const auto* f : bound_notes) {
        std::string detail = plain_flag(*f).detail;
        // "at 250, 300 deg/s the table's …": the rates, in the certificate's unit.
        const auto end = detail.find(" deg/s");
        const std::string rates = detail.compare(0, 3, "at ") == 0 && end != std::string::npos
                                      ? detail.substr(3, end - 3) + " °/s"
                                      : std::string{};
        w.paragraph(
            "• " + w.L(("在 " + rates +
                        "下，转台的加速度不足以满足 7.4 的转动时间限 2 s + θ/v（7.4 "
                        "仅对 60 °/s 给出该限值）；这些速率采用程序声明的限值（见“记录”）。")
                           .c_str(),
                       "At " + rates +
                           " the table's acceleration cannot meet 7.4's rotation-time "
                           "bound 2 s + θ/v (which 7.4 states for 60 °/s); the bound the "
                           "procedure declares for those rates applies (see \"Records\")."),
            9.0);
    }
}

void points_table(Writer& w, const CertificateInput& in, int decimals) {
    // The result value's point table (issue 23.5): Eᵢ of the first repeat, Rᵢ over the repeats.
    const results::ResultSet& set = in.result->results;
    if (set.points.empty()) {
        return;
    }
    std::vector<std::string> header{w.L("校准点", "point") + " / °"};
    std::vector<std::string> e_row{"Eᵢ / ″"};
    std::vector<std::string> r_row{"Rᵢ / ″"};
    bool any_r = false;
    for (const auto& p : set.points) {
        header.push_back(fmt("%g", p.nominal_deg));
        e_row.push_back(results::fixed_text(p.e_arcsec, decimals));
        r_row.push_back(p.r_arcsec ? results::fixed_text(*p.r_arcsec, decimals) : "—");
        any_r = any_r || p.r_arcsec.has_value();
    }
    w.y() += 4.0;
    w.paragraph(w.L("各校准点的角位置测量偏差 Eᵢ 与重复性 Rᵢ",
                    "Angular position deviation Eᵢ and repeatability Rᵢ at each point"),
                9.0, true);
    // The first column holds the labels; the points share the rest of the width.
    const double first = 62.0;
    const double each = (kContentW - first) / static_cast<double>(header.size() - 1);
    std::vector<double> widths{first};
    widths.resize(header.size(), each);
    std::vector<std::vector<std::string>> rows{e_row};
    if (any_r) {
        rows.push_back(r_row);
    }
    w.table(widths, header, rows, 8.0);
}

void traceability(Writer& w, const CertificateInput& in) {
    for (const auto& st : in.standards) {
        const auto chain = detail::standard_traceability(st, in.laboratory);
        w.paragraph("• " + st.name + (st.serial.empty() ? "" : " " + st.serial) + ": " +
                        w.L(chain.zh.c_str(), chain.en),
                    8.5);
    }
    if (!in.laboratory.traceability.empty()) {
        w.paragraph(in.laboratory.traceability, 8.5);
    }
}

}  // namespace gyrocal::report::pdf
