// The DCC's dcc:administrativeData: the software, the core data, the item, the laboratory,
// the responsible persons, the customer and the statements (dcc_xml.hpp).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dcc_writer.hpp"
#include "statements.hpp"

namespace gyrocal::report::dcc {

namespace {

// The laboratory file does not name a country yet; the specification is China's.
constexpr const char* kCountry = "CN";
constexpr const char* kDefaultTraceability =
    "The results are traceable to the SI through the reference standards listed under the "
    "measuring equipment, each calibrated by the body named there.";

std::string release_of(const std::string& software) {
    std::string s = trimmed(software);
    constexpr std::string_view prefix = "gyrocal ";
    if (s.starts_with(prefix)) {
        s = trimmed(std::string_view{s}.substr(prefix.size()));
    }
    return s.empty() ? std::string{kNotStated} : s;
}

}  // namespace

void software(Doc& d) {
    d.x.open("dcc:software");
    text(d, "dcc:name", "label", "gyrocal");
    d.x.leaf("dcc:release", "identity.software", release_of(d.in.identity.software));
    d.x.leaf("dcc:type", "type", "application");
    d.x.close();
}

namespace {

std::string unique_identifier(const CertificateInput& in) {
    if (in.status.issued) {
        std::string number = trimmed(in.status.number);
        if (number.empty()) {
            throw DccError("status.number", "an issued certificate needs its number");
        }
        return number;
    }
    return "draft-" + or_not_stated(in.identity.session_id);
}

void core_data(Doc& d) {
    const auto& in = d.in;
    const auto& id = in.identity;
    d.x.open("dcc:coreData");
    d.x.leaf("dcc:countryCodeISO3166_1", "country", kCountry);
    if (d.langs.zh) {
        d.x.leaf("dcc:usedLangCodeISO639_1", "language", "zh");
    }
    if (d.langs.en) {
        d.x.leaf("dcc:usedLangCodeISO639_1", "language", "en");
    }
    // zh-en: Chinese is the specification's language, English a translation.
    d.x.leaf("dcc:mandatoryLangCodeISO639_1", "language", d.langs.zh ? "zh" : "en");
    d.x.leaf("dcc:uniqueIdentifier", "status.number", unique_identifier(in));
    d.x.open("dcc:identifications");
    identification(d, "calibrationLaboratory", "identity.session_id", id.session_id,
                   "calibration session");
    identification(d, "manufacturer", "identity.instrument_serial", id.instrument_serial,
                   "serial number of the calibrated item");
    if (!trimmed(id.raw_sha256).empty()) {
        identification(d, "calibrationLaboratory", "identity.raw_sha256", id.raw_sha256,
                       "SHA-256 of the raw readings (raw.csv)");
    }
    // Issue 30 item 2: the station key whose signatures cover the record the results come from
    // (the journal's chain heads): an identification the laboratory issues for this document.
    if (!trimmed(id.station_key_fingerprint).empty()) {
        identification(d, "calibrationLaboratory", "identity.station_key_fingerprint",
                       grouped_key_fingerprint(id.station_key_fingerprint),
                       "Record signed with station key (SHA-256 of its Ed25519 public key)");
    }
    d.x.close();
    d.x.leaf("dcc:beginPerformanceDate", "identity.calibration_first",
             date("identity.calibration_first", id.calibration_first));
    d.x.leaf("dcc:endPerformanceDate", "identity.calibration_last",
             date("identity.calibration_last", id.calibration_last));
    d.x.leaf("dcc:performanceLocation", "location", "laboratory");
    if (in.status.issued && !in.status.issue_date.empty()) {
        d.x.leaf("dcc:issueDate", "status.issue_date",
                 date("status.issue_date", in.status.issue_date));
    }
    if (!trimmed(in.status.replaces).empty()) {
        const std::string& c = in.status.correction;
        if (c != "amendment" && c != "substitution") {
            throw DccError("status.correction",
                           "\"" + escaped("status.correction", c) +
                               "\": a certificate that replaces one is an amendment or a "
                               "substitution");
        }
        d.x.open("dcc:reportAmendedSubstituted");
        d.x.leaf("dcc:typeOfChange", "status.correction",
                 c == "amendment" ? "amended" : "substituted");
        d.x.leaf("dcc:replacedUniqueIdentifier", "status.replaces", trimmed(in.status.replaces));
        d.x.close();
    }
    d.x.close();
}

void items(Doc& d) {
    const auto& id = d.in.identity;
    d.x.open("dcc:items");
    d.x.open("dcc:item");
    label(d, "dcc:name", {"光学陀螺测角仪", "optical gyro goniometer"});
    if (!trimmed(id.instrument_manufacturer).empty()) {
        d.x.open("dcc:manufacturer");
        text(d, "dcc:name", "identity.instrument_manufacturer",
             trimmed(id.instrument_manufacturer));
        d.x.close();
    }
    if (!trimmed(id.instrument_model).empty()) {
        d.x.leaf("dcc:model", "identity.instrument_model", trimmed(id.instrument_model));
    }
    d.x.open("dcc:identifications");
    identification(d, "manufacturer", "identity.instrument_serial", id.instrument_serial,
                   "serial number");
    d.x.close();
    d.x.close();
    d.x.close();
}

void calibration_laboratory(Doc& d) {
    const auto& lab = d.in.laboratory;
    d.x.open("dcc:calibrationLaboratory");
    if (!trimmed(lab.accreditation).empty()) {
        d.x.leaf("dcc:calibrationLaboratoryCode", "laboratory.accreditation",
                 trimmed(lab.accreditation));
    }
    contact(d, "dcc:contact", "laboratory", lab.name, lab.address, true);
    d.x.close();
}

void resp_person(Doc& d, std::string_view field, const std::string& name, const std::string& role,
                 bool main_signer) {
    d.x.open("dcc:respPerson");
    d.x.open("dcc:person");
    text(d, "dcc:name", field, or_not_stated(name));
    d.x.close();
    if (!trimmed(role).empty()) {
        d.x.leaf("dcc:role", std::string{field} + " function", trimmed(role));
    }
    if (main_signer) {
        d.x.leaf("dcc:mainSigner", "mainSigner", "true");
    }
    d.x.close();
}

void resp_persons(Doc& d) {
    const auto& s = d.in.status.signatory;
    d.x.open("dcc:respPersons");
    if (!trimmed(s.name).empty()) {
        resp_person(d, "status.signatory.name", s.name, s.function, d.in.status.issued);
    }
    resp_person(d, "identity.operator_name", d.in.identity.operator_name, "operator", false);
    d.x.close();
}

// One dcc:statement: a name, then its parts in the schema's order.
struct Statement {
    Statement(Label title, std::string names) : name(title), field(std::move(names)) {}
    Label name;
    std::string field;  // names the declaration in an error
    std::string declaration;
    std::vector<std::string> norms;
    std::optional<bool> traceable;
    std::optional<bool> valid;
    std::string date;
    std::string period;      // xs:duration, "P12M"; or empty
    std::string conformity;  // dcc:stringConformityStatementStatusType, or empty
    std::vector<std::string> references;
};

void statement(Doc& d, const Statement& s) {
    d.x.open("dcc:statement");
    label(d, "dcc:name", s.name);
    if (s.traceable) {
        d.x.leaf("dcc:traceable", "traceable", *s.traceable ? "true" : "false");
    }
    for (const auto& n : s.norms) {
        d.x.leaf("dcc:norm", "norm", n);
    }
    for (const auto& r : s.references) {
        d.x.leaf("dcc:reference", s.field, r);
    }
    if (!s.declaration.empty()) {
        text(d, "dcc:declaration", s.field, s.declaration);
    }
    if (s.valid) {
        d.x.leaf("dcc:valid", "valid", *s.valid ? "true" : "false");
    }
    if (!s.date.empty()) {
        d.x.leaf("dcc:date", s.field, s.date);
    }
    if (!s.period.empty()) {
        d.x.leaf("dcc:period", s.field, s.period);
    }
    if (!s.conformity.empty()) {
        d.x.leaf("dcc:conformity", s.field, s.conformity);
    }
    d.x.close();
}

const char* conformity_status(const metrology::ConformityStatement& s) {
    switch (s.verdict) {
        case metrology::Verdict::pass:
            return "pass";
        case metrology::Verdict::fail:
            return "fail";
        case metrology::Verdict::undecided:
            break;
    }
    // ILAC-G8:09/2019 4.2.3: undecided within the limits is a conditional pass.
    return s.within_limits ? "conditionalPass" : "conditionalFail";
}

void statements(Doc& d) {
    const auto& in = d.in;
    const auto& st = in.status;
    std::vector<Statement> list;

    // 17025 6.5, 7.8.4.1 c): each standard its own chain; the laboratory's statement beside.
    Statement trace{{"溯源性", "traceability"}, "laboratory.traceability"};
    trace.declaration = trimmed(in.laboratory.traceability).empty()
                            ? std::string{kDefaultTraceability}
                            : in.laboratory.traceability;
    trace.traceable = true;
    list.push_back(std::move(trace));
    for (std::size_t i = 0; i < in.standards.size(); ++i) {
        const auto& used = in.standards[i];
        const auto chain = detail::standard_traceability(used, in.laboratory);
        Statement s{{"测量标准的溯源性", "traceability of a standard"},
                    "standards[" + std::to_string(i) + "].traceability"};
        s.traceable = true;
        if (!trimmed(used.certificate).empty()) {
            s.references.push_back(trimmed(used.certificate));
        }
        s.declaration = or_not_stated(used.name) + " " + or_not_stated(used.serial) + ": " +
                        (d.langs.en ? chain.en : chain.zh);
        list.push_back(std::move(s));
    }

    Statement spec{{"校准依据", "calibration specification"}, "specification"};
    if (d.langs.zh) {
        spec.norms.emplace_back(kSpecificationZh);
    }
    if (d.langs.en) {
        spec.norms.emplace_back(kSpecificationEn);
    }
    spec.declaration =
        "Calibrated after clause 7 of the specification, with the measurement uncertainty of "
        "its Appendix A.";
    list.push_back(std::move(spec));

    if (!trimmed(in.laboratory.accreditation).empty()) {
        Statement acc{{"认可", "accreditation"}, "laboratory.accreditation"};
        acc.declaration = in.laboratory.accreditation;
        list.push_back(std::move(acc));
    }
    if (!trimmed(in.identity.place).empty()) {
        Statement place{{"校准地点", "place of calibration"}, "identity.place"};
        place.declaration = in.identity.place;
        list.push_back(std::move(place));
    }

    if (st.issued) {
        Statement issue{{"签发", "issue"}, "status.issue_date"};
        issue.declaration =
            "Issued by " + or_not_stated(st.signatory.name) +
            (trimmed(st.signatory.function).empty() ? std::string{}
                                                    : ", " + trimmed(st.signatory.function)) +
            ".";
        issue.valid = true;
        if (!st.issue_date.empty()) {
            issue.date = date("status.issue_date", st.issue_date);
        }
        list.push_back(std::move(issue));
    } else {
        Statement draft{{"草稿", "draft"}, "status"};
        draft.declaration =
            "Draft: not issued. It has no certificate number and is not valid as a "
            "calibration certificate until a signatory issues it (ISO/IEC 17025:2017 7.8.8).";
        draft.valid = false;
        list.push_back(std::move(draft));
    }
    if (!trimmed(st.replaces).empty()) {
        Statement corr{{"更正", "correction"}, "status.correction_reason"};
        corr.declaration = "replaces " + trimmed(st.replaces) + " (" + st.correction +
                           "): " + or_not_stated(st.correction_reason);
        list.push_back(std::move(corr));
    }

    // 17025 7.8.4.3: a recalibration interval only where agreed with the customer.
    if (in.recalibration) {
        Statement recal{{"复校时间间隔", "recalibration interval"}, "recalibration"};
        const auto text = detail::recalibration_text(in);
        recal.declaration = d.langs.en ? text->en : text->zh;
        recal.period = "P" + std::to_string(in.recalibration->months) + "M";
        list.push_back(std::move(recal));
    }

    for (std::size_t i = 0; i < in.overrides.size(); ++i) {
        const auto& o = in.overrides[i];
        Statement ov{{"规则的偏离", "override"}, "overrides[" + std::to_string(i) + "]"};
        ov.declaration = "The session ran although " + or_not_stated(o.what) +
                         "; reason: " + or_not_stated(o.reason) + "; given by " +
                         or_not_stated(o.by) + ".";
        list.push_back(std::move(ov));
    }

    for (std::size_t i = 0; i < in.result->conformity.size(); ++i) {
        const auto& c = in.result->conformity[i];
        Statement conf{{"符合性声明", "statement of conformity"},
                       "result.conformity[" + std::to_string(i) + "]"};
        conf.declaration = detail::conformity_text(c);
        conf.norms.emplace_back("ILAC-G8:09/2019");
        conf.conformity = conformity_status(c.statement);
        list.push_back(std::move(conf));
    }

    d.x.open("dcc:statements");
    for (const auto& s : list) {
        statement(d, s);
    }
    d.x.close();
}

}  // namespace

void administrative_data(Doc& d) {
    d.x.open("dcc:administrativeData");
    d.x.open("dcc:dccSoftware");
    software(d);
    d.x.close();
    core_data(d);
    items(d);
    calibration_laboratory(d);
    resp_persons(d);
    contact(d, "dcc:customer", "customer", d.in.customer.name, d.in.customer.address, true);
    statements(d);
    d.x.close();
}

}  // namespace gyrocal::report::dcc
