#include "gyrocal/drivers/stream/protocol_file.hpp"

#include <cstdio>

#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::drivers::stream {

namespace {

const std::vector<std::string> kFlagWords{"ready", "moving", "in_position",  "fault",
                                          "estop", "remote", "pointing_busy"};

const std::vector<std::string> kErrcWords{
    "timeout", "io", "protocol", "invalid_state", "not_supported", "fault", "invalid_argument"};

Errc errc_of(const std::string& w) {
    if (w == "timeout") {
        return Errc::timeout;
    }
    if (w == "io") {
        return Errc::io;
    }
    if (w == "invalid_state") {
        return Errc::invalid_state;
    }
    if (w == "not_supported") {
        return Errc::not_supported;
    }
    if (w == "fault") {
        return Errc::fault;
    }
    if (w == "invalid_argument") {
        return Errc::invalid_argument;
    }
    return Errc::protocol;
}

class Parser {
  public:
    Parser(std::string file, DiagnosticSink& sink) : file_(std::move(file)), sink_(sink) {}

    void at(const YAML::Node& node, const std::string& field, const std::string& message) {
        sink_.add(yaml_location(file_, node.Mark()), field, message);
    }

    std::optional<Step> step(const YAML::Node& node, const std::string& prefix) {
        YamlMapReader r(node, prefix, file_, sink_);
        if (!r.valid() || !node.IsMap()) {
            at(node, prefix, "a step is a mapping with send: (and reply:, timeout_ms:, ...)");
            return std::nullopt;
        }
        Step s;
        s.where = yaml_location(file_, node.Mark());
        if (auto send = r.string("send")) {
            auto t = compile_command(*send);
            if (t) {
                s.send = std::move(t).value();
            } else {
                r.error("send", t.error().message);
            }
        } else if (!r.has("send")) {
            r.error("send", "missing: the command template is required");
        }
        if (auto reply = r.string("reply")) {
            auto p = compile_reply(*reply);
            if (p) {
                s.reply = std::move(p).value();
            } else {
                r.error("reply", p.error().message);
            }
        }
        if (auto v = r.integer("timeout_ms", 1, kMaxTimeoutMs)) {
            s.timeout_ms = static_cast<int>(*v);
        }
        if (auto v = r.boolean("repeatable")) {
            s.repeatable = *v;
        }
        if (auto v = r.boolean("check_error")) {
            s.check_error = *v;
        }
        if (auto v = r.integer("delay_ms", 0, 60'000)) {
            s.delay_ms = static_cast<int>(*v);
        }
        std::vector<std::string> until_words = kFlagWords;
        until_words.emplace_back("at_rest");
        if (auto w = r.word("until", until_words)) {
            s.until_at_rest = *w == "at_rest";
            s.until = s.until_at_rest ? std::nullopt : parse_flag(*w);
        }
        if (auto t = r.string("terminator")) {
            if (t->size() > 4) {
                r.error("terminator", "a step's terminator has 0 to 4 bytes");
            } else {
                s.out_terminator = *t;
            }
        }
        r.reject_unknown();
        return s;
    }

    std::vector<Step> steps(const YAML::Node& node, const std::string& prefix, std::size_t max) {
        std::vector<Step> out;
        if (node.IsMap()) {
            if (auto s = step(node, prefix)) {
                out.push_back(std::move(*s));
            }
            return out;
        }
        if (!node.IsSequence() || node.size() == 0) {
            at(node, prefix, "expected a step (a mapping) or a list of steps");
            return out;
        }
        if (node.size() > max) {
            at(node, prefix, "more than " + std::to_string(max) + " steps");
            return out;
        }
        for (std::size_t i = 0; i < node.size(); ++i) {
            if (auto s = step(node[i], prefix + "[" + std::to_string(i) + "]")) {
                out.push_back(std::move(*s));
            }
        }
        return out;
    }

    // A mapping of at most kMaxTableEntries entries, or nothing.
    bool table(const YAML::Node& node, const std::string& field) {
        if (!node.IsMap()) {
            at(node, field, "expected a mapping");
            return false;
        }
        if (node.size() > kMaxTableEntries) {
            at(node, field, "more than " + std::to_string(kMaxTableEntries) + " entries");
            return false;
        }
        return true;
    }

    std::optional<Flag> flag(const YAML::Node& node, const std::string& field) {
        const auto f = node.IsScalar() ? parse_flag(node.Scalar()) : std::nullopt;
        if (!f) {
            at(node, field,
               "'" + (node.IsScalar() ? node.Scalar() : std::string{"?"}) +
                   "' is not a status flag (ready, moving, in_position, fault, estop, remote, "
                   "pointing_busy)");
        }
        return f;
    }

    std::optional<std::uint64_t> bits(const YAML::Node& node, const std::string& field) {
        std::uint64_t v = 0;
        if (!node.IsScalar() || !YAML::convert<std::uint64_t>::decode(node, v) || v == 0) {
            at(node, field, "expected a non-zero bit mask (0x20)");
            return std::nullopt;
        }
        return v;
    }

    std::string file_;
    DiagnosticSink& sink_;
};

std::optional<std::string> terminator(YamlMapReader& r, std::string_view key) {
    auto t = r.string(key);
    if (t && (t->empty() || t->size() > 4)) {
        r.error(key, "a terminator has 1 to 4 bytes (\"\\r\\n\", \"\\r\", \"\\n\")");
        return std::nullopt;
    }
    return t;
}

// The checksum's format: literal text around one fixed-width integer conversion (%02X), so
// that a reply's checksum has a known length.
bool valid_checksum_format(const std::string& f, ChecksumType type) {
    // The written checksum is formatted into a 64-byte buffer: a longer format wrote nothing.
    if (f.size() > kMaxChecksumFormatBytes) {
        return false;
    }
    const auto pct = f.find('%');
    if (pct == std::string::npos || f.find('%', pct + 1) != std::string::npos) {
        return false;
    }
    std::size_t i = pct + 1;
    if (i < f.size() && f[i] == '0') {
        ++i;
    }
    int width = 0;
    while (i < f.size() && f[i] >= '0' && f[i] <= '9') {
        width = width * 10 + (f[i] - '0');
        ++i;
        if (width > 9) {
            return false;
        }
    }
    if (i >= f.size() || std::string_view{"xXu"}.find(f[i]) == std::string_view::npos) {
        return false;
    }
    const bool hex = f[i] != 'u';
    const int needed = type == ChecksumType::crc16 ? (hex ? 4 : 5) : (hex ? 2 : 3);
    if (width < needed) {
        return false;
    }
    for (std::size_t k = 0; k < f.size(); ++k) {
        if (k >= pct && k <= i) {
            continue;
        }
        const auto b = static_cast<unsigned char>(f[k]);
        if (b < 0x21 || b > 0x7E || f[k] == '0') {
            return false;
        }
    }
    return true;
}

}  // namespace

std::optional<Flag> parse_flag(std::string_view word) {
    for (std::size_t i = 0; i < kFlagWords.size(); ++i) {
        if (word == kFlagWords[i]) {
            return static_cast<Flag>(i);
        }
    }
    return std::nullopt;
}

const std::vector<std::string>& operation_names() {
    static const std::vector<std::string> names{
        "identify",    "status",       "position", "move_to",        "move_by",
        "target",      "spin",         "stop",     "emergency_stop", "zero",
        "clear_fault", "set_pointing", "pointing", "latch",          "latched"};
    return names;
}

std::string value_key(const Value& v) {
    if (const auto* i = std::get_if<std::int64_t>(&v)) {
        return std::to_string(*i);
    }
    if (const auto* s = std::get_if<std::string>(&v)) {
        return *s;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", std::get<double>(v));
    return buf;
}

std::optional<ProtocolFile> parse_protocol(std::string_view text, const std::string& file,
                                           DiagnosticSink& sink) {
    const std::size_t before = sink.size();
    YAML::Node root;
    try {
        root = parse_yaml(text, file);
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            sink.add(d.where, d.field, d.message);
        }
        return std::nullopt;
    }
    Parser ps(file, sink);
    YamlMapReader r(root, "", file, sink);
    if (!r.valid() || !root.IsMap()) {
        sink.add({file, 1, 1}, "", "a protocol file is a mapping (name:, operations:, ...)");
        return std::nullopt;
    }
    ProtocolFile p;
    p.file = file;
    if (auto name = r.string("name")) {
        p.name = *name;
    } else if (!r.has("name")) {
        r.error("name", "missing: the protocol's name is required");
    }
    r.string("description");
    r.skip("references");  // citations of the vendor's documentation, for the reader
    {
        auto t = r.child("terminator");
        if (auto v = terminator(t, "out")) {
            p.out_terminator = *v;
        }
        if (auto v = terminator(t, "in")) {
            p.in_terminator = *v;
        }
        t.reject_unknown();
    }
    {
        auto c = r.child("checksum");
        if (auto type = c.word("type", {"none", "sum", "xor", "crc16"})) {
            p.checksum.type = *parse_checksum_type(*type);
        }
        if (auto f = c.string("format")) {
            p.checksum.format = *f;
        } else if (p.checksum.type != ChecksumType::none) {
            p.checksum.format = p.checksum.type == ChecksumType::crc16 ? "*%04X" : "*%02X";
        }
        if (p.checksum.type != ChecksumType::none &&
            !valid_checksum_format(p.checksum.format, p.checksum.type)) {
            c.error("format",
                    "'" + p.checksum.format +
                        "' is not text around one zero-padded %X, %x or %u wide enough for the "
                        "checksum (\"*%02X\"), at most " +
                        std::to_string(kMaxChecksumFormatBytes) + " bytes");
        }
        c.reject_unknown();
    }
    if (auto v = r.integer("timeout_ms", 1, kMaxTimeoutMs)) {
        p.timeout_ms = static_cast<int>(*v);
    }
    if (auto v = r.integer("retries", 0, 10)) {
        p.retries = static_cast<int>(*v);
    }
    if (auto e = r.string("error_reply")) {
        auto pat = compile_reply(*e);
        if (pat) {
            p.error_reply = std::move(pat).value();
        } else {
            r.error("error_reply", pat.error().message);
        }
    }
    if (r.has("error_query")) {
        r.skip("error_query");
        if (auto s = ps.step(root["error_query"], "error_query")) {
            p.error_query = std::move(*s);
        }
    }
    if (auto v = r.string("no_error")) {
        p.no_error = *v;
        std::int64_t i = 0;
        if (YAML::convert<std::int64_t>::decode(root["no_error"], i)) {
            p.no_error = i;
        }
    }
    if (auto w = r.word("default_errc", kErrcWords)) {
        p.default_errc = errc_of(*w);
    }
    if (r.has("errors")) {
        r.skip("errors");
        const YAML::Node n = root["errors"];
        if (ps.table(n, "errors")) {
            for (const auto& kv : n) {
                const std::string key = "errors." + kv.first.Scalar();
                YamlMapReader er(kv.second, key, file, sink);
                ErrorCode ec;
                if (!kv.second.IsMap()) {
                    ps.at(kv.second, key, "expected {errc: WORD, text: TEXT}");
                    continue;
                }
                if (auto w = er.word("errc", kErrcWords)) {
                    ec.errc = errc_of(*w);
                } else if (!er.has("errc")) {
                    er.error("errc", "missing: which gyrocal error the code is");
                }
                if (auto t = er.string("text")) {
                    ec.text = *t;
                }
                er.reject_unknown();
                p.errors[kv.first.Scalar()] = std::move(ec);
            }
        }
    }
    if (r.has("status_bits")) {
        r.skip("status_bits");
        const YAML::Node n = root["status_bits"];
        if (ps.table(n, "status_bits")) {
            for (const auto& kv : n) {
                const std::string key = "status_bits." + kv.first.Scalar();
                const auto f = ps.flag(kv.first, key);
                const auto b = ps.bits(kv.second, key);
                if (f && b) {
                    p.status_bits[*f] = *b;
                }
            }
        }
    }
    if (r.has("fault_bits")) {
        r.skip("fault_bits");
        const YAML::Node n = root["fault_bits"];
        if (ps.table(n, "fault_bits")) {
            for (const auto& kv : n) {
                const std::string key = "fault_bits." + kv.first.Scalar();
                const auto b = ps.bits(kv.first, key);
                if (!kv.second.IsScalar()) {
                    ps.at(kv.second, key, "expected the bit's meaning, as the manual says it");
                } else if (b) {
                    p.fault_bits[*b] = kv.second.Scalar();
                }
            }
        }
    }
    if (r.has("states")) {
        r.skip("states");
        const YAML::Node n = root["states"];
        if (ps.table(n, "states")) {
            for (const auto& kv : n) {
                const std::string key = "states." + kv.first.Scalar();
                ProtocolFile::State state;
                // A new Node, not an assignment: yaml-cpp's operator= writes through to the
                // node it refers to (a fuzz finding, tests/fuzz/corpus/protocol_file).
                const YAML::Node list = kv.second.IsMap() ? kv.second["flags"] : kv.second;
                if (kv.second.IsMap()) {
                    YamlMapReader sr(kv.second, key, file, sink);
                    if (auto t = sr.string("text")) {
                        state.text = *t;
                    }
                    sr.skip("flags");
                    sr.reject_unknown();
                }
                if (list.IsDefined() && list.IsSequence() && list.size() <= kFlagWords.size()) {
                    for (const auto& f : list) {
                        if (auto fl = ps.flag(f, key)) {
                            state.flags.push_back(*fl);
                        }
                    }
                } else {
                    ps.at(kv.second, key,
                          "expected a list of status flags ([ready, in_position]) or {flags: "
                          "[...], text: ...}");
                }
                p.states[kv.first.Scalar()] = std::move(state);
            }
        }
    }
    if (r.has("init")) {
        r.skip("init");
        p.init = ps.steps(root["init"], "init", kMaxInitSteps);
    }
    if (!r.has("operations")) {
        r.error("operations", "missing: the operations are required");
    }
    {
        auto ops = r.child("operations");
        const YAML::Node n = root["operations"];
        if (n.IsDefined() && n.IsMap()) {
            for (const auto& name : operation_names()) {
                if (!n[name].IsDefined()) {
                    continue;
                }
                ops.skip(name);
                Operation op;
                op.steps = ps.steps(n[name], "operations." + name, kMaxSteps);
                p.operations[name] = std::move(op);
            }
            for (const char* required : {"identify", "status", "position", "move_to", "stop"}) {
                if (!n[required].IsDefined()) {
                    ops.error(required, std::string{"missing: every protocol needs "} + required);
                }
            }
        } else if (n.IsDefined()) {
            r.error("operations", "expected a mapping of operations");
        }
        ops.reject_unknown();
    }
    r.reject_unknown();
    if (sink.size() != before) {
        return std::nullopt;
    }
    return p;
}

ProtocolFile load_protocol(const std::string& path) {
    DiagnosticSink sink;
    auto p = parse_protocol(read_yaml_text(path), path, sink);
    sink.throw_if_any();
    if (!p) {
        throw InputError(Diagnostic{{path, 0, 0}, "", "not a protocol file"});
    }
    return std::move(*p);
}

}  // namespace gyrocal::drivers::stream
