#include "gyrocal/api/protocol/can_frame.hpp"

// The kernel's own definition, to check ours against. The header is part of the kernel's
// user-space API and is installed even where the running kernel has no AF_CAN.
#include <gtest/gtest.h>
#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstring>

namespace gyrocal::protocol {
namespace {

// The layout to_wire() writes, checked at compile time against struct can_frame.
static_assert(sizeof(struct can_frame) == kCanFrameSize);
static_assert(offsetof(struct can_frame, can_id) == 0);
static_assert(offsetof(struct can_frame, len) == 4);
static_assert(offsetof(struct can_frame, can_dlc) == 4);
static_assert(offsetof(struct can_frame, __pad) == 5);
static_assert(offsetof(struct can_frame, __res0) == 6);
static_assert(offsetof(struct can_frame, len8_dlc) == 7);
static_assert(offsetof(struct can_frame, data) == 8);
static_assert(sizeof(can_frame::data) == 8);
static_assert(kCanEffFlag == CAN_EFF_FLAG);
static_assert(kCanRtrFlag == CAN_RTR_FLAG);
static_assert(kCanErrFlag == CAN_ERR_FLAG);
static_assert(kCanSffMask == CAN_SFF_MASK);
static_assert(kCanMaxLen == CAN_MAX_DLEN);

using Bytes = std::array<std::uint8_t, kCanFrameSize>;

TEST(CanFrame, GoldenBytes) {
    CanFrame f;
    f.id = 0x181;
    f.len = 3;
    f.data = {0x01, 0x02, 0x03};
    // id 0x181 little-endian: 81 01 00 00; len 3; pad, res0, len8_dlc zero; the data.
    const Bytes expected{0x81, 0x01, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00,
                         0x01, 0x02, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00};
    EXPECT_EQ(to_wire(f), expected);

    // An extended id keeps its flag in the top bit: 0x80000000 | 0x12345678 = 0x92345678.
    CanFrame eff;
    eff.id = kCanEffFlag | 0x12345678U;
    eff.len = 8;
    eff.data = {1, 2, 3, 4, 5, 6, 7, 8};
    const Bytes eff_bytes{0x78, 0x56, 0x34, 0x92, 0x08, 0x00, 0x00, 0x00,
                          0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08};
    EXPECT_EQ(to_wire(eff), eff_bytes);
}

TEST(CanFrame, MatchesTheKernelStructByteForByte) {
    CanFrame f;
    f.id = kCanRtrFlag | 0x7FFU;
    f.len = 5;
    f.data = {0xDE, 0xAD, 0xBE, 0xEF, 0x42};

    struct can_frame k;
    std::memset(&k, 0, sizeof k);
    k.can_id = CAN_RTR_FLAG | 0x7FFU;
    k.len = 5;
    const std::array<std::uint8_t, 5> payload{0xDE, 0xAD, 0xBE, 0xEF, 0x42};
    std::memcpy(k.data, payload.data(), payload.size());
    Bytes kernel{};
    std::memcpy(kernel.data(), &k, sizeof k);
    EXPECT_EQ(to_wire(f), kernel);

    // And what the kernel would hand to read() decodes to the same frame.
    const auto back = from_wire(kernel);
    ASSERT_TRUE(back.ok()) << back.error().describe();
    EXPECT_EQ(back.value(), f);
}

TEST(CanFrame, RoundTrip) {
    CanFrame f;
    f.id = 0x281;
    f.len = 8;
    f.data = {0x00, 0x10, 0xAC, 0xD1, 0x53, 0x00, 0x00, 0x2A};
    const auto wire = to_wire(f);
    const auto back = from_wire(wire);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back.value(), f);
}

TEST(CanFrame, RejectsWrongSizeAndLength) {
    const std::array<std::uint8_t, 15> short_bytes{};
    const std::array<std::uint8_t, 17> long_bytes{};
    for (const auto& r : {from_wire(short_bytes), from_wire(long_bytes)}) {
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, Errc::protocol);
    }
    Bytes nine{};
    nine[4] = 9;  // len 9 > CAN_MAX_DLEN
    const auto r = from_wire(nine);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::protocol);
    EXPECT_NE(r.error().message.find("9"), std::string::npos);
    nine[4] = 8;
    EXPECT_TRUE(from_wire(nine).ok());
}

}  // namespace
}  // namespace gyrocal::protocol
