// Framing: complete lines out of arbitrary chunks; an oversized line is refused and skipped
// without ever being held in memory.

#include "gyrocal/control/line_assembler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <variant>
#include <vector>

namespace gyrocal::control {
namespace {

std::vector<Frame> lines(std::initializer_list<const char*> texts) {
    std::vector<Frame> out;
    for (const char* text : texts) {
        out.emplace_back(std::string{text});
    }
    return out;
}

TEST(LineAssembler, SplitsLinesAndKeepsThePartialOne) {
    LineAssembler assembler;
    EXPECT_EQ(assembler.feed("{\"a\":1}\n{\"b\""), lines({"{\"a\":1}"}));
    EXPECT_EQ(assembler.buffered(), 4U);  // {"b"
    EXPECT_EQ(assembler.feed(":2}\n"), lines({"{\"b\":2}"}));
    EXPECT_EQ(assembler.buffered(), 0U);
}

TEST(LineAssembler, ByteAtATime) {
    LineAssembler assembler;
    const std::string stream = "one\ntwo\n";
    std::vector<Frame> got;
    for (const char c : stream) {
        for (auto& frame : assembler.feed(std::string(1, c))) {
            got.push_back(std::move(frame));
        }
    }
    EXPECT_EQ(got, lines({"one", "two"}));
}

TEST(LineAssembler, IgnoresEmptyAndBlankLinesAndDropsCarriageReturn) {
    LineAssembler assembler;
    EXPECT_EQ(assembler.feed("\n\n  \t\r\nlist\r\n\r\n"), lines({"list"}));
    // A '\r' whose '\n' comes in the next chunk is dropped too.
    EXPECT_EQ(assembler.feed("x\r"), lines({}));
    EXPECT_EQ(assembler.feed("\n"), lines({"x"}));
}

TEST(LineAssembler, LineOfExactlyTheLimitPassesOneMoreByteDoesNot) {
    LineAssembler assembler{8};
    EXPECT_EQ(assembler.feed("12345678\n"), lines({"12345678"}));
    // The '\r' of a CRLF ending does not count against the limit.
    EXPECT_EQ(assembler.feed("12345678\r\n"), lines({"12345678"}));
    const auto frames = assembler.feed("123456789\nok\n");
    ASSERT_EQ(frames.size(), 2U);
    EXPECT_EQ(frames[0], Frame{OversizedLine{8}});
    EXPECT_EQ(frames[1], Frame{std::string{"ok"}});
}

TEST(LineAssembler, OversizedIsReportedOnceAndAsSoonAsTheLimitIsPassed) {
    LineAssembler assembler{8};
    EXPECT_EQ(assembler.feed("12345"), lines({}));
    const auto frames = assembler.feed("6789");  // 9 bytes, no newline yet
    ASSERT_EQ(frames.size(), 1U);
    EXPECT_EQ(frames[0], Frame{OversizedLine{8}});
    EXPECT_TRUE(assembler.discarding());
    EXPECT_EQ(assembler.buffered(), 0U);
    EXPECT_EQ(assembler.feed("more and more"), lines({}));  // no second report
    EXPECT_EQ(assembler.feed("tail\nnext\n"), lines({"next"}));
    EXPECT_FALSE(assembler.discarding());
}

// Found by fuzz_line_assembler (tests/fuzz/corpus/line_assembler/crash-cr-*): a '\r' was stripped
// or counted depending on which feed() call it arrived in.
TEST(LineAssembler, OneCarriageReturnIsDroppedHoweverTheStreamIsSplit) {
    // "a\r\r\n": the line is "a\r", its ending "\r\n". In one chunk both '\r's were dropped.
    LineAssembler whole;
    EXPECT_EQ(whole.feed("a\r\r\n"), lines({"a\r"}));
    LineAssembler bytewise;
    std::vector<Frame> got;
    for (const char c : std::string{"a\r\r\n"}) {
        for (auto& frame : bytewise.feed(std::string(1, c))) {
            got.push_back(std::move(frame));
        }
    }
    EXPECT_EQ(got, lines({"a\r"}));
}

TEST(LineAssembler, CarriageReturnBeforeItsNewlineDoesNotCountAgainstTheLimit) {
    // Eight bytes and the '\r' of a CRLF ending fit a limit of 8 in one chunk; they must when
    // the '\n' comes in the next chunk too (it was refused as oversized).
    LineAssembler assembler{8};
    EXPECT_EQ(assembler.feed("12345678\r"), lines({}));
    EXPECT_EQ(assembler.buffered(), 8U);
    EXPECT_FALSE(assembler.discarding());
    EXPECT_EQ(assembler.feed("\n"), lines({"12345678"}));
    // The fuzzer's input: limit 1, "\r\r" then "\n" is the one-byte line "\r".
    LineAssembler tiny{1};
    EXPECT_EQ(tiny.feed("\r\r"), lines({}));
    EXPECT_EQ(tiny.feed("\n"), lines({"\r"}));
}

TEST(LineAssembler, HeldCarriageReturnCountsOnceMoreOfTheLineComes) {
    // "12345678\rx" is ten bytes of line content: over a limit of 8 as soon as the 'x' shows
    // that the '\r' was not the ending.
    LineAssembler assembler{8};
    EXPECT_EQ(assembler.feed("12345678\r"), lines({}));
    const auto frames = assembler.feed("x\nok\n");
    ASSERT_EQ(frames.size(), 2U);
    EXPECT_EQ(frames[0], Frame{OversizedLine{8}});
    EXPECT_EQ(frames[1], Frame{std::string{"ok"}});
}

// A 10 MB request line fed in 4 KiB pieces, as a socket delivers it: one `oversized`, the
// buffer never above the 64 KiB limit, and the request after it still read.
TEST(LineAssembler, TenMegabyteLineIsDiscardedWithBoundedMemory) {
    LineAssembler assembler;
    ASSERT_EQ(assembler.limit(), 65536U);
    const std::size_t total = 10U * 1024U * 1024U;
    const std::string piece(4096, 'x');
    std::size_t oversized = 0;
    std::size_t max_buffered = 0;
    std::string first = "{\"verb\":\"start\",\"station\":\"";
    auto count = [&](const std::vector<Frame>& frames) {
        for (const auto& frame : frames) {
            EXPECT_TRUE(std::holds_alternative<OversizedLine>(frame));
            ++oversized;
        }
        max_buffered = std::max(max_buffered, assembler.buffered());
    };
    count(assembler.feed(first));
    for (std::size_t sent = first.size(); sent < total; sent += piece.size()) {
        count(assembler.feed(piece));
    }
    EXPECT_EQ(oversized, 1U);
    EXPECT_LE(max_buffered, 65536U);
    const auto after = assembler.feed("\"}\n{\"id\":2,\"verb\":\"list\"}\n");
    EXPECT_EQ(after, lines({"{\"id\":2,\"verb\":\"list\"}"}));
    EXPECT_EQ(assembler.buffered(), 0U);
}

TEST(LineAssembler, TenMegabytesInOneChunkNeverBuffersIt) {
    LineAssembler assembler;
    std::string chunk(10U * 1024U * 1024U, 'y');
    chunk += "\nlist\n";
    const auto frames = assembler.feed(chunk);
    ASSERT_EQ(frames.size(), 2U);
    EXPECT_EQ(frames[0], Frame{OversizedLine{65536}});
    EXPECT_EQ(frames[1], Frame{std::string{"list"}});
    EXPECT_EQ(assembler.buffered(), 0U);
}

}  // namespace
}  // namespace gyrocal::control
