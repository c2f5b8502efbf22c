#include "gyrocal/report/dcc_xml.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "gyrocal/api/base64.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "statements.hpp"

namespace gyrocal::report {

namespace {

// The laboratory file does not name a country yet; the specification is China's.
constexpr const char* kCountry = "CN";
constexpr const char* kNotStated = "not stated";
constexpr const char* kDefaultTraceability =
    "The results are traceable to the SI through the reference standards listed under the "
    "measuring equipment, each calibrated by the body named there.";

// ---------------------------------------------------------------- text

[[noreturn]] void refuse(std::string_view field, std::size_t at, const char* what, unsigned value) {
    char buf[96];
    std::snprintf(buf, sizeof buf, what, value);
    throw DccError(std::string{field}, "byte " + std::to_string(at) + ": " + buf);
}

// Refuses what XML 1.0 cannot carry (its Char production) and control characters: the
// decoding is strict (no overlong forms, no surrogates, nothing past U+10FFFF).
void check_text(std::string_view field, std::string_view s) {
    for (std::size_t i = 0; i < s.size();) {
        const auto b0 = static_cast<unsigned char>(s[i]);
        std::size_t n = 1;
        char32_t cp = b0;
        if (b0 >= 0x80) {
            if ((b0 & 0xE0U) == 0xC0U) {
                n = 2;
                cp = b0 & 0x1FU;
            } else if ((b0 & 0xF0U) == 0xE0U) {
                n = 3;
                cp = b0 & 0x0FU;
            } else if ((b0 & 0xF8U) == 0xF0U) {
                n = 4;
                cp = b0 & 0x07U;
            } else {
                refuse(field, i, "not UTF-8 (0x%02X cannot begin a character)", b0);
            }
            if (i + n > s.size()) {
                refuse(field, i, "not UTF-8 (0x%02X begins a character the text cuts off)", b0);
            }
            for (std::size_t k = 1; k < n; ++k) {
                const auto b = static_cast<unsigned char>(s[i + k]);
                if ((b & 0xC0U) != 0x80U) {
                    refuse(field, i + k, "not UTF-8 (0x%02X where a continuation byte belongs)", b);
                }
                cp = (cp << 6U) | (b & 0x3FU);
            }
            const char32_t least = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
            if (cp < least || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
                refuse(field, i,
                       "not UTF-8 (0x%02X begins an overlong form, a surrogate or a code point "
                       "beyond U+10FFFF)",
                       b0);
            }
        }
        if ((cp < 0x20 && cp != 0x09 && cp != 0x0A && cp != 0x0D) || (cp >= 0x7F && cp <= 0x9F)) {
            refuse(field, i, "a control character (U+%04X), which the DCC does not carry",
                   static_cast<unsigned>(cp));
        }
        if (cp == 0xFFFE || cp == 0xFFFF) {
            refuse(field, i, "U+%04X, which is not a character XML can carry",
                   static_cast<unsigned>(cp));
        }
        i += n;
    }
}

// `s` checked, with & < > " ' as references, and a carriage return as &#13; (a parser would
// otherwise turn it into a line feed).
std::string escaped(std::string_view field, std::string_view s) {
    check_text(field, s);
    std::string out;
    out.reserve(s.size());
    for (const char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            case '\r':
                out += "&#13;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

// dcc:notEmptyStringType is "[^\s]+(\s+[^\s]+)*": no white space at either end.
std::string trimmed(std::string_view s) {
    const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (!s.empty() && ws(s.front())) {
        s.remove_prefix(1);
    }
    while (!s.empty() && ws(s.back())) {
        s.remove_suffix(1);
    }
    return std::string{s};
}

std::string or_not_stated(std::string_view s) {
    std::string t = trimmed(s);
    return t.empty() ? std::string{kNotStated} : t;
}

// Numbers: the shortest text that reads back as the same double (std::to_chars), which
// carries every digit %.17g would and none of its noise. Results are given as measured, and
// expanded uncertainties as reported (two significant digits, rounded up, JJF 1059.1 §5.3.8),
// the U the PDF states and the conformity statements used.
std::string number(std::string_view field, double v,
                   std::chars_format format = std::chars_format::general) {
    if (!std::isfinite(v)) {
        throw DccError(std::string{field}, "not a finite number");
    }
    char buf[64];
    const auto r = format == std::chars_format::general
                       ? std::to_chars(buf, buf + sizeof buf, v)
                       : std::to_chars(buf, buf + sizeof buf, v, format);
    return std::string(buf, r.ptr);
}

// si:kValueType is "\+?(([1-9]\d*\.\d*)|([1-9]\d*))" and si:probabilityValueType has no
// exponent: both in fixed notation.
std::string coverage_factor(std::string_view field, double k) {
    if (!(k >= 1.0)) {
        throw DccError(std::string{field}, "a coverage factor below 1");
    }
    return number(field, k, std::chars_format::fixed);
}

std::string probability(std::string_view field, double p) {
    if (!(p >= 0.0 && p <= 1.0)) {
        throw DccError(std::string{field}, "a probability outside [0, 1]");
    }
    return number(field, p, std::chars_format::fixed);
}

// xs:date: YYYY-MM-DD, a day of the calendar.
std::string date(std::string_view field, std::string_view s) {
    const auto digits = [&](std::size_t from, std::size_t n) {
        int v = 0;
        for (std::size_t i = from; i < from + n; ++i) {
            if (s[i] < '0' || s[i] > '9') {
                return -1;
            }
            v = v * 10 + (s[i] - '0');
        }
        return v;
    };
    if (s.size() == 10 && s[4] == '-' && s[7] == '-') {
        const int y = digits(0, 4);
        const int m = digits(5, 2);
        const int d = digits(8, 2);
        if (y >= 0 && m > 0 && d > 0 &&
            std::chrono::year_month_day{std::chrono::year{y},
                                        std::chrono::month{static_cast<unsigned>(m)},
                                        std::chrono::day{static_cast<unsigned>(d)}}
                .ok()) {
            return std::string{s};
        }
    }
    throw DccError(std::string{field}, "\"" + escaped(field, s) + "\" is not a date YYYY-MM-DD");
}

// ---------------------------------------------------------------- the writer

// Builds the document: elements open and close in order, every text is checked and escaped.
// Attributes are literals of this file only.
class Xml {
  public:
    Xml() { out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"; }

    void open(std::string_view tag, std::string_view attributes = {}) {
        indent();
        out_ += '<';
        out_ += tag;
        out_ += attributes;
        out_ += ">\n";
        open_.emplace_back(tag);
    }
    void close() {
        const std::string tag = std::move(open_.back());
        open_.pop_back();
        indent();
        out_ += "</" + tag + ">\n";
    }
    // <tag>text</tag>, `field` naming the text in an error.
    void leaf(std::string_view tag, std::string_view field, std::string_view text,
              std::string_view attributes = {}) {
        indent();
        out_ += '<';
        out_ += tag;
        out_ += attributes;
        out_ += '>';
        out_ += escaped(field, text);
        out_ += "</";
        out_ += tag;
        out_ += ">\n";
    }
    std::string take() && { return std::move(out_); }

  private:
    void indent() { out_.append(2 * open_.size(), ' '); }

    std::string out_;
    std::vector<std::string> open_;
};

// A fixed label in the certificate's languages.
struct Label {
    const char* zh;
    const char* en;
};

struct Langs {
    bool zh = true;
    bool en = true;
};

Langs langs_of(Language l) {
    return {l != Language::en, l != Language::zh};
}

// Context of one document.
struct Doc {
    Xml x;
    const CertificateInput& in;
    Langs langs;
};

// dcc:textType from a label: one dcc:content per language.
void label(Doc& d, std::string_view tag, Label l) {
    d.x.open(tag);
    if (d.langs.zh) {
        d.x.leaf("dcc:content", "label", l.zh, " lang=\"zh\"");
    }
    if (d.langs.en) {
        d.x.leaf("dcc:content", "label", l.en, " lang=\"en\"");
    }
    d.x.close();
}

// dcc:textType or dcc:richContentType from free text (the input's, or an English note): one
// dcc:content without a language.
void text(Doc& d, std::string_view tag, std::string_view field, std::string_view value) {
    d.x.open(tag);
    d.x.leaf("dcc:content", field, value);
    d.x.close();
}

// dcc:contactType (or contactNotStrictType): a name and, as free text, an address.
void contact(Doc& d, std::string_view tag, std::string_view field, const std::string& name,
             const std::string& address, bool location_required) {
    d.x.open(tag);
    text(d, "dcc:name", std::string{field} + ".name", or_not_stated(name));
    if (location_required || !trimmed(address).empty()) {
        d.x.open("dcc:location");
        text(d, "dcc:further", std::string{field} + ".address", or_not_stated(address));
        d.x.close();
    }
    d.x.close();
}

void identification(Doc& d, const char* issuer, std::string_view field, const std::string& value,
                    const char* name) {
    d.x.open("dcc:identification");
    d.x.leaf("dcc:issuer", "issuer", issuer);
    d.x.leaf("dcc:value", field, or_not_stated(value));
    text(d, "dcc:name", "label", name);
    d.x.close();
}

// ---------------------------------------------------------------- administrativeData

std::string release_of(const std::string& software) {
    std::string s = trimmed(software);
    constexpr std::string_view prefix = "gyrocal ";
    if (s.starts_with(prefix)) {
        s = trimmed(std::string_view{s}.substr(prefix.size()));
    }
    return s.empty() ? std::string{kNotStated} : s;
}

void software(Doc& d) {
    d.x.open("dcc:software");
    text(d, "dcc:name", "label", "gyrocal");
    d.x.leaf("dcc:release", "identity.software", release_of(d.in.identity.software));
    d.x.leaf("dcc:type", "type", "application");
    d.x.close();
}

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
    std::string conformity;  // dcc:stringConformityStatementStatusType, or empty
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
    if (!s.declaration.empty()) {
        text(d, "dcc:declaration", s.field, s.declaration);
    }
    if (s.valid) {
        d.x.leaf("dcc:valid", "valid", *s.valid ? "true" : "false");
    }
    if (!s.date.empty()) {
        d.x.leaf("dcc:date", s.field, s.date);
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

    Statement trace{{"溯源性", "traceability"}, "laboratory.traceability"};
    trace.declaration = trimmed(in.laboratory.traceability).empty()
                            ? std::string{kDefaultTraceability}
                            : in.laboratory.traceability;
    trace.traceable = true;
    list.push_back(std::move(trace));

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

// ---------------------------------------------------------------- measurementResults

// A method of the specification, with the guides it follows beside it, if any.
void used_method(Doc& d, Label name, const std::string& description,
                 std::initializer_list<const char*> guides = {}) {
    d.x.open("dcc:usedMethod");
    label(d, "dcc:name", name);
    text(d, "dcc:description", "method", description);
    if (d.langs.zh) {
        d.x.leaf("dcc:norm", "norm", kSpecificationZh);
    }
    if (d.langs.en) {
        d.x.leaf("dcc:norm", "norm", kSpecificationEn);
    }
    for (const char* g : guides) {
        d.x.leaf("dcc:norm", "norm", g);
    }
    d.x.close();
}

void used_methods(Doc& d) {
    const auto& r = *d.in.result;
    d.x.open("dcc:usedMethods");
    if (r.k) {
        used_method(d, {"标度因数（7.1）", "scale factor K (clause 7.1)"},
                    "K = mean of Ki = Ci / θi over " + std::to_string(r.k->runs) +
                        " runs, each from 0° with both readings zeroed" +
                        (r.k->result.earth_rate_corrected ? "; θi in inertial space (Earth rate "
                                                            "corrected)."
                                                          : "; the Earth rate not corrected."));
        if (r.k->result.linearity_percent) {
            used_method(d, {"标度因数非线性度（7.2）", "scale-factor linearity Kl (clause 7.2)"},
                        "Kl = (max Ki − min Ki) / K × 100 %.");
        }
    }
    if (r.bs) {
        used_method(d, {"零位稳定性（7.3）", "zero drift Bs (clause 7.3)"},
                    "Bs = s(M) / T: the Bessel standard deviation of the readings at rest over "
                    "T, the time from the first reading to the last.");
    }
    if (r.e) {
        used_method(d, {"角位置偏差（7.4）", "angular position deviation E (clause 7.4)"},
                    "E = ± max |Ei|, Ei = Mi − Si, from the first repeat at the reference rate "
                    "and pointing.");
    }
    if (r.r) {
        used_method(d, {"角位置重复性（7.5）", "angular position repeatability R (clause 7.5)"},
                    "R = max Ri, Ri the Bessel standard deviation of Ei,j over the repeats at "
                    "the reference rate and pointing.");
    }
    const auto consistency = [](const analysis::ConsistencyOutcome& c) {
        return std::string{c.variant == metrology::ConsistencyVariant::range
                               ? "max over points of (max M − min M) / |M_ref| × 100 %"
                               : "max over conditions and points of |M − M_ref| / |M_ref| × "
                                 "100 %"} +
               ", against " + c.reference + "; the first repeat of each condition.";
    };
    if (r.cv) {
        used_method(d, {"速率一致性（7.6）", "rate consistency Cv (clause 7.6)"},
                    consistency(*r.cv));
    }
    if (r.cg) {
        used_method(d, {"指向一致性（7.7）", "pointing consistency Cg (clause 7.7)"},
                    consistency(*r.cg));
    }
    if (r.uncertainty) {
        const auto& u = *r.uncertainty;
        used_method(d,
                    {"测量不确定度评定（附录A，GUM）",
                     "measurement uncertainty, Appendix A (GUM, JJF 1059.1)"},
                    "The budget's components combined by the law of propagation for "
                    "uncorrelated inputs; " +
                        detail::u_statement(u) + ". " + detail::kPositioningStatement,
                    {"JJF 1059.1-2012", "JCGM 100:2008 (GUM)"});
        if (u.monte_carlo) {
            used_method(d, {"蒙特卡洛法（JCGM 101）", "Monte Carlo method (JCGM 101, JJF 1059.2)"},
                        detail::monte_carlo_text(u), {"JJF 1059.2-2012", "JCGM 101:2008"});
        }
    }
    if (!r.k && !r.bs && !r.e && !r.r && !r.cv && !r.cg) {
        used_method(d, {"校准规范第7章", "clause 7 of the specification"}, "No item was measured.");
    }
    d.x.close();
}

void used_software(Doc& d) {
    const auto& id = d.in.identity;
    d.x.open("dcc:usedSoftware");
    software(d);
    if (!trimmed(id.procedure).empty()) {
        d.x.open("dcc:software");
        text(d, "dcc:name", "identity.procedure", trimmed(id.procedure));
        d.x.leaf("dcc:release", "identity.procedure_hash", or_not_stated(id.procedure_hash));
        d.x.leaf("dcc:type", "type", "other");
        text(d, "dcc:description", "label",
             "The station's procedure file, as compiled; its release is the hash of the "
             "procedure files.");
        d.x.close();
    }
    d.x.close();
}

void measuring_equipments(Doc& d) {
    if (d.in.standards.empty()) {
        return;
    }
    d.x.open("dcc:measuringEquipments");
    for (std::size_t i = 0; i < d.in.standards.size(); ++i) {
        const auto& s = d.in.standards[i];
        const std::string f = "standards[" + std::to_string(i) + "]";
        d.x.open("dcc:measuringEquipment");
        text(d, "dcc:name", f + ".name",
             trimmed(s.name).empty() ? or_not_stated(s.role) : trimmed(s.name));
        std::string about = "role: " + or_not_stated(s.role) + "; calibrated by " +
                            or_not_stated(s.calibrated_by) + ", certificate " +
                            or_not_stated(s.certificate) + ", calibration due " +
                            or_not_stated(s.due) + ".";
        text(d, "dcc:description", f, about);
        if (!trimmed(s.manufacturer).empty()) {
            d.x.open("dcc:manufacturer");
            text(d, "dcc:name", f + ".manufacturer", trimmed(s.manufacturer));
            d.x.close();
        }
        if (!trimmed(s.model).empty()) {
            d.x.leaf("dcc:model", f + ".model", trimmed(s.model));
        }
        d.x.open("dcc:identifications");
        identification(d, "manufacturer", f + ".serial", s.serial, "serial number");
        if (!trimmed(s.certificate).empty()) {
            identification(
                d, "other", f + ".certificate", s.certificate,
                ("calibration certificate, issued by " + or_not_stated(s.calibrated_by)).c_str());
        }
        if (!trimmed(s.due).empty()) {
            identification(d, "calibrationLaboratory", f + ".due", date(f + ".due", s.due),
                           "calibration due date");
        }
        d.x.close();
        d.x.close();
    }
    d.x.close();
}

// dcc:quantity with one si:real; `unc` writes its uncertainty, if any.
template <class Unc>
void real_quantity_with(Doc& d, Label name, std::string_view field, const char* symbol,
                        double value, const char* unit, Unc unc,
                        const std::string& description = {}) {
    d.x.open("dcc:quantity");
    label(d, "dcc:name", name);
    if (!description.empty()) {
        text(d, "dcc:description", field, description);
    }
    d.x.open("si:real");
    d.x.leaf("si:label", "label", symbol);
    d.x.leaf("si:value", field, number(field, value));
    d.x.leaf("si:unit", "unit", unit);
    unc();
    d.x.close();
    d.x.close();
}

void real_quantity(Doc& d, Label name, std::string_view field, const char* symbol, double value,
                   const char* unit, const std::string& description = {}) {
    real_quantity_with(
        d, name, field, symbol, value, unit, [] {}, description);
}

void expanded_unc(Doc& d, std::string_view field, double u, double k, double p) {
    d.x.open("si:expandedUnc");
    d.x.leaf("si:uncertainty", field, number(field, u));
    d.x.leaf("si:coverageFactor", field, coverage_factor(field, k));
    d.x.leaf("si:coverageProbability", field, probability(field, p));
    d.x.close();
}

// The coverage probability a fixed k stands for: JJF 1059.1 takes k = 2 for about 95 %.
double coverage_probability(const analysis::AnalysisResult& r,
                            const metrology::ExpandedUncertainty* e = nullptr) {
    if (e != nullptr && e->probability) {
        return *e->probability;
    }
    return r.options.coverage.probability;
}

// E's U: with its k, or, when the GUM interval failed its validation and U is the Monte
// Carlo's probabilistically symmetric interval (which has no k), as that interval about E.
void e_uncertainty(Doc& d, const analysis::AnalysisResult& r, double e_arcsec) {
    if (!r.uncertainty) {
        return;
    }
    const auto& u = *r.uncertainty;
    if (u.u_from_monte_carlo && u.monte_carlo) {
        d.x.open("si:coverageInterval");
        d.x.leaf("si:standardUnc", "result.uncertainty",
                 number("result.uncertainty", u.monte_carlo->standard_uncertainty));
        d.x.leaf("si:intervalMin", "result.uncertainty",
                 number("result.uncertainty", e_arcsec - u.u_reported));
        d.x.leaf("si:intervalMax", "result.uncertainty",
                 number("result.uncertainty", e_arcsec + u.u_reported));
        d.x.leaf("si:coverageProbability", "result.uncertainty",
                 probability("result.uncertainty", u.monte_carlo->probability));
        d.x.close();
        return;
    }
    expanded_unc(d, "result.uncertainty", u.u_reported, u.expanded.k,
                 coverage_probability(r, &u.expanded));
}

// A dcc:quantity with one si:realListXMLList, one unit for each value.
void real_list(Doc& d, Label name, std::string_view field, const std::vector<double>& values,
               const char* unit, const std::vector<double>& expanded = {}, double k = 0.0,
               double p = 0.0) {
    const auto join = [&](auto each) {
        std::string s;
        for (std::size_t i = 0; i < values.size(); ++i) {
            s += (i == 0 ? "" : " ") + each(i);
        }
        return s;
    };
    d.x.open("dcc:quantity");
    label(d, "dcc:name", name);
    d.x.open("si:realListXMLList");
    d.x.leaf("si:valueXMLList", field,
             join([&](std::size_t i) { return number(field, values[i]); }));
    d.x.leaf("si:unitXMLList", "unit", join([&](std::size_t) { return std::string{unit}; }));
    if (!expanded.empty()) {
        d.x.open("si:expandedUncXMLList");
        d.x.leaf("si:uncertaintyXMLList", field,
                 join([&](std::size_t i) { return number(field, expanded[i]); }));
        d.x.leaf("si:coverageFactorXMLList", field,
                 join([&](std::size_t) { return coverage_factor(field, k); }));
        d.x.leaf("si:coverageProbabilityXMLList", field,
                 join([&](std::size_t) { return probability(field, p); }));
        d.x.close();
    }
    d.x.close();
    d.x.close();
}

// One dcc:result holding the quantities `body` writes.
template <class Body>
void result(Doc& d, Label name, Body body) {
    d.x.open("dcc:result");
    label(d, "dcc:name", name);
    d.x.open("dcc:data");
    body();
    d.x.close();
    d.x.close();
}

void consistency_result(Doc& d, Label name, const char* symbol, const std::string& field,
                        const analysis::ConsistencyOutcome& c) {
    std::string about = "against " + c.reference;
    if (c.below_resolution) {
        about += "; below resolution: the value lies below its expanded uncertainty";
    }
    result(d, name, [&] {
        real_quantity_with(
            d, name, field, symbol, c.value(), kDsiPercent,
            [&] {
                if (c.u_percent) {
                    // As the PDF states it: U = k·u rounded up to two significant digits.
                    expanded_unc(d, field, metrology::round_up_significant(c.k * *c.u_percent, 2),
                                 c.k, coverage_probability(*d.in.result));
                }
            },
            about);
    });
}

void results(Doc& d) {
    const auto& r = *d.in.result;
    d.x.open("dcc:results");
    bool any = false;
    if (r.k) {
        any = true;
        const Label k_name{"标度因数 K", "scale factor K"};
        result(d, k_name, [&] {
            real_quantity(d, k_name, "result.k", "K", r.k->result.k, kDsiScaleFactorUnit,
                          "gyro counts per degree; u(K) from the count resolution = " +
                              number("result.k", r.k->result.u_k) + " per degree");
        });
        if (r.k->result.linearity_percent) {
            const Label kl{"标度因数非线性度 Kl", "scale-factor linearity Kl"};
            result(d, kl, [&] {
                real_quantity(d, kl, "result.kl", "Kl", *r.k->result.linearity_percent,
                              kDsiPercent);
            });
        }
    }
    if (r.bs) {
        any = true;
        const Label bs{"零位稳定性 Bs", "zero drift Bs"};
        result(d, bs, [&] {
            real_quantity(d, bs, "result.bs", "Bs", r.bs->bs.deg_h(), kDsiRateUnit,
                          std::to_string(r.bs->readings) +
                              " readings over T = " + number("result.bs", r.bs->span_h) + " h");
        });
    }
    if (r.e) {
        any = true;
        const Label e{"角位置偏差 E", "angular position deviation E"};
        const double e_arcsec = r.e->result.e.arcsec();
        result(d, e, [&] {
            real_quantity_with(
                d, e, "result.e", "E", e_arcsec, kDsiArcsecond,
                [&] { e_uncertainty(d, r, e_arcsec); },
                "E = ± max |Ei|: the value is the magnitude; the Ei of largest magnitude is " +
                    number("result.e", r.e->result.signed_extreme.arcsec()) + " arcsecond");
        });
        const Label ei{"各校准点的角位置偏差 Ei", "angular position deviation Ei at each point"};
        result(d, ei, [&] {
            std::vector<double> points;
            std::vector<double> deviations;
            for (const auto& p : r.e->result.points) {
                points.push_back(p.nominal.deg());
                deviations.push_back(p.deviation.arcsec());
            }
            d.x.open("dcc:list");
            real_list(d, {"校准点", "calibration point"}, "result.e.points", points, kDsiDegree);
            if (r.uncertainty && !r.uncertainty->u_from_monte_carlo) {
                const auto& u = *r.uncertainty;
                real_list(d, {"角位置偏差 Ei", "Ei"}, "result.e.points", deviations, kDsiArcsecond,
                          std::vector<double>(deviations.size(), u.u_reported), u.expanded.k,
                          coverage_probability(r, &u.expanded));
            } else {
                real_list(d, {"角位置偏差 Ei", "Ei"}, "result.e.points", deviations, kDsiArcsecond);
            }
            d.x.close();
        });
    }
    if (r.r) {
        any = true;
        const Label rr{"角位置重复性 R", "angular position repeatability R"};
        result(d, rr, [&] {
            real_quantity(d, rr, "result.r", "R", r.r->r.arcsec(), kDsiArcsecond,
                          "R = max Ri; at least " + std::to_string(r.r->min_repeats) +
                              " repeats at each point");
        });
    }
    if (r.cv) {
        any = true;
        consistency_result(d, {"速率一致性 Cv", "rate consistency Cv"}, "Cv", "result.cv", *r.cv);
    }
    if (r.cg) {
        any = true;
        consistency_result(d, {"指向一致性 Cg", "pointing consistency Cg"}, "Cg", "result.cg",
                           *r.cg);
    }
    if (r.uncertainty) {
        const auto& u = *r.uncertainty;
        const Label budget{"角位置偏差的不确定度分量（附录A）",
                           "uncertainty budget of E (Appendix A)"};
        result(d, budget, [&] {
            d.x.open("dcc:list");
            for (std::size_t i = 0; i < u.budget.components.size(); ++i) {
                const auto& c = u.budget.components[i];
                const std::string f = "result.uncertainty.budget[" + std::to_string(i) + "]";
                d.x.open("dcc:quantity");
                text(d, "dcc:name", f, c.name);
                text(d, "dcc:description", f,
                     c.source + "; Type " + std::string{metrology::to_string(c.type)} + ", " +
                         std::string{metrology::to_string(c.distribution)} +
                         "; the value is the contribution |ci|·u(xi)");
                d.x.open("si:real");
                d.x.leaf("si:value", f, number(f, c.contribution()));
                d.x.leaf("si:unit", "unit", kDsiArcsecond);
                d.x.close();
                d.x.close();
            }
            real_quantity(d, {"合成标准不确定度 uc", "combined standard uncertainty uc"},
                          "result.uncertainty.uc", "uc", u.expanded.uc, kDsiArcsecond);
            d.x.close();
        });
    }
    if (!any) {
        d.x.open("dcc:result");
        label(d, "dcc:name", {"校准结果", "results"});
        d.x.open("dcc:data");
        text(d, "dcc:text", "label", "No item was measured.");
        d.x.close();
        d.x.close();
    }
    d.x.close();
}

// Environment during the session (clause 6.2), each recorded bound as a quantity.
void influence_conditions(Doc& d) {
    const auto& c = d.in.conditions;
    const bool t = c.temperature_min_c || c.temperature_max_c;
    const bool h = c.humidity_min_pct || c.humidity_max_pct;
    if (!t && !h) {
        return;
    }
    const auto condition = [&](Label name, const char* field, const std::optional<double>& lo,
                               const std::optional<double>& hi, const char* unit) {
        d.x.open("dcc:influenceCondition");
        label(d, "dcc:name", name);
        d.x.open("dcc:data");
        if (lo) {
            real_quantity(d, {"最小值", "minimum"}, field, "min", *lo, unit);
        }
        if (hi) {
            real_quantity(d, {"最大值", "maximum"}, field, "max", *hi, unit);
        }
        d.x.close();
        d.x.close();
    };
    d.x.open("dcc:influenceConditions");
    if (t) {
        condition({"环境温度", "ambient temperature"}, "conditions.temperature",
                  c.temperature_min_c, c.temperature_max_c, kDsiCelsius);
    }
    if (h) {
        condition({"相对湿度", "relative humidity"}, "conditions.humidity", c.humidity_min_pct,
                  c.humidity_max_pct, kDsiPercent);
    }
    d.x.close();
}

// The analysis' flags (the data stray from the specification) and records (what the session
// did that the record must show), as the PDF lists them.
void measurement_meta_data(Doc& d) {
    const auto& r = *d.in.result;
    if (r.flags.empty() && r.records.empty()) {
        return;
    }
    d.x.open("dcc:measurementMetaData");
    const auto each = [&](const std::vector<analysis::Flag>& list, const std::string& kind,
                          const std::string& what) {
        for (std::size_t i = 0; i < list.size(); ++i) {
            const std::string f = "result." + kind + "[" + std::to_string(i) + "]";
            d.x.open("dcc:metaData");
            text(d, "dcc:name", f, what + " " + list[i].code);
            text(d, "dcc:description", f, list[i].message);
            d.x.close();
        }
    };
    each(r.flags, "flags", "flag");
    each(r.records, "records", "record");
    d.x.close();
}

void measurement_results(Doc& d) {
    d.x.open("dcc:measurementResults");
    d.x.open("dcc:measurementResult");
    label(d, "dcc:name", {"光学陀螺测角仪的校准结果", "calibration of an optical gyro goniometer"});
    used_methods(d);
    used_software(d);
    measuring_equipments(d);
    influence_conditions(d);
    results(d);
    measurement_meta_data(d);
    d.x.close();
    d.x.close();
}

// ---------------------------------------------------------------- document

void document(Doc& d, std::span<const std::uint8_t> pdf) {
    if (pdf.empty()) {
        return;
    }
    d.x.open("dcc:document");
    label(d, "dcc:name", {"校准证书", "calibration certificate"});
    d.x.leaf("dcc:fileName", "fileName", "certificate.pdf");
    d.x.leaf("dcc:mimeType", "mimeType", "application/pdf");
    d.x.leaf("dcc:dataBase64", "pdf", encode_base64(pdf));
    d.x.close();
}

}  // namespace

std::string dcc_xml(const CertificateInput& in, std::span<const std::uint8_t> pdf) {
    if (in.result == nullptr) {
        throw DccError("result", "a certificate needs the analysis results");
    }
    Doc d{Xml{}, in, langs_of(in.language)};
    d.x.open("dcc:digitalCalibrationCertificate",
             " xmlns:dcc=\"https://ptb.de/dcc\" xmlns:si=\"https://ptb.de/si\""
             " schemaVersion=\"3.2.1\"");
    administrative_data(d);
    measurement_results(d);
    document(d, pdf);
    d.x.close();
    return std::move(d.x).take();
}

}  // namespace gyrocal::report
