// The protocol-file driver's format engine and file parser (drivers/stream, issue 28): every
// expected figure is worked out here by hand or by an independent computation, not taken
// from the code under test.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "gyrocal/drivers/stream/protocol_file.hpp"

namespace gyrocal::drivers::stream {
namespace {

double real(const Values& v, const std::string& k) {
    return std::get<double>(v.at(k));
}

std::int64_t integer(const Values& v, const std::string& k) {
    return std::get<std::int64_t>(v.at(k));
}

TEST(StreamTemplate, FormatsArgumentsWithTheirPrintfFormatAndUnit) {
    auto t = compile_command("MOV 1 {target:%.3f} {rate:%.1f:mdeg} T{id:%04X}");
    ASSERT_TRUE(t.ok()) << t.error().message;
    // 12.3456° to 3 decimals: 12.346 (round half away); 0.25 °/s in mdeg/s: 250.0; 42 = 0x2A.
    auto s =
        format_command(t.value(), {{"target", 12.3456}, {"rate", 0.25}, {"id", std::int64_t{42}}});
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s.value(), "MOV 1 12.346 250.0 T002A");
    // arcsec: 1.5° = 5400″; %d rounds the scaled value.
    auto a = compile_command("PA{target:%d:arcsec}");
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(format_command(a.value(), {{"target", 1.5}}).value(), "PA5400");
    auto braces = compile_command("{{x}}");
    ASSERT_TRUE(braces.ok());
    EXPECT_EQ(format_command(braces.value(), {}).value(), "{x}");
}

TEST(StreamTemplate, RefusesWhatIsNoTemplateAndNamesTheCharacter) {
    for (const char* bad : {"MOV {target}", "MOV {target:%q}", "MOV {target:%.6f:furlong}",
                            "MOV {1x:%d}", "MOV {target:%.6f", "MOV }", "{p:%s:deg}"}) {
        auto t = compile_command(bad);
        EXPECT_FALSE(t.ok()) << bad;
    }
    auto t = compile_command("AB {x:%z}");
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("character 4"), std::string::npos) << t.error().message;
    // A missing argument and a word for a number are errors, not empty text.
    auto f = compile_command("MOV {target:%.3f}");
    EXPECT_FALSE(format_command(f.value(), {}).ok());
    EXPECT_FALSE(format_command(f.value(), {{"target", std::string{"north"}}}).ok());
}

