#include "gyrocal/api/protocol/register_map.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "temp_file.hpp"

namespace gyrocal::protocol {
namespace {

// Parses and expects an InputError; returns its diagnostics, one describe() per element.
std::vector<std::string> errors_of(std::string_view yaml) {
    try {
        (void)parse_register_map(yaml, "map.yaml");
    } catch (const InputError& e) {
        std::vector<std::string> out;
        for (const auto& d : e.diagnostics()) {
            out.push_back(d.describe());
        }
        return out;
    }
    ADD_FAILURE() << "expected an InputError for:\n" << yaml;
    return {};
}

bool contains(const std::vector<std::string>& lines, std::string_view prefix,
              std::string_view fragment) {
    for (const auto& l : lines) {
        if (l.starts_with(prefix) && l.find(fragment) != std::string::npos) {
            return true;
        }
    }
    return false;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& l : lines) {
        text += l + "\n";
    }
    return text;
}

RegisterField field(RegisterType type, WordOrder order = WordOrder::big, double scale = 1.0) {
    RegisterField f;
    f.name = "f";
    f.type = type;
    f.order = order;
    f.scale = scale;
    return f;
}

std::vector<std::uint16_t> encode(const RegisterField& f, double value) {
    std::vector<std::uint16_t> words(word_count(f.type), 0xAAAA);
    const auto r = encode_field(f, value, words);
    EXPECT_TRUE(r.ok()) << r.error().describe();
    return words;
}

using Words = std::vector<std::uint16_t>;

// ---- names and sizes ----

TEST(RegisterType, WordCountsAndNames) {
    EXPECT_EQ(word_count(RegisterType::int16), 1U);
    EXPECT_EQ(word_count(RegisterType::uint16), 1U);
    EXPECT_EQ(word_count(RegisterType::int32), 2U);
    EXPECT_EQ(word_count(RegisterType::uint32), 2U);
    EXPECT_EQ(word_count(RegisterType::float32), 2U);
    EXPECT_EQ(word_count(RegisterType::float64), 4U);
    for (const char* name : {"int16", "uint16", "int32", "uint32", "float32", "float64"}) {
        const auto t = parse_register_type(name);
        ASSERT_TRUE(t.has_value()) << name;
        EXPECT_EQ(to_string(*t), name);
    }
    EXPECT_FALSE(parse_register_type("int8").has_value());
    EXPECT_FALSE(parse_register_type("Float64").has_value());
    EXPECT_EQ(parse_word_order("little"), WordOrder::little);
    EXPECT_EQ(to_string(WordOrder::big), "big");
    EXPECT_FALSE(parse_word_order("middle").has_value());
}

// ---- the value codec: golden words worked out by hand ----

TEST(RegisterCodec, Float64BothWordOrders) {
    // 60 = 1.875 × 2^5: exponent 1023 + 5 = 1028 = 0x404, fraction .875 = .111b -> 0xE000…,
    // so the bits are 0x404E000000000000.
    EXPECT_EQ(encode(field(RegisterType::float64), 60.0), (Words{0x404E, 0x0000, 0x0000, 0x0000}));
    EXPECT_EQ(encode(field(RegisterType::float64, WordOrder::little), 60.0),
              (Words{0x0000, 0x0000, 0x0000, 0x404E}));
    const Words big{0x404E, 0, 0, 0};
    const Words little{0, 0, 0, 0x404E};
    EXPECT_EQ(decode_field(field(RegisterType::float64), big), 60.0);
    EXPECT_EQ(decode_field(field(RegisterType::float64, WordOrder::little), little), 60.0);
    // Read in the wrong order, 0x000000000000404E is a tiny subnormal, not 60.
    EXPECT_LT(decode_field(field(RegisterType::float64), little), 1e-300);
}

TEST(RegisterCodec, Float64WordsAreDistinguishable) {
    // Four different words show each lands in its place. Bits 0x3FF0000100020003: sign 0,
    // exponent 0x3FF (2^0), 52-bit fraction 0x0000100020003, so the value is
    // 1 + 0x000100020003 × 2^-52, exact in a double.
    const double v = 1.0 + static_cast<double>(0x000100020003ULL) * std::ldexp(1.0, -52);
    EXPECT_EQ(encode(field(RegisterType::float64), v), (Words{0x3FF0, 0x0001, 0x0002, 0x0003}));
    EXPECT_EQ(encode(field(RegisterType::float64, WordOrder::little), v),
              (Words{0x0003, 0x0002, 0x0001, 0x3FF0}));
}

TEST(RegisterCodec, Float32) {
    // 1.5 = 1.1b × 2^0: exponent 127 = 0x7F, fraction .1b -> 0x3FC00000.
    EXPECT_EQ(encode(field(RegisterType::float32), 1.5), (Words{0x3FC0, 0x0000}));
    EXPECT_EQ(encode(field(RegisterType::float32, WordOrder::little), 1.5),
              (Words{0x0000, 0x3FC0}));
    // -2.5 = -1.01b × 2^1: sign 1, exponent 128 = 0x80, fraction .01b -> 0xC0200000.
    EXPECT_EQ(encode(field(RegisterType::float32), -2.5), (Words{0xC020, 0x0000}));
    const Words w{0xC020, 0x0000};
    EXPECT_EQ(decode_field(field(RegisterType::float32), w), -2.5);
}

TEST(RegisterCodec, Int32TwosComplement) {
    // -2 = 0xFFFFFFFE: high word 0xFFFF, low word 0xFFFE.
    EXPECT_EQ(encode(field(RegisterType::int32), -2.0), (Words{0xFFFF, 0xFFFE}));
    EXPECT_EQ(encode(field(RegisterType::int32, WordOrder::little), -2.0), (Words{0xFFFE, 0xFFFF}));
    const Words w{0xFFFF, 0xFFFE};
    EXPECT_EQ(decode_field(field(RegisterType::int32), w), -2.0);
    // The extremes: 2^31 - 1 = 0x7FFFFFFF and -2^31 = 0x80000000.
    EXPECT_EQ(encode(field(RegisterType::int32), 2147483647.0), (Words{0x7FFF, 0xFFFF}));
    EXPECT_EQ(encode(field(RegisterType::int32), -2147483648.0), (Words{0x8000, 0x0000}));
}

TEST(RegisterCodec, ScaledInt32) {
    // scale 0.001: 123.456 -> raw 123456 = 0x0001E240 (1 × 65536 + 0xE240 = 65536 + 57920).
    const auto f = field(RegisterType::int32, WordOrder::big, 0.001);
    EXPECT_EQ(encode(f, 123.456), (Words{0x0001, 0xE240}));
    // -123456 = 2^32 - 123456 = 4294843840 = 0xFFFE1DC0.
    EXPECT_EQ(encode(f, -123.456), (Words{0xFFFE, 0x1DC0}));
    const Words w{0x0001, 0xE240};
    EXPECT_DOUBLE_EQ(decode_field(f, w), 123.456);
    // 123.4564 / 0.001 = 123456.4 rounds to 123456; 123.4566 -> 123456.6 rounds to 123457.
    EXPECT_EQ(encode(f, 123.4564), (Words{0x0001, 0xE240}));
    EXPECT_EQ(encode(f, 123.4566), (Words{0x0001, 0xE241}));
}

TEST(RegisterCodec, SixteenBitTypes) {
    EXPECT_EQ(encode(field(RegisterType::int16), -2.0), (Words{0xFFFE}));
    EXPECT_EQ(encode(field(RegisterType::int16), 32767.0), (Words{0x7FFF}));
    EXPECT_EQ(encode(field(RegisterType::int16), -32768.0), (Words{0x8000}));
    EXPECT_EQ(encode(field(RegisterType::uint16), 65535.0), (Words{0xFFFF}));
    // 65535.4 rounds down into range; -0.4 rounds to (negative) zero, which is 0.
    EXPECT_EQ(encode(field(RegisterType::uint16), 65535.4), (Words{0xFFFF}));
    EXPECT_EQ(encode(field(RegisterType::uint16), -0.4), (Words{0x0000}));
    const Words neg{0x8000};
    EXPECT_EQ(decode_field(field(RegisterType::int16), neg), -32768.0);
    EXPECT_EQ(decode_field(field(RegisterType::uint16), neg), 32768.0);
    // scale 0.5: 3.0 -> raw 6; a negative scale flips the sign: 5 / -1 = -5 = 0xFFFB.
    EXPECT_EQ(encode(field(RegisterType::uint16, WordOrder::big, 0.5), 3.0), (Words{6}));
    EXPECT_EQ(encode(field(RegisterType::int16, WordOrder::big, -1.0), 5.0), (Words{0xFFFB}));
    // Word order does not matter for a single word.
    EXPECT_EQ(encode(field(RegisterType::uint16, WordOrder::little), 0x1234), (Words{0x1234}));
}

TEST(RegisterCodec, Uint32) {
    // 2^32 - 1 = 0xFFFFFFFF; 0x00012345 = 74565.
    EXPECT_EQ(encode(field(RegisterType::uint32), 4294967295.0), (Words{0xFFFF, 0xFFFF}));
    EXPECT_EQ(encode(field(RegisterType::uint32, WordOrder::little), 74565.0),
              (Words{0x2345, 0x0001}));
    const Words w{0xFFFF, 0xFFFE};
    EXPECT_EQ(decode_field(field(RegisterType::uint32), w), 4294967294.0);
}

TEST(RegisterCodec, RefusesValuesThatDoNotFit) {
    const auto fails = [](const RegisterField& f, double value) {
        std::vector<std::uint16_t> words(word_count(f.type), 0xAAAA);
        const auto r = encode_field(f, value, words);
        EXPECT_FALSE(r.ok()) << to_string(f.type) << " " << value;
        if (!r.ok()) {
            EXPECT_EQ(r.error().code, Errc::protocol);
        }
        // A refused value leaves the words alone.
        EXPECT_EQ(words, std::vector<std::uint16_t>(word_count(f.type), 0xAAAA));
    };
    fails(field(RegisterType::int16), 32768.0);
    fails(field(RegisterType::int16), -32769.0);
    fails(field(RegisterType::uint16), -1.0);
    fails(field(RegisterType::uint16), -0.6);     // rounds to -1
    fails(field(RegisterType::uint16), 65535.5);  // rounds (half away from zero) to 65536
    fails(field(RegisterType::int32), 2147483648.0);
    fails(field(RegisterType::uint32), 4294967296.0);
    // scale 0.001: 40 000 / 0.001 = 4e7, beyond int16.
    fails(field(RegisterType::int16, WordOrder::big, 0.001), 40000.0);
    fails(field(RegisterType::float32), 1e39);  // FLT_MAX is about 3.4e38
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (const auto t : {RegisterType::int16, RegisterType::uint32, RegisterType::float32,
                         RegisterType::float64}) {
        fails(field(t), nan);
        fails(field(t), inf);
    }
    // 1e308 / 0.1 = 1e309 overflows to infinity.
    fails(field(RegisterType::float64, WordOrder::big, 0.1), 1e308);
}

TEST(RegisterCodec, WrongNumberOfWords) {
    std::array<std::uint16_t, 2> two{};
    const auto r = encode_field(field(RegisterType::float64), 1.0, two);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::protocol);
    const std::array<std::uint16_t, 3> three{};
    EXPECT_THROW((void)decode_field(field(RegisterType::float64), three), std::invalid_argument);
}

