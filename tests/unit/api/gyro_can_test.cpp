#include "gyrocal/api/protocol/gyro_can.hpp"

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace gyrocal::protocol {
namespace {

using Data = std::array<std::uint8_t, 8>;

// ---- the layout file ----

std::vector<std::string> errors_of(std::string_view yaml) {
    try {
        (void)parse_gyro_can_layout(yaml, "can.yaml");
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

std::string joined(const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& l : lines) {
        text += l + "\n";
    }
    return text;
}

TEST(GyroCanLayout, Defaults) {
    const GyroCanLayout d;
    EXPECT_EQ(d.sample_id, 0x181U);
    EXPECT_EQ(d.angle_id, 0x281U);
    EXPECT_EQ(d.sync_id, 0x080U);
    EXPECT_EQ(d.command_id, 0x601U);
    EXPECT_EQ(d.reply_id, 0x581U);
    EXPECT_EQ(d.heartbeat_id, 0x701U);
    EXPECT_EQ(d.counter_bits, 32);
}

TEST(GyroCanLayout, TheShippedFileIsTheDefaultLayout) {
    const auto layout =
        load_gyro_can_layout(std::string{GYROCAL_SOURCE_DIR} + "/config/protocols/gyro-can.yaml");
    GyroCanLayout expected;
    expected.sample_id = 0x181;
    expected.angle_id = 0x281;
    expected.sync_id = 0x080;
    expected.command_id = 0x601;
    expected.reply_id = 0x581;
    expected.heartbeat_id = 0x701;
    expected.counter_bits = 32;
    EXPECT_EQ(layout, expected);
}

TEST(GyroCanLayout, AbsentKeysKeepTheirDefaults) {
    // Hex and decimal both parse: 645 = 2×256 + 8×16 + 5 = 0x285.
    const auto layout =
        parse_gyro_can_layout("sample_id: 0x185\nangle_id: 645\ncounter_bits: 16\n", "can.yaml");
    EXPECT_EQ(layout.sample_id, 0x185U);
    EXPECT_EQ(layout.angle_id, 0x285U);
    EXPECT_EQ(layout.sync_id, 0x080U);
    EXPECT_EQ(layout.counter_bits, 16);
    // An empty mapping is the default layout.
    EXPECT_EQ(parse_gyro_can_layout("{}", "can.yaml"), GyroCanLayout{});
}

TEST(GyroCanLayout, ErrorsAtLineAndColumn) {
    // Columns by hand: "sample_id: " is 11 characters, so its value is at column 12;
    // "sync_id: " puts it at 10, "counter_bits: " at 15, "reply_id: " at 11,
    // "heartbeat_id: " at 15; an unknown key is reported at the key, column 1.
    const auto errors = errors_of(R"(sample_id: 0x800
sync_id: abc
counter_bits: 24
bitrate: 500000
reply_id: -1
heartbeat_id: 0x70G
)");
    const std::string all = joined(errors);
    ASSERT_EQ(errors.size(), 6U) << all;
    EXPECT_EQ(errors[0], "can.yaml:1:12: sample_id: a standard CAN id is in [0, 0x7FF], got 0x800");
    EXPECT_EQ(errors[1], "can.yaml:2:10: sync_id: expected an integer, got 'abc'");
    EXPECT_EQ(errors[2], "can.yaml:3:15: counter_bits: must be 16 or 32, got 24");
    EXPECT_TRUE(errors[3].starts_with("can.yaml:4:1: bitrate: unknown key 'bitrate'")) << all;
    EXPECT_EQ(errors[4], "can.yaml:5:11: reply_id: a standard CAN id is in [0, 0x7FF], got -1");
    EXPECT_EQ(errors[5], "can.yaml:6:15: heartbeat_id: expected an integer, got '0x70G'");
}

TEST(GyroCanLayout, IdsMustBeDistinct) {
    // Both set in the file: reported at the later one (line 2, "sync_id: " -> column 10),
    // naming the other and where it was set.
    auto errors = errors_of("sample_id: 0x100\nsync_id: 0x100\n");
    ASSERT_EQ(errors.size(), 1U) << joined(errors);
    EXPECT_EQ(errors[0],
              "can.yaml:2:10: sync_id: id 0x100 is also sample_id's (set at can.yaml:1:12); ids "
              "must be distinct");
    // The same, with the later key earlier in the struct's order.
    errors = errors_of("sync_id: 0x100\nsample_id: 0x100\n");
    ASSERT_EQ(errors.size(), 1U) << joined(errors);
    EXPECT_TRUE(errors[0].starts_with("can.yaml:2:12: sample_id: id 0x100 is also sync_id's"))
        << errors[0];
    // Clashing with a default: "angle_id: " puts the value at column 11.
    errors = errors_of("angle_id: 0x181\n");
    ASSERT_EQ(errors.size(), 1U) << joined(errors);
    EXPECT_EQ(errors[0],
              "can.yaml:1:11: angle_id: id 0x181 is also sample_id's (by default); ids must be "
              "distinct");
}

TEST(GyroCanLayout, SyntaxErrorsAndMissingFiles) {
    // A second ':' on line 2: "angle_id:" is columns 1-9, " 0x281" 10-15, ':' 16.
    const auto errors = errors_of("sample_id: 0x181\nangle_id: 0x281: 0x282\n");
    ASSERT_EQ(errors.size(), 1U);
    EXPECT_TRUE(errors[0].starts_with("can.yaml:2:16: ")) << errors[0];
    EXPECT_NE(errors[0].find("YAML syntax"), std::string::npos) << errors[0];
    EXPECT_EQ(errors_of("- 1\n- 2\n").size(), 1U);
    EXPECT_THROW((void)load_gyro_can_layout("/nonexistent/gyro-can.yaml"), InputError);
}

// ---- sample frames ----

TEST(GyroCanSample, GoldenFrames) {
    const GyroCanLayout layout;
    GyroSampleWire s;
    s.counter = 0x12345678;
    s.sequence = 0x2A;
    s.status = kStatusLatched | kStatusStreaming;  // 0x03
    s.trigger_id = 0xBEEF;
    // 360 degrees = 360 000 000 000 ndeg = 0x53D1AC1000 (83 × 2^32 + 0xD1AC1000 =
    // 356 482 285 568 + 3 517 714 432).
    s.angle_ndeg = 360'000'000'000;
    const auto r = encode_sample(layout, s);
    ASSERT_TRUE(r.ok()) << r.error().describe();
    const auto& [a, b] = r.value();
    EXPECT_EQ(a.id, 0x181U);
    EXPECT_EQ(a.len, 8);
    EXPECT_EQ(a.data, (Data{0x78, 0x56, 0x34, 0x12, 0x2A, 0x03, 0xEF, 0xBE}));
    EXPECT_EQ(b.id, 0x281U);
    EXPECT_EQ(b.len, 8);
    EXPECT_EQ(b.data, (Data{0x00, 0x10, 0xAC, 0xD1, 0x53, 0x00, 0x00, 0x2A}));

    const auto back = decode_sample(layout, a, b);
    ASSERT_TRUE(back.ok()) << back.error().describe();
    EXPECT_EQ(back.value(), s);
}

TEST(GyroCanSample, NegativeAnglesAndTheLimitsOf56Bits) {
    const GyroCanLayout layout;
    const auto angle_bytes = [&](std::int64_t ndeg) {
        GyroSampleWire s;
        s.sequence = 7;
        s.angle_ndeg = ndeg;
        const auto r = encode_sample(layout, s);
        EXPECT_TRUE(r.ok()) << ndeg;
        if (!r.ok()) {
            return Data{};
        }
        const auto back = decode_sample(layout, r.value().first, r.value().second);
        EXPECT_TRUE(back.ok());
        if (back.ok()) {
            EXPECT_EQ(back.value().angle_ndeg, ndeg);
        }
        return r.value().second.data;
    };
    // -1: all 56 bits set.
    EXPECT_EQ(angle_bytes(-1), (Data{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 7}));
    // -1.5 degrees: 1 500 000 000 = 0x59682F00 (0x5968 × 65536 + 0x2F00); negated,
    // ~0x59682F00 + 1 = 0xA697D100, with ones above: 00 D1 97 A6 FF FF FF.
    EXPECT_EQ(angle_bytes(-1'500'000'000), (Data{0x00, 0xD1, 0x97, 0xA6, 0xFF, 0xFF, 0xFF, 7}));
    // 2^55 - 1 = 0x7FFFFFFFFFFFFF and -2^55 = 0x80000000000000 in 56 bits.
    EXPECT_EQ(angle_bytes(kMaxAngleNdeg), (Data{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F, 7}));
    EXPECT_EQ(angle_bytes(kMinAngleNdeg), (Data{0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 7}));
    EXPECT_EQ(kMaxAngleNdeg, 36028797018963967);  // 2^55 = 36 028 797 018 963 968

    for (const std::int64_t beyond : {kMaxAngleNdeg + 1, kMinAngleNdeg - 1}) {
        GyroSampleWire s;
        s.angle_ndeg = beyond;
        const auto r = encode_sample(layout, s);
        ASSERT_FALSE(r.ok()) << beyond;
        EXPECT_EQ(r.error().code, Errc::protocol);
    }
}

TEST(GyroCanSample, SixteenBitCounter) {
    GyroCanLayout layout;
    layout.counter_bits = 16;
    GyroSampleWire s;
    s.counter = 0x12345678;  // only 0x5678 is sent
    const auto r = encode_sample(layout, s);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().first.data, (Data{0x78, 0x56, 0x00, 0x00, 0, 0, 0, 0}));
    auto a = r.value().first;
    a.data[2] = 0xFF;  // bits above 16 are not meaningful and are dropped
    const auto back = decode_sample(layout, a, r.value().second);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back.value().counter, 0x5678U);
}

TEST(GyroCanSample, RejectsMismatchedFrames) {
    const GyroCanLayout layout;
    GyroSampleWire s;
    s.sequence = 5;
    const auto r = encode_sample(layout, s);
    ASSERT_TRUE(r.ok());
    const auto [a, b] = r.value();
    const auto fails = [&](const CanFrame& fa, const CanFrame& fb, std::string_view fragment) {
        const auto d = decode_sample(layout, fa, fb);
        ASSERT_FALSE(d.ok()) << fragment;
        EXPECT_EQ(d.error().code, Errc::protocol);
        EXPECT_NE(d.error().message.find(fragment), std::string::npos) << d.error().message;
    };
    fails(b, a, "expected id 0x181");  // swapped
    auto wrong = b;
    wrong.id = 0x282;
    fails(a, wrong, "expected id 0x281");
    wrong = a;
    wrong.id = kCanEffFlag | 0x181U;  // an extended frame with the same low bits is not ours
    fails(wrong, b, "expected id 0x181");
    wrong = a;
    wrong.len = 7;
    fails(wrong, b, "len 8");
    wrong = b;
    wrong.len = 6;
    fails(a, wrong, "len 8");
    wrong = b;
    wrong.data[7] = 6;
    fails(a, wrong, "sequence 5 and 6");
}

// ---- commands, replies, sync, heartbeat ----

TEST(GyroCanCommand, GoldenFrames) {
    const GyroCanLayout layout;
    auto f = encode_command(layout, GyroCommand::zero);
    EXPECT_EQ(f.id, 0x601U);
    EXPECT_EQ(f.len, 1);
    EXPECT_EQ(f.data, (Data{0x01}));
    // 1000 Hz = 0x03E8: E8 03.
    f = encode_command(layout, GyroCommand::stream_start, 1000);
    EXPECT_EQ(f.len, 3);
    EXPECT_EQ(f.data, (Data{0x02, 0xE8, 0x03}));
    f = encode_command(layout, GyroCommand::stream_stop, 1000);  // the argument is ignored
    EXPECT_EQ(f.len, 1);
    EXPECT_EQ(f.data, (Data{0x03}));
    f = encode_command(layout, GyroCommand::status);
    EXPECT_EQ(f.data, (Data{0x04}));
}

TEST(GyroCanCommand, DecodesAndRejects) {
    const GyroCanLayout layout;
    for (const auto c : {GyroCommand::zero, GyroCommand::stream_start, GyroCommand::stream_stop,
                         GyroCommand::status}) {
        const auto r = decode_command(layout, encode_command(layout, c, 250));
        ASSERT_TRUE(r.ok()) << to_string(c);
        EXPECT_EQ(r.value().first, c);
        EXPECT_EQ(r.value().second, c == GyroCommand::stream_start ? 250 : 0);
    }
    const auto fails = [&](CanFrame f) {
        const auto r = decode_command(layout, f);
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, Errc::protocol);
    };
    auto f = encode_command(layout, GyroCommand::zero);
    f.id = 0x602;
    fails(f);
    f = encode_command(layout, GyroCommand::zero);
    f.data[0] = 0x05;  // unknown code
    fails(f);
    f.len = 0;
    fails(f);
    f = encode_command(layout, GyroCommand::stream_start, 100);
    f.len = 2;  // the rate cut short
    fails(f);
    f = encode_command(layout, GyroCommand::zero);
    f.len = 2;
    fails(f);
}

TEST(GyroCanCommand, Replies) {
    const GyroCanLayout layout;
    const auto f = encode_reply(layout, GyroCommand::stream_start, 3);
    EXPECT_EQ(f.id, 0x581U);
    EXPECT_EQ(f.len, 2);
    EXPECT_EQ(f.data, (Data{0x02, 0x03}));
    const auto r = decode_reply(layout, f);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().first, GyroCommand::stream_start);
    EXPECT_EQ(r.value().second, 3);
    auto bad = f;
    bad.id = 0x601;
    EXPECT_FALSE(decode_reply(layout, bad).ok());
    bad = f;
    bad.data[0] = 0x09;
    EXPECT_FALSE(decode_reply(layout, bad).ok());
    bad = f;
    bad.len = 1;
    EXPECT_FALSE(decode_reply(layout, bad).ok());
    // A longer reply is its first two bytes: status 4 answered [4, 0, 0x04].
    auto longer = encode_reply(layout, GyroCommand::status, 0);
    longer.len = 3;
    longer.data[2] = 0x04;
    const auto l = decode_reply(layout, longer);
    ASSERT_TRUE(l.ok());
    EXPECT_EQ(l.value().first, GyroCommand::status);
    EXPECT_EQ(l.value().second, 0);
}

TEST(GyroCanSync, GoldenFrameAndOthersIgnored) {
    const GyroCanLayout layout;
    const auto f = encode_sync(layout, 0x1234);
    EXPECT_EQ(f.id, 0x080U);
    EXPECT_EQ(f.len, 2);
    EXPECT_EQ(f.data, (Data{0x34, 0x12}));
    EXPECT_EQ(decode_sync(layout, f), 0x1234);
    auto other = f;
    other.id = 0x081;
    EXPECT_FALSE(decode_sync(layout, other).has_value());
    other = f;
    other.len = 3;
    EXPECT_FALSE(decode_sync(layout, other).has_value());
}

TEST(GyroCanHeartbeat, GoldenFrame) {
    const GyroCanLayout layout;
    const auto f = encode_heartbeat(layout, kStatusStreaming | kStatusWarmup);  // 0x06
    EXPECT_EQ(f.id, 0x701U);
    EXPECT_EQ(f.len, 1);
    EXPECT_EQ(f.data, (Data{0x06}));
    EXPECT_EQ(decode_heartbeat(layout, f), 0x06);
    EXPECT_FALSE(decode_heartbeat(layout, encode_sync(layout, 1)).has_value());
}

TEST(GyroCanLayout, CustomIdsAreUsed) {
    const auto layout = parse_gyro_can_layout(
        "sample_id: 0x190\nangle_id: 0x290\nsync_id: 0x090\ncommand_id: 0x610\nreply_id: "
        "0x590\nheartbeat_id: 0x710\n",
        "can.yaml");
    EXPECT_EQ(encode_sync(layout, 1).id, 0x090U);
    EXPECT_EQ(encode_command(layout, GyroCommand::zero).id, 0x610U);
    EXPECT_EQ(encode_reply(layout, GyroCommand::zero, 0).id, 0x590U);
    EXPECT_EQ(encode_heartbeat(layout, 0).id, 0x710U);
    const auto r = encode_sample(layout, GyroSampleWire{});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().first.id, 0x190U);
    EXPECT_EQ(r.value().second.id, 0x290U);
    // The default layout does not accept them.
    EXPECT_FALSE(decode_sample(GyroCanLayout{}, r.value().first, r.value().second).ok());
}