TEST(StreamReply, MatchesTypedFieldsAndRejectsOtherLines) {
    auto p = compile_reply("POS {position:f} {rate:f} {status:x} {_:f}");
    ASSERT_TRUE(p.ok()) << p.error().message;
    auto v = match_reply(p.value(), "POS 12.500000000  -3.6e2 0025 1.000000");
    ASSERT_TRUE(v.has_value());
    EXPECT_DOUBLE_EQ(real(*v, "position"), 12.5);
    EXPECT_DOUBLE_EQ(real(*v, "rate"), -360.0);
    EXPECT_EQ(integer(*v, "status"), 0x25);
    EXPECT_EQ(v->count("_"), 0U);
    EXPECT_FALSE(match_reply(p.value(), "POS 12.5 0 0025").has_value());      // a field short
    EXPECT_FALSE(match_reply(p.value(), "POS 12.5 0 0025 1 9").has_value());  // one too many
    EXPECT_FALSE(match_reply(p.value(), "STA 12.5 0 0025 1").has_value());    // another reply
    EXPECT_FALSE(match_reply(p.value(), "POS nan 0 0025 1").has_value());     // not finite
    // Fixed widths (SMC100's TS: 4 hex digits of errors, 2 characters of state).
    auto ts = compile_reply("1TS{faults:4x}{state:2s}");
    ASSERT_TRUE(ts.ok());
    auto s = match_reply(ts.value(), "1TS002033");
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(integer(*s, "faults"), 0x20);
    EXPECT_EQ(std::get<std::string>(s->at("state")), "33");
    EXPECT_FALSE(match_reply(ts.value(), "1TS00203").has_value());
    // A unit divides: 250 mdeg is 0.25°.
    auto u = compile_reply("P{position:f:mdeg}");
    EXPECT_DOUBLE_EQ(real(*match_reply(u.value(), "P250"), "position"), 0.25);
    // A rest field may be empty after its blank ("ERR 1" as well as "ERR 1 text").
    auto e = compile_reply("ERR {error:d} {text:rest}");
    ASSERT_TRUE(e.ok());
    // Checked before it is read: "ERR 1" never matched (the blank was found by a loop copy's
    // address), and reading the empty optional passed by chance outside ASan.
    const auto bare = match_reply(e.value(), "ERR 1");
    ASSERT_TRUE(bare.has_value());
    EXPECT_EQ(integer(*bare, "error"), 1);
    EXPECT_EQ(std::get<std::string>(bare->at("text")), "");
    EXPECT_FALSE(match_reply(e.value(), "ERR").has_value());  // the number is not optional
    // Only the literal's last blank may meet the end: "A B{x:rest}" still needs its "B".
    auto two = compile_reply("A B{x:rest}");
    ASSERT_TRUE(two.ok());
    EXPECT_FALSE(match_reply(two.value(), "A").has_value());
    EXPECT_EQ(std::get<std::string>(match_reply(e.value(), "ERR 5 bad rate")->at("text")),
              "bad rate");
    // PI's "1=<value>": the word before '=' stops at the literal.
    auto pi = compile_reply("{axis:s}={position:f}");
    auto pv = match_reply(pi.value(), "1=-0.125");
    ASSERT_TRUE(pv.has_value());
    EXPECT_EQ(std::get<std::string>(pv->at("axis")), "1");
    EXPECT_DOUBLE_EQ(real(*pv, "position"), -0.125);
}

// PI's #7 answers one byte outside ASCII, 0xB1 ready or 0xB0 busy (PIPython's
// IsControllerReady): a byte field gives its value; it takes no width and no unit.
TEST(StreamReply, AByteFieldIsOneByteOfAnyValue) {
    auto b = compile_reply("{status:c}");
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_EQ(integer(*match_reply(b.value(), "\xB1"), "status"), 0xB1);
    EXPECT_EQ(integer(*match_reply(b.value(), "\xB0"), "status"), 0xB0);
    EXPECT_EQ(integer(*match_reply(b.value(), std::string_view{"\0", 1}), "status"), 0);
    EXPECT_FALSE(match_reply(b.value(), "").has_value());
    EXPECT_FALSE(match_reply(b.value(), "\xB1\xB1").has_value());  // one byte, not two
    auto framed = compile_reply("S{code:c}E");
    ASSERT_TRUE(framed.ok());
    EXPECT_EQ(integer(*match_reply(framed.value(),
                                   "S\x06"
                                   "E"),
                      "code"),
              6);
    EXPECT_FALSE(compile_reply("{status:2c}").ok());
    EXPECT_FALSE(compile_reply("{status:c:deg}").ok());
}

// Reference checksums computed independently of checksum_of.
std::uint32_t xor_of(const std::string& s) {
    std::uint32_t x = 0;
    for (char c : s) {
        x ^= static_cast<unsigned char>(c);
    }
    return x;
}

