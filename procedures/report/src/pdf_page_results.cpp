#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "format.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "gyrocal/report/flag_text.hpp"
#include "pdf_pages.hpp"
#include "statements.hpp"

namespace gyrocal::report::pdf {

namespace {

using detail::condition_text;
using detail::conformity_text;
using detail::consistency_text;
using detail::decimals_for;
using detail::fixed;
using detail::fmt;
using detail::kNotMeasured;
using detail::u_statement;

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

}  // namespace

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

}  // namespace gyrocal::report::pdf
