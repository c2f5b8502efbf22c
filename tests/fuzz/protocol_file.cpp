// Fuzz target: protocol files (stream::parse_protocol) and the format engine they compile
// (compile_command / compile_reply, format_command, match_reply, the checksums). The input is
// the file's YAML, optionally followed by a line "..." (YAML's end of document) and reply
// lines: each is checked against the file's checksum and matched against every reply pattern
// of the file, and is itself compiled as a command template and as a reply pattern. Parse
// errors are diagnostics (the sink), never exceptions; a command formatted and checksummed
// must check back as the same payload.

#include "gyrocal/drivers/stream/protocol_file.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"

namespace {

using namespace gyrocal::drivers::stream;

constexpr std::string_view kRepliesMarker = "\n...\n";

const Values& sample_args() {
    static const Values args{{"target", 123.456789},
                             {"delta", -0.5},
                             {"rate", 10.0},
                             {"trigger", std::int64_t{42}},
                             {"pointing", std::string{"north"}},
                             {"axis", std::int64_t{1}}};
    return args;
}

void check_step(const ProtocolFile& p, const Step& s, std::string_view replies) {
    auto cmd = format_command(s.send, sample_args());
    if (cmd) {
        // A formatted printable command checksums and checks back as itself.
        bool printable = true;
        for (char c : cmd.value()) {
            const auto b = static_cast<unsigned char>(c);
            printable = printable && b >= 0x20 && b <= 0x7E;
        }
        std::string payload;
        const auto framed = append_checksum(p.checksum, cmd.value());
        if (printable) {
            GYROCAL_FUZZ_CHECK(check_checksum(p.checksum, framed, payload) == ChecksumCheck::ok);
            GYROCAL_FUZZ_CHECK(payload == cmd.value());
        }
    }
    if (!s.reply) {
        return;
    }
    std::size_t start = 0;
    while (start <= replies.size()) {
        auto end = replies.find('\n', start);
        if (end == std::string_view::npos) {
            end = replies.size();
        }
        const std::string_view line = replies.substr(start, end - start);
        std::string payload;
        if (check_checksum(p.checksum, line, payload) == ChecksumCheck::ok) {
            if (auto v = match_reply(*s.reply, payload)) {
                for (const auto& [k, val] : *v) {
                    GYROCAL_FUZZ_CHECK(!k.empty() && k != "_");
                    if (const auto* d = std::get_if<double>(&val)) {
                        GYROCAL_FUZZ_CHECK(std::isfinite(*d));
                    }
                }
            }
        }
        start = end + 1;
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view input = gyrocal::fuzz::as_text(data, size);
    const auto marker = input.find(kRepliesMarker);
    const std::string_view yaml = input.substr(0, marker);
    const std::string_view replies = marker == std::string_view::npos
                                         ? std::string_view{}
                                         : input.substr(marker + kRepliesMarker.size());
    // The reply lines as templates and patterns of their own.
    std::size_t start = 0;
    for (int n = 0; start < replies.size() && n < 16; ++n) {
        auto end = replies.find('\n', start);
        if (end == std::string_view::npos) {
            end = replies.size();
        }
        const std::string_view line = replies.substr(start, end - start);
        if (auto t = compile_command(line)) {
            (void)format_command(t.value(), sample_args());
        }
        if (auto r = compile_reply(line)) {
            (void)match_reply(r.value(), line);
        }
        start = end + 1;
    }
    gyrocal::DiagnosticSink sink;
    const auto p = parse_protocol(yaml, "fuzz.yaml", sink);
    GYROCAL_FUZZ_CHECK(p.has_value() == sink.empty());
    if (!p) {
        return 0;
    }
    GYROCAL_FUZZ_CHECK(!p->in_terminator.empty() && !p->out_terminator.empty());
    for (const auto& [name, op] : p->operations) {
        GYROCAL_FUZZ_CHECK(!op.steps.empty() && op.steps.size() <= kMaxSteps);
        for (const auto& s : op.steps) {
            check_step(*p, s, replies);
        }
    }
    if (p->error_query) {
        check_step(*p, *p->error_query, replies);
    }
    return 0;
}