TEST(StreamChecksum, KnownValuesAndTheirCheck) {
    // CRC-16/MODBUS check value of "123456789" (the catalogue's): 0x4B37.
    EXPECT_EQ(checksum_of(ChecksumType::crc16, "123456789"), 0x4B37U);
    // Sum mod 256: '1'..'9' are 0x31..0x39, 9·0x30 + 45 = 477 = 0x1DD → 0xDD.
    EXPECT_EQ(checksum_of(ChecksumType::sum, "123456789"), 0xDDU);
    // XOR of "POS?": P 0x50 ^ O 0x4F ^ S 0x53 ^ ? 0x3F = 0x73.
    EXPECT_EQ(xor_of("POS?"), 0x73U);
    EXPECT_EQ(checksum_of(ChecksumType::xor8, "POS?"), 0x73U);
    const Checksum c{ChecksumType::xor8, "*%02X"};
    EXPECT_EQ(append_checksum(c, "POS?"), "POS?*73");
    std::string payload;
    EXPECT_EQ(check_checksum(c, "POS?*73", payload), ChecksumCheck::ok);
    EXPECT_EQ(payload, "POS?");
    EXPECT_EQ(check_checksum(c, "POS?*73", payload), ChecksumCheck::ok);
    EXPECT_EQ(check_checksum(c, "POS?*74", payload), ChecksumCheck::bad);
    EXPECT_EQ(check_checksum(c, "POS?*7", payload), ChecksumCheck::unshaped);
    EXPECT_EQ(check_checksum(c, "hello", payload), ChecksumCheck::unshaped);
    const Checksum crc{ChecksumType::crc16, "*%04X"};
    EXPECT_EQ(check_checksum(crc, "123456789*4b37", payload), ChecksumCheck::ok);
    // Literal text after the conversion (found by the fuzzer: the hex letters of "<73>" were
    // taken for no digits when the format's last character was read as its conversion).
    const Checksum tailed{ChecksumType::xor8, "<%02X>"};
    EXPECT_EQ(append_checksum(tailed, "POS?"), "POS?<73>");
    EXPECT_EQ(check_checksum(tailed, "POS?<73>", payload), ChecksumCheck::ok);
    EXPECT_EQ(payload, "POS?");
    const Checksum tailed_hex{ChecksumType::xor8, "*%02X\""};
    // XOR of "IDN?": I 0x49 ^ D 0x44 = 0x0D, ^ N 0x4E = 0x43, ^ ? 0x3F = 0x7C: a hex letter.
    EXPECT_EQ(xor_of("IDN?"), 0x7CU);
    EXPECT_EQ(check_checksum(tailed_hex, "IDN?*7C\"", payload), ChecksumCheck::ok);
    EXPECT_EQ(check_checksum(tailed_hex, "IDN?*7D\"", payload), ChecksumCheck::bad);
}

TEST(StreamProtocolFile, TheShippedFilesLoad) {
    for (const char* name : {"line-turntable", "pi-gcs2", "newport-smc100"}) {
        const std::string path =
            std::string{GYROCAL_SOURCE_DIR} + "/config/protocols/" + name + ".yaml";
        try {
            const ProtocolFile p = load_protocol(path);
            EXPECT_EQ(p.name, name);
            for (const char* op :
                 {"identify", "status", "position", "move_to", "move_by", "stop"}) {
                EXPECT_NE(p.find(op), nullptr) << name << " " << op;
            }
        } catch (const InputError& e) {
            ADD_FAILURE() << e.what();
        }
    }
    const ProtocolFile smc =
        load_protocol(std::string{GYROCAL_SOURCE_DIR} + "/config/protocols/newport-smc100.yaml");
    EXPECT_EQ(smc.fault_bits.at(0x20), "Following error");
    EXPECT_EQ(smc.states.at("3D").text, "DISABLE from MOVING");
    EXPECT_EQ(smc.in_terminator, "\r\n");
    const ProtocolFile pi =
        load_protocol(std::string{GYROCAL_SOURCE_DIR} + "/config/protocols/pi-gcs2.yaml");
    EXPECT_EQ(pi.errors.at("-1024").errc, Errc::fault);
    // "#5" is the single byte 0x05.
    const Operation* status = pi.find("status");
    ASSERT_NE(status, nullptr);
    ASSERT_FALSE(status->steps.empty());
    EXPECT_EQ(format_command(status->steps.front().send, {}).value(), std::string(1, '\x05'));
}