// ---- the map ----

constexpr std::string_view kGoodMap = R"(name: gyrocal-sim turntable
description: a test map
registers:
  - { name: status, address: 0, type: uint16, access: ro, description: "bit 0 ready" }
  - name: position_deg
    address: 2
    type: float64
    order: little
    scale: 1.0
    unit: deg
  - { name: target_deg, address: 0x10, type: int32, scale: 0.001, access: rw, unit: deg }
  - { name: rate_deg_s, address: 6, type: float32 }
)";

TEST(RegisterMap, ParsesEveryKey) {
    const RegisterMap map = parse_register_map(kGoodMap, "map.yaml");
    EXPECT_EQ(map.name, "gyrocal-sim turntable");
    ASSERT_EQ(map.fields.size(), 4U);

    const auto& status = map.fields[0];
    EXPECT_EQ(status.name, "status");
    EXPECT_EQ(status.address, 0);
    EXPECT_EQ(status.type, RegisterType::uint16);
    EXPECT_EQ(status.order, WordOrder::big);  // the default
    EXPECT_EQ(status.scale, 1.0);
    EXPECT_FALSE(status.writable);
    EXPECT_EQ(status.description, "bit 0 ready");
    // Line 4, the flow mapping's '{' after "  - " is column 5.
    EXPECT_EQ(status.where.describe(), "map.yaml:4:5");

    const auto& position = map.at("position_deg");
    EXPECT_EQ(position.address, 2);
    EXPECT_EQ(position.type, RegisterType::float64);
    EXPECT_EQ(position.order, WordOrder::little);
    EXPECT_EQ(position.unit, "deg");
    // Line 5, the block mapping starts at its first key, column 5.
    EXPECT_EQ(position.where.describe(), "map.yaml:5:5");

    const auto& target = map.at("target_deg");
    EXPECT_EQ(target.address, 16);  // 0x10
    EXPECT_EQ(target.type, RegisterType::int32);
    EXPECT_EQ(target.scale, 0.001);
    EXPECT_TRUE(target.writable);

    const auto& rate = map.at("rate_deg_s");
    EXPECT_FALSE(rate.writable);  // access defaults to ro
    EXPECT_TRUE(rate.unit.empty());
}