// ---- the counter unwrapper ----

TEST(CounterUnwrapper, ThirtyTwoBitsForwardAcrossTheWrap) {
    CounterUnwrapper u(32);
    EXPECT_EQ(u.unwrap(0), 0);
    EXPECT_EQ(u.unwrap(0x40000000U), 1LL << 30);
    EXPECT_EQ(u.unwrap(0x80000000U), 1LL << 31);
    EXPECT_EQ(u.unwrap(0xC0000000U), 3LL << 30);
    // 0xC0000000 -> 0: the difference 2^30 modulo 2^32, so the total passes 2^32.
    EXPECT_EQ(u.unwrap(0x00000000U), 1LL << 32);
    EXPECT_EQ(u.unwrap(0x00000005U), (1LL << 32) + 5);
    // And back down through the wrap: 5 -> 0xFFFFFFFF is -6.
    EXPECT_EQ(u.unwrap(0xFFFFFFFFU), (1LL << 32) - 1);
}

TEST(CounterUnwrapper, ThirtyTwoBitsBackwardFromTheStart) {
    CounterUnwrapper u(32);
    // The first reading is sign-extended: 0xFFFFFFF0 = -16.
    EXPECT_EQ(u.unwrap(0xFFFFFFF0U), -16);
    EXPECT_EQ(u.unwrap(0x00000010U), 16);   // +32 across the wrap
    EXPECT_EQ(u.unwrap(0xFFFFFFF0U), -16);  // -32 back across it
    // The largest backward step, 2^31 - 1: raw 0xFFFFFFF0 - 0x7FFFFFFF = 0x7FFFFFF1; the
    // difference modulo 2^32 is 0x80000001 >= 2^31, so it counts as -0x7FFFFFFF.
    EXPECT_EQ(u.unwrap(0x7FFFFFF1U), -16 - 0x7FFFFFFFLL);
}

