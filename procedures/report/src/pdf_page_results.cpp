#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "format.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "gyrocal/report/flag_text.hpp"
#include "gyrocal/results/result_set.hpp"
#include "pdf_pages.hpp"
#include "statements.hpp"

namespace gyrocal::report::pdf {

namespace {

using detail::condition_text;
using detail::conformity_text;
using detail::fmt;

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

// How an item was formed, beside its statement: the readings, the least squares, the worst
// condition. Context only: the value and U are the result value's.
std::string remarks(const analysis::AnalysisResult& r, results::ItemId id) {
    if (id == results::ItemId::K && r.k) {
        std::string note = r.k->result.lsq
                               ? fmt("least squares %.7g counts/°", r.k->result.lsq->slope)
                               : std::string{};
        note += r.k->result.earth_rate_corrected
                    ? (r.k->earth_rate_deg_h
                           ? fmt("; Earth rate %.4g °/h corrected", *r.k->earth_rate_deg_h)
                           : std::string{"; Earth rate corrected"})
                    : std::string{"; Earth rate not corrected"};
        return note;
    }
    if (id == results::ItemId::Kl && r.k) {
        return std::to_string(r.k->runs) + " runs";
    }
    if (id == results::ItemId::Bs && r.bs) {
        return std::to_string(r.bs->readings) + " readings over " + fmt("%.3g", r.bs->span_h) +
               " h";
    }
    if (id == results::ItemId::E && r.e) {
        return "repeat " + std::to_string(r.e->repeat) + " at " +
               condition_text(r.options.reference_rate_deg_s) + ", axis " +
               std::string{to_string(r.options.reference_pointing)};
    }
    if (id == results::ItemId::R && r.r) {
        return "max Rᵢ over " + std::to_string(r.r->points.size()) + " points, " +
               std::to_string(r.r->min_repeats) + " or more repeats";
    }
    if (id == results::ItemId::Cv && r.cv) {
        return "largest at " + condition_label(r.cv->result.worst_condition) + ", " +
               fmt("%g°", r.cv->result.worst_point.deg());
    }
    if (id == results::ItemId::Cg && r.cg) {
        return "largest at " + r.cg->result.worst_condition + ", " +
               fmt("%g°", r.cg->result.worst_point.deg());
    }
    return {};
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
    // Issue 30 item 2, on page 1: the key whose signatures make an alteration of the record
    // evident; gyrocal verify --public-key checks the journal against it.
    if (!id.station_key_fingerprint.empty()) {
        w.fields({{w.L("记录签名", "Record"),
                   w.L("记录以测量站密钥签名", "Record signed with station key") + " " +
                       grouped_key_fingerprint(id.station_key_fingerprint)}},
                 kKeyWidth);
    }

    w.heading(w.L("校准结果（附录 B）", "Calibration results (Appendix B)"));
    // Every item from the result value (issue 23.1/23.2): its catalogue names and the one
    // statement every output prints; the remarks say how it was formed.
    const results::ResultSet& set = r.results;
    const int d = set.point_decimals;
    std::vector<std::vector<std::string>> rows;
    int n = 0;
    for (const auto& item : set.items) {
        const auto& row = item.definition;
        const std::string sym{row.id.symbol()};
        std::string remark = item.value ? remarks(r, item.id()) : std::string{};
        if (item.below_u) {
            const std::string below =
                w.L(results::below_u_remark(item, results::Language::zh).c_str(),
                    results::below_u_remark(item, results::Language::en));
            remark = remark.empty() ? below : below + "; " + remark;
        }
        if (row.supplementary) {
            remark = w.L("补充项目（规范之外）", "supplementary item (outside the specification)") +
                     (remark.empty() ? "" : "; " + remark);
        }
        // The statement leads its cell, whole on the cell's first line (the column holds some
        // 60 characters); the remarks follow it.
        const std::string statement =
            results::statement(item, w.english() ? results::Language::en : results::Language::zh);
        rows.push_back({std::to_string(++n),
                        w.L((std::string{row.name_zh} + " " + sym).c_str(),
                            std::string{row.name_en} + " " + sym),
                        remark.empty() ? statement : statement + "; " + remark});
    }
    w.table({18.0, 170.0, kContentW - 188.0},
            {"#", w.L("校准项目", "item"), w.L("校准结果（说明）", "result (remarks)")}, rows, 9.5);
    points_table(w, in, d);

    w.y() += 4.0;
    // Appendix B's footer in the words of E's statement (issue 23.2): "U = 0.30″, k = 2" with
    // the coverage probability 17025 7.8.4.1 a) asks for (JJF 1059.1 takes k = 2 for about
    // 95 %); a U that is the Monte Carlo's interval has its probability and no k.
    const results::ItemResult* e_item = set.find(results::ItemId::E);
    if (e_item != nullptr && e_item->uncertainty) {
        const bool mc = e_item->uncertainty->source == results::UncertaintySource::monte_carlo;
        const std::string u = results::uncertainty_text(
            *e_item, w.english() ? results::Language::en : results::Language::zh);
        w.paragraph(
            w.L("角位置测量偏差的测量不确定度：",
                "Measurement uncertainty of the angular position deviation: ") +
                u +
                (mc || e_item->uncertainty->probability
                     ? std::string{}
                     : ", " + w.L("包含概率约为 95 %", "coverage probability approximately 95 %")),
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

    deviations_and_notes(w, in);

    w.heading(w.L("校准", "Calibration"));
    w.fields(
        {{w.L("校准地点", "Place"), or_unknown(id.place)},
         {w.L("测量站", "Station"), or_unknown(id.station_name)},
         {w.L("校准员", "Operator"), or_unknown(id.operator_name)},
         {w.L("速率", "Rates used"), rates_text(in)},
         {w.L("指向", "Pointings used"),
          in.pointings.empty() ? std::string{"not recorded"} : join(in.pointings, ", ")},
         {w.L("会话", "Session"), or_unknown(id.session_id)},
         {w.L("程序", "Procedure"),
          or_unknown(id.procedure) + " (" + or_unknown(id.procedure_hash) + ")"},
         {w.L("原始数据", "Raw data"),
          (r.source.empty() ? std::string{"—"} : without_paths(r.source)) + ", " +
              std::to_string(r.rows) + (w.english() ? " readings, sha256:" : " 个读数，sha256:") +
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
    w.paragraph(w.L("溯源性（各测量标准）", "Traceability, standard by standard"), 8.5, true);
    traceability(w, in);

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
    w.paragraph(w.L("校准结果仅对被校仪器在所述时间和条件下有效。",
                    "The results relate only to the instrument calibrated, at the time and under "
                    "the conditions stated."),
                8.0);
    // 17025 7.8.4.3: an interval only where it was agreed with the customer.
    if (const auto recal = detail::recalibration_text(in)) {
        w.paragraph(w.L(recal->zh.c_str(), recal->en), 8.0);
    }
}

}  // namespace gyrocal::report::pdf