TEST(RegisterMap, FindAtAndAddressSpan) {
    const RegisterMap map = parse_register_map(kGoodMap, "map.yaml");
    EXPECT_EQ(map.find("nope"), nullptr);
    ASSERT_NE(map.find("status"), nullptr);
    EXPECT_EQ(map.find("status")->address, 0);
    try {
        (void)map.at("nope");
        ADD_FAILURE() << "expected std::out_of_range";
    } catch (const std::out_of_range& e) {
        EXPECT_NE(std::string{e.what()}.find("'nope'"), std::string::npos) << e.what();
    }
    // status 0, position 2-5, rate 6-7, target 16-17: [0, 18).
    EXPECT_EQ(map.lowest_address(), 0);
    EXPECT_EQ(map.end_address(), 18);

    RegisterMap sparse;
    RegisterField a = field(RegisterType::int32);  // 10-11
    a.address = 10;
    RegisterField b = field(RegisterType::float64);  // 4-7
    b.address = 4;
    sparse.fields = {a, b};
    EXPECT_EQ(sparse.lowest_address(), 4);
    EXPECT_EQ(sparse.end_address(), 12);
    EXPECT_EQ(RegisterMap{}.lowest_address(), 0);
    EXPECT_EQ(RegisterMap{}.end_address(), 0);
}