TEST(CounterUnwrapper, SixteenBitsBothWays) {
    CounterUnwrapper u(16);
    EXPECT_EQ(u.unwrap(0x1000), 4096);
    EXPECT_EQ(u.unwrap(0x8000), 32768);  // +0x7000 = 28672 < 32768, forward
    EXPECT_EQ(u.unwrap(0xF000), 61440);
    EXPECT_EQ(u.unwrap(0x1000), 69632);  // +0x2000 across the wrap: 65536 + 4096
    EXPECT_EQ(u.unwrap(0xF000), 61440);  // -0x2000 back across it
    // Bits above 16 are ignored: 0x12340001 is 0x0001, +0x1001 = +4097 across the wrap.
    EXPECT_EQ(u.unwrap(0x12340001U), 65537);

    CounterUnwrapper v(16);
    EXPECT_EQ(v.unwrap(0xFFFE), -2);  // sign-extended from 16 bits
    EXPECT_EQ(v.unwrap(0x0001), 1);   // +3
    EXPECT_EQ(v.unwrap(0xFFFF), -1);  // -2
    // Exactly half the range (0x8000) counts as backwards: -1 - 32768.
    EXPECT_EQ(v.unwrap(0x7FFF), -32769);
}

TEST(CounterUnwrapper, ResetStartsOver) {
    CounterUnwrapper u(16);
    EXPECT_EQ(u.unwrap(0xFFF0), -16);
    EXPECT_EQ(u.unwrap(0x0010), 16);
    u.reset();
    EXPECT_EQ(u.unwrap(0x0010), 16);
    EXPECT_EQ(u.unwrap(0x8010), 16 - 32768);  // half the range: backwards
    u.reset();
    EXPECT_EQ(u.unwrap(0x8000), -32768);  // 0x8000 sign-extended
}

TEST(CounterUnwrapper, RejectsOtherWidths) {
    EXPECT_THROW(CounterUnwrapper(24), std::invalid_argument);
    EXPECT_THROW(CounterUnwrapper(0), std::invalid_argument);
    EXPECT_EQ(CounterUnwrapper(32).bits(), 32);
}

}  // namespace
}  // namespace gyrocal::protocol