TEST(StreamProtocolFile, ErrorsNameTheKeyAtLineAndColumn) {
    const std::string text =
        "name: x\n"                                                           // 1
        "operations:\n"                                                       // 2
        "  identify: {send: \"IDN?\", reply: \"IDN {m:rest}\"}\n"             // 3
        "  status: {send: \"STA?\", reply: \"STA {s:q}\"}\n"                  // 4: bad type
        "  position: {send: \"POS?\", reply: \"{position:f}\", repeat: 1}\n"  // 5: unknown key
        "  move_to: {send: \"MOV {target:%.3f}\"}\n"
        "  stop: {send: \"STP\"}\n"
        "  twirl: {send: \"TWL\"}\n";  // 8: unknown operation
    DiagnosticSink sink;
    const auto p = parse_protocol(text, "t.yaml", sink);
    EXPECT_FALSE(p.has_value());
    bool type = false;
    bool unknown = false;
    bool op = false;
    for (const auto& d : sink.diagnostics()) {
        type = type || (d.field == "operations.status.reply" && d.where.line == 4);
        unknown = unknown || (d.field == "operations.position.repeat" && d.where.line == 5 &&
                              d.message == "unknown key");
        op = op || (d.field == "operations.twirl" && d.where.line == 8);
    }
    EXPECT_TRUE(type);
    EXPECT_TRUE(unknown);
    EXPECT_TRUE(op);
    // A missing required operation and a bad checksum format are named too.
    DiagnosticSink s2;
    EXPECT_FALSE(parse_protocol("name: y\nchecksum: {type: crc16, format: \"*%02X\"}\n"
                                "operations:\n  identify: {send: \"I\"}\n",
                                "u.yaml", s2)
                     .has_value());
    bool format = false;
    bool status = false;
    for (const auto& d : s2.diagnostics()) {
        format = format || (d.field == "checksum.format" && d.where.line == 2);
        status = status || d.field == "operations.status";
    }
    EXPECT_TRUE(format);
    EXPECT_TRUE(status);
}

TEST(StreamProtocolFile, LimitsAreRefused) {
    std::string steps = "name: z\noperations:\n  identify:\n";
    for (std::size_t i = 0; i <= kMaxSteps; ++i) {
        steps += "    - {send: \"I\"}\n";
    }
    DiagnosticSink sink;
    EXPECT_FALSE(parse_protocol(steps, "z.yaml", sink).has_value());
    bool many = false;
    for (const auto& d : sink.diagnostics()) {
        many = many || d.message.find("more than 8 steps") != std::string::npos;
    }
    EXPECT_TRUE(many);
    EXPECT_FALSE(compile_command(std::string(kMaxTemplateBytes + 1, 'A')).ok());
    // A checksum format over 32 bytes (found by the fuzzer: "*%02X" and 105 letters did not
    // fit the 64-byte buffer it is written into, so no checksum was written or checked).
    const std::string ops =
        "operations:\n"
        "  identify: {send: \"IDN?\", reply: \"IDN {m:rest}\"}\n"
        "  status: {send: \"STA?\", reply: \"STA {status:x}\"}\n"
        "  position: {send: \"POS?\", reply: \"POS {position:f}\"}\n"
        "  move_to: {send: \"MOV {target:%.3f}\"}\n"
        "  stop: {send: \"STP\"}\n";
    const auto with_format = [&](const std::string& format) {
        DiagnosticSink s;
        const auto p = parse_protocol(
            "name: c\nchecksum: {type: xor, format: \"" + format + "\"}\n" + ops, "c.yaml", s);
        return std::pair{p.has_value(),
                         s.diagnostics().empty() ? std::string{} : s.diagnostics()[0].describe()};
    };
    EXPECT_TRUE(with_format("*%02X" + std::string(27, 'O')).first);  // 32 bytes
    const auto [ok, why] = with_format("*%02X" + std::string(28, 'O'));
    EXPECT_FALSE(ok);
    EXPECT_NE(why.find("c.yaml:2:"), std::string::npos) << why;
    EXPECT_NE(why.find("at most 32 bytes"), std::string::npos) << why;
}

}  // namespace
}  // namespace gyrocal::drivers::stream