TEST(RegisterMap, LoadedFieldsDriveTheCodec) {
    const RegisterMap map = parse_register_map(kGoodMap, "map.yaml");
    // position_deg is float64 little: 60.0 = 0x404E000000000000 with the low word first.
    EXPECT_EQ(encode(map.at("position_deg"), 60.0), (Words{0x0000, 0x0000, 0x0000, 0x404E}));
    // target_deg is int32 × 0.001: -2.0 -> raw -2000 = 0xFFFFF830.
    EXPECT_EQ(encode(map.at("target_deg"), -2.0), (Words{0xFFFF, 0xF830}));
}

TEST(RegisterMap, HighestAddresses) {
    // The last word of a field may be register 65535 but not beyond: a uint16 at 65535, and a
    // float64 at 65532 (registers 65532-65535) fit; a float64 at 65533 would end at 65536.
    auto map = parse_register_map(
        "name: top\nregisters:\n  - { name: a, address: 65535, type: uint16 }\n", "top.yaml");
    EXPECT_EQ(map.lowest_address(), 65535);
    EXPECT_EQ(map.end_address(), 65536);
    map = parse_register_map(
        "name: top\nregisters:\n  - { name: b, address: 65532, type: float64 }\n", "top.yaml");
    EXPECT_EQ(map.lowest_address(), 65532);
    EXPECT_EQ(map.end_address(), 65536);
}

