#include "gyrocal/api/protocol/line_protocol.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace gyrocal::protocol {
namespace {

using Lines = std::vector<std::string>;

// Checksums worked out by hand from the ASCII codes:
//   "POS?": P 0x50 ^ O 0x4F = 0x1F; ^ S 0x53 = 0x4C; ^ ? 0x3F = 0x73
//   "OK":   O 0x4F ^ K 0x4B = 0x04
//   "J":    0x4A (a checksum with a hex letter)
//   "":     0x00

TEST(LineProtocol, FramesWithXorChecksum) {
    EXPECT_EQ(frame_line("POS?"), "POS?*73\r\n");
    EXPECT_EQ(frame_line("OK"), "OK*04\r\n");
    EXPECT_EQ(frame_line("J"), "J*4A\r\n");
    EXPECT_EQ(frame_line(""), "*00\r\n");
    EXPECT_EQ(line_checksum("POS?"), 0x73);
}

TEST(LineProtocol, ParsesGoodLines) {
    const auto ok = [](std::string_view line) {
        const auto r = parse_line(line);
        EXPECT_TRUE(r.ok()) << line << ": " << r.error().describe();
        return r.ok() ? r.value() : std::string{"<error>"};
    };
    EXPECT_EQ(ok("POS?*73"), "POS?");
    EXPECT_EQ(ok("POS?*73\r"), "POS?");  // a trailing '\r' is tolerated
    EXPECT_EQ(ok("J*4A"), "J");
    EXPECT_EQ(ok("J*4a"), "J");  // lowercase hex is accepted
    EXPECT_EQ(ok("*00"), "");
    // Round trip through the framer's output minus "\r\n".
    const std::string line = frame_line("MOVE 90.000000");
    EXPECT_EQ(ok(std::string_view{line}.substr(0, line.size() - 2)), "MOVE 90.000000");
}

std::string error_of(std::string_view line) {
    const auto r = parse_line(line);
    if (r.ok()) {
        ADD_FAILURE() << "expected an error for '" << line << "'";
        return {};
    }
    EXPECT_EQ(r.error().code, Errc::protocol);
    return r.error().message;
}

TEST(LineProtocol, RejectsMalformedLines) {
    EXPECT_NE(error_of("POS?73").find("'*'"), std::string::npos);
    EXPECT_NE(error_of("POS?*7").find("two hex digits"), std::string::npos);
    EXPECT_NE(error_of("POS?*7G").find("two hex digits"), std::string::npos);
    EXPECT_NE(error_of("POS?*733").find("two hex digits"), std::string::npos);
    EXPECT_NE(error_of("POS?*").find("two hex digits"), std::string::npos);
    // A second '*' ends up in the checksum part.
    EXPECT_NE(error_of("A*B*41").find("two hex digits"), std::string::npos);
    EXPECT_NE(error_of("POS?*73\r\r").find("two hex digits"), std::string::npos);
}

TEST(LineProtocol, ChecksumMismatchSaysExpectedAndGot) {
    const std::string message = error_of("POS?*72");
    EXPECT_NE(message.find("expected 73"), std::string::npos) << message;
    EXPECT_NE(message.find("got 72"), std::string::npos) << message;
}

TEST(LineProtocol, RejectsNonPrintablePayload) {
    // "PO\tS": 0x50 ^ 0x4F = 0x1F; ^ 0x09 = 0x16; ^ 0x53 = 0x45. The checksum is right, so
    // only the tab can be the reason.
    EXPECT_NE(error_of("PO\tS*45").find("non-printable byte 0x09 at offset 2"), std::string::npos);
    // DEL 0x7F and 0x80 are not printable ASCII either: the checksum of one byte is itself.
    EXPECT_NE(error_of("\x7F*7F").find("non-printable"), std::string::npos);
    EXPECT_NE(error_of("\x80*80").find("non-printable"), std::string::npos);
}

TEST(LineFramer, SplitsOnNewlineAndStripsCarriageReturn) {
    LineFramer framer;
    EXPECT_EQ(framer.push("POS?*73\r\nOK*04\r\n"), (Lines{"POS?*73", "OK*04"}));
    EXPECT_EQ(framer.push("J*4A\n"), (Lines{"J*4A"}));  // a bare '\n' ends a line too
    EXPECT_EQ(framer.overlong(), 0U);
}

TEST(LineFramer, ByteByByte) {
    LineFramer framer;
    const std::string stream = "POS?*73\r\nOK*04\r\n";
    Lines got;
    for (std::size_t i = 0; i < stream.size(); ++i) {
        const auto lines = framer.push(std::string_view{stream}.substr(i, 1));
        // A line appears exactly when its '\n' arrives: at offsets 8 and 15.
        if (i == 8 || i == 15) {
            EXPECT_EQ(lines.size(), 1U) << "at " << i;
        } else {
            EXPECT_TRUE(lines.empty()) << "at " << i;
        }
        got.insert(got.end(), lines.begin(), lines.end());
    }
    EXPECT_EQ(got, (Lines{"POS?*73", "OK*04"}));
}

TEST(LineFramer, ByteSpanOverload) {
    LineFramer framer;
    const std::vector<std::uint8_t> bytes{'O', 'K', '*', '0', '4', '\r', '\n'};
    EXPECT_EQ(framer.push(std::span<const std::uint8_t>(bytes)), (Lines{"OK*04"}));
}

TEST(LineFramer, SkipsEmptyLines) {
    LineFramer framer;
    EXPECT_EQ(framer.push("\r\n\n\r\nOK*04\r\n\n"), (Lines{"OK*04"}));
    EXPECT_EQ(framer.overlong(), 0U);
}

TEST(LineFramer, DiscardsOverlongLinesUpToTheirNewline) {
    LineFramer framer(4);
    // "ABCD" is 4 bytes: kept, with or without '\r'. "ABCDE" is 5: discarded.
    EXPECT_EQ(framer.push("ABCD\r\nABCDE\nABCD\n"), (Lines{"ABCD", "ABCD"}));
    EXPECT_EQ(framer.overlong(), 1U);
    // 5 bytes plus '\r' is still too long.
    EXPECT_TRUE(framer.push("ABCDE\r\n").empty());
    EXPECT_EQ(framer.overlong(), 2U);
    // A long line across several pushes is dropped whole, and the next line is intact.
    EXPECT_TRUE(framer.push("ABCDEFGHIJ").empty());
    EXPECT_TRUE(framer.push("KLMNOP").empty());
    EXPECT_EQ(framer.push("QR\nOK\n"), (Lines{"OK"}));
    EXPECT_EQ(framer.overlong(), 3U);
}

}  // namespace
}  // namespace gyrocal::protocol
