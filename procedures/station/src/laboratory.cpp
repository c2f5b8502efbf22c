#include "gyrocal/station/laboratory.hpp"

#include <algorithm>
#include <cstdio>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::station {

namespace {

bool has_control(const std::string& s) {
    return std::any_of(s.begin(), s.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u < 0x20 || u == 0x7F;
    });
}

// One printed text: bounded, without control characters (a line break included: each is
// printed on its own line of the certificate).
std::string read_text(YamlMapReader& r, std::string_view key, std::size_t max) {
    std::string s = r.string(key).value_or("");
    if (s.size() > max) {
        r.error(key, "at most " + std::to_string(max) + " bytes");
        return {};
    }
    if (has_control(s)) {
        r.error(key, "a control character (a line break included) is not allowed");
        return {};
    }
    return s;
}

// "{serial:4}" and the rest: the format's error, or empty when it is one the numbering takes.
std::string check_format(const std::string& f) {
    bool serial = false;
    for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == '}') {
            return "a '}' without its '{'";
        }
        if (f[i] != '{') {
            continue;
        }
        const auto end = f.find('}', i);
        if (end == std::string::npos) {
            return "a '{' without its '}'";
        }
        const std::string token = f.substr(i + 1, end - i - 1);
        if (token == "serial" || (token.size() == 8 && token.compare(0, 7, "serial:") == 0 &&
                                  token[7] >= '1' && token[7] <= '9')) {
            serial = true;
        } else if (token != "year") {
            return "{" + token + "} is not {year}, {serial} or {serial:N} (N 1–9)";
        }
        i = end;
    }
    return serial ? std::string{}
                  : std::string{"it needs {serial}: two certificates would share a number"};
}

}  // namespace

std::optional<Signatory> Laboratory::signatory(const std::string& name) const {
    for (const auto& s : signatories) {
        if (s.name == name) {
            return s;
        }
    }
    return std::nullopt;
}

std::string Laboratory::certificate_number(std::int64_t serial, int year) const {
    std::string out;
    for (std::size_t i = 0; i < number_format.size(); ++i) {
        if (number_format[i] != '{') {
            out += number_format[i];
            continue;
        }
        const auto end = number_format.find('}', i);
        const std::string token = number_format.substr(i + 1, end - i - 1);
        char buf[32];
        if (token == "year") {
            std::snprintf(buf, sizeof buf, "%04d", year);
        } else {
            const int width = token.size() == 8 ? token[7] - '0' : 1;
            std::snprintf(buf, sizeof buf, "%0*lld", width, static_cast<long long>(serial));
        }
        out += buf;
        i = end;
    }
    return out;
}

Laboratory parse_laboratory(std::string text, std::string file) {
    Laboratory lab;
    lab.sha256 = sha256_hex(text);
    const YAML::Node root = parse_yaml(text, file);
    lab.text = std::move(text);
    lab.file = std::move(file);
    if (!root.IsMap()) {
        throw InputError(
            Diagnostic{yaml_location(lab.file, root.Mark()), "",
                       "a laboratory file is a YAML mapping (laboratory:, signatories:)"});
    }
    DiagnosticSink sink;
    YamlMapReader top(root, "", lab.file, sink);
    YamlMapReader l = top.child("laboratory");
    const bool named = l.has("name");
    lab.identity.name = read_text(l, "name", kLaboratoryTextMax);
    if (!named) {
        sink.add(yaml_location(lab.file, root.Mark()), "laboratory.name",
                 "required: the laboratory that issues the certificates");
    } else if (lab.identity.name.empty()) {
        l.error("name", "required: the laboratory that issues the certificates");
    }
    lab.identity.address = read_text(l, "address", kLaboratoryTextMax);
    lab.identity.accreditation = read_text(l, "accreditation", kLaboratoryTextMax);
    lab.identity.traceability = read_text(l, "traceability", kTraceabilityMax);
    if (l.has("certificate_number")) {
        const std::string f = read_text(l, "certificate_number", 64);
        if (const std::string why = check_format(f); !why.empty()) {
            l.error("certificate_number", why);
        } else {
            lab.number_format = f;
        }
    }
    if (l.has("recalibration_interval_months")) {
        // 17025 7.8.4.3: stated only where agreed with the customer; up to ten years.
        if (const auto m = l.integer("recalibration_interval_months", 1, 120)) {
            lab.identity.recalibration_interval_months = static_cast<int>(*m);
        }
    }
    l.reject_unknown();

    // Each standard's own chain (17025 6.5, 7.8.4.1 c), by the station file's roles.
    if (top.has("traceability")) {
        YamlMapReader t = top.child("traceability");
        lab.identity.traceability_turntable = read_text(t, "turntable", kTraceabilityMax);
        lab.identity.traceability_trigger = read_text(t, "trigger", kTraceabilityMax);
        lab.identity.traceability_environment = read_text(t, "environment", kTraceabilityMax);
        t.reject_unknown();
    }

    const YAML::Node list = root["signatories"];
    if (list.IsDefined() && !list.IsSequence()) {
        sink.add(yaml_location(lab.file, list.Mark()), "signatories", "a list of {name, function}");
    } else if (list.IsDefined()) {
        top.skip("signatories");
        if (list.size() > kSignatoriesMax) {
            sink.add(yaml_location(lab.file, list.Mark()), "signatories",
                     "at most " + std::to_string(kSignatoriesMax));
        }
        for (std::size_t i = 0; i < list.size() && i < kSignatoriesMax; ++i) {
            const std::string prefix = "signatories[" + std::to_string(i) + "]";
            YamlMapReader s(list[i], prefix, lab.file, sink);
            if (!s.valid()) {
                continue;  // the reader said it is not a mapping
            }
            Signatory sig;
            const bool has_name = s.has("name");
            sig.name = read_text(s, "name", kLaboratoryTextMax);
            if (!has_name) {
                sink.add(yaml_location(lab.file, list[i].Mark()), prefix + ".name", "required");
            } else if (sig.name.empty()) {
                s.error("name", "required");
            }
            sig.function = read_text(s, "function", kLaboratoryTextMax);
            s.reject_unknown();
            if (!sig.name.empty() && lab.signatory(sig.name)) {
                s.error("name", "'" + sig.name + "' is listed twice");
            } else if (!sig.name.empty()) {
                lab.signatories.push_back(std::move(sig));
            }
        }
    }
    top.reject_unknown();
    sink.throw_if_any();
    return lab;
}

Laboratory load_laboratory(const std::filesystem::path& path) {
    return parse_laboratory(read_yaml_text(path.string()), path.string());
}

}  // namespace gyrocal::station