TEST(RegisterMap, EveryEntryErrorAtItsLineAndColumn) {
    // Columns counted by hand: in "    type: int8" the value starts at column 11 (four
    // spaces, "type:" in 5-9, a space in 10); "    address: " puts its value at 14, "scale: "
    // and "order: " at 12, "access: " at 13. A missing key is reported at the entry, whose
    // block mapping starts at its first key, column 5.
    const auto errors = errors_of(R"(name: bad map
registers:
  - name: a
    address: 0
    type: int8
  - name: b
    address: -1
    type: uint16
  - name: c
    address: 1.5
    type: uint16
  - name: d
    address: 65533
    type: float64
  - name: e
    address: 3
    type: uint16
    scale: 0
  - name: f
    address: 4
    type: uint16
    order: middle
    access: wo
    colour: red
  - address: 5
    type: uint16
  - name: g
    type: uint16
  - name: h
    address: 7
  - name: i
    address: 8
    type: uint16
    scale: .inf
  - name: j
    address: 0x
    type: uint16
)");
    const std::string all = joined(errors);
    EXPECT_TRUE(contains(errors, "map.yaml:5:11: a: ", "unknown type 'int8'")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:7:14: b: ", "negative")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:10:14: c: ", "expected an integer, got '1.5'")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:13:14: d: ", "beyond register 65535")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:18:12: e: ", "scale")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:22:12: f: ", "unknown order 'middle'")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:23:13: f: ", "unknown access 'wo'")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:24:5: f: ", "unknown key 'colour'")) << all;
    // The entry without a name is named by its index (0-based: the seventh entry is [6]).
    EXPECT_TRUE(contains(errors, "map.yaml:25:5: registers[6]: ", "missing 'name'")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:27:5: g: ", "missing 'address'")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:29:5: h: ", "missing 'type'")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:34:12: i: ", "scale")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:36:14: j: ", "expected an integer")) << all;
    EXPECT_EQ(errors.size(), 13U) << all;
    // Reported top to bottom, whatever order the checks run in.
    ASSERT_FALSE(errors.empty());
    EXPECT_TRUE(errors.front().starts_with("map.yaml:5:11: ")) << all;
    EXPECT_TRUE(errors.back().starts_with("map.yaml:36:14: ")) << all;
}

// Found by fuzz_register_map (tests/fuzz/corpus/register_map/crash-address-int64-max.yaml):
// address + words overflowed int64 for the largest addresses, so the range check wrapped and
// the field was kept at address -1 (static_cast<int> of 2^63 - 1).
TEST(RegisterMap, AddressNearInt64MaxIsBeyondTheLastRegister) {
    // "  - { name: a, address: " is 24 characters: the value starts at column 25.
    for (const char* address : {"0x7FFFFFFFFFFFFFFF", "9223372036854775806"}) {
        const std::string yaml = std::string{"name: m\nregisters:\n  - { name: a, address: "} +
                                 address + ", type: float64 }\n";
        const auto errors = errors_of(yaml);
        const std::string all = joined(errors);
        ASSERT_EQ(errors.size(), 1U) << all;
        EXPECT_TRUE(contains(errors, "map.yaml:3:25: a: ", "beyond register 65535")) << all;
    }
}

TEST(RegisterMap, DuplicateAndOverlapNameBothFields) {
    // a is int32 at 0 (registers 0-1); b at 1 overlaps it; the second a is a duplicate. Each
    // flow entry starts at column 5 ("  - " then '{').
    const auto errors = errors_of(R"(name: m
registers:
  - { name: a, address: 0, type: int32 }
  - { name: b, address: 1, type: uint16 }
  - { name: a, address: 9, type: uint16 }
  - { name: c, address: 2, type: float64 }
  - { name: d, address: 5, type: uint16 }
)");
    const std::string all = joined(errors);
    EXPECT_TRUE(
        contains(errors, "map.yaml:4:5: b: ", "'b' (register 1) overlaps 'a' (registers 0-1"))
        << all;
    EXPECT_TRUE(contains(errors, "map.yaml:4:5: b: ", "map.yaml:3:5")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:5:5: a: ", "duplicate name")) << all;
    EXPECT_TRUE(contains(errors, "map.yaml:5:5: a: ", "map.yaml:3:5")) << all;
    // c is 2-5; d at 5 overlaps its last word.
    EXPECT_TRUE(contains(errors, "map.yaml:7:5: d: ", "overlaps 'c' (registers 2-5")) << all;
    EXPECT_EQ(errors.size(), 3U) << all;
}

TEST(RegisterMap, TopLevelErrors) {
    // An unknown top-level key is reported at the key, column 1; a missing key at the root
    // mapping, which starts at line 1 column 1.
    auto errors = errors_of("name: m\nword_order: little\nregisters: []\n");
    EXPECT_TRUE(contains(errors, "map.yaml:2:1: word_order: ", "unknown key")) << joined(errors);
    errors = errors_of("name: m\n");
    EXPECT_TRUE(contains(errors, "map.yaml:1:1: registers: ", "missing 'registers'"))
        << joined(errors);
    errors = errors_of("registers: []\n");
    EXPECT_TRUE(contains(errors, "map.yaml:1:1: name: ", "missing 'name'")) << joined(errors);
    // "registers: 5": the value 5 is at column 12.
    errors = errors_of("name: m\nregisters: 5\n");
    EXPECT_TRUE(contains(errors, "map.yaml:2:12: registers: ", "sequence")) << joined(errors);
    // A sequence entry that is not a mapping: "  - 42", the 42 at column 5.
    errors = errors_of("name: m\nregisters:\n  - 42\n");
    EXPECT_TRUE(contains(errors, "map.yaml:3:5: registers[0]: ", "mapping")) << joined(errors);
    // Not a mapping at all.
    errors = errors_of("- a\n- b\n");
    EXPECT_TRUE(contains(errors, "map.yaml:1:1: ", "mapping")) << joined(errors);
}

TEST(RegisterMap, YamlSyntaxErrorAtItsMark) {
    // Line 3 closes its flow mapping with ']': in "  - { name: a, address: 0 ]" the ']' is
    // column 27 (2 spaces, "- " to 4, '{' 5, " name: a," 6-14, " address: 0" 15-25, ' ' 26).
    const auto errors = errors_of("name: m\nregisters:\n  - { name: a, address: 0 ]\n");
    ASSERT_EQ(errors.size(), 1U);
    EXPECT_TRUE(errors[0].starts_with("map.yaml:3:27: YAML syntax: ")) << errors[0];
}

TEST(RegisterMap, LoadsAFileAndNamesItInErrors) {
    const test::TempDir dir;
    const auto good = dir.write("good.yaml", kGoodMap);
    const auto map = load_register_map(good);
    EXPECT_EQ(map.fields.size(), 4U);
    EXPECT_EQ(map.fields[0].where.file, good.string());

    const auto bad = dir.write("bad.yaml", "name: m\nregisters:\n  - { name: a }\n");
    try {
        (void)load_register_map(bad);
        ADD_FAILURE() << "expected an InputError";
    } catch (const InputError& e) {
        ASSERT_FALSE(e.diagnostics().empty());
        EXPECT_EQ(e.diagnostics()[0].where.file, bad.string());
        EXPECT_EQ(e.diagnostics()[0].where.line, 3);
    }

    const auto missing = dir.path() / "missing.yaml";
    try {
        (void)load_register_map(missing);
        ADD_FAILURE() << "expected an InputError";
    } catch (const InputError& e) {
        ASSERT_EQ(e.diagnostics().size(), 1U);
        EXPECT_EQ(e.diagnostics()[0].where.file, missing.string());
        EXPECT_NE(e.diagnostics()[0].message.find("cannot open"), std::string::npos);
    }
}

// ---- Modbus RTU CRC ----

TEST(ModbusCrc, CheckValueAndAKnownRequest) {
    // The catalogue check value of CRC-16/MODBUS over ASCII "123456789".
    const std::string check = "123456789";
    EXPECT_EQ(
        crc16_modbus(std::span(reinterpret_cast<const std::uint8_t*>(check.data()), check.size())),
        0x4B37);
    // Read 10 holding registers from slave 1 at 0: 01 03 00 00 00 0A, whose CRC is sent as
    // C5 CD (the example of the Modbus RTU tutorials), i.e. the value 0xCDC5.
    const std::array<std::uint8_t, 6> request{0x01, 0x03, 0x00, 0x00, 0x00, 0x0A};
    EXPECT_EQ(crc16_modbus(request), 0xCDC5);
    // No bytes: the initial value.
    EXPECT_EQ(crc16_modbus({}), 0xFFFF);
}

}  // namespace
}  // namespace gyrocal::protocol
