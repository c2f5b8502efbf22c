// Names from clients and what the daemon prints (issue 14.8). Expected strings written by hand
// from the escapes text.hpp documents.

#include "gyrocal/control/text.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace gyrocal::control {
namespace {

TEST(Printable, EscapesWhatCouldForgeALineOrRepaintATerminal) {
    EXPECT_EQ(printable("bob\nsession x: finished"), "bob\\nsession x: finished");
    EXPECT_EQ(printable("a\r\tb"), "a\\r\\tb");
    EXPECT_EQ(printable("\x1b[2J\x1b[31mred"), "\\e[2J\\e[31mred");
    EXPECT_EQ(printable(std::string("bob\0mallory", 11)), "bob\\x00mallory");
    EXPECT_EQ(printable("del\x7f"), "del\\x7F");
    // C1 NEL (U+0085) and the right-to-left override (U+202E) as code points.
    EXPECT_EQ(printable("a\xc2\x85z"), "a\\u{0085}z");
    EXPECT_EQ(printable("x\xe2\x80\xaey"), "x\\u{202E}y");
    // Invalid UTF-8 byte by byte: a lone continuation byte, a truncated sequence, an overlong
    // '/' (C0 AF) and a UTF-16 surrogate (ED A0 80).
    EXPECT_EQ(printable("\x80"), "\\x80");
    EXPECT_EQ(printable("\xe6\x9d"), "\\xE6\\x9D");
    EXPECT_EQ(printable("\xc0\xaf"), "\\xC0\\xAF");
    EXPECT_EQ(printable("\xed\xa0\x80"), "\\xED\\xA0\\x80");
}

TEST(Printable, LeavesPrintableTextAlone) {
    for (const std::string text : {"Li Wei", "李伟", "U = 0.30″", "<3>not a prefix here", ""}) {
        EXPECT_EQ(printable(text), text);
    }
}

TEST(TextProblem, AcceptsPrintableUtf8WithinTheLimit) {
    EXPECT_EQ(text_problem("Li Wei", kMaxNameBytes), std::nullopt);
    EXPECT_EQ(text_problem("标度因数", kMaxNameBytes), std::nullopt);
    EXPECT_EQ(text_problem(std::string(256, 'x'), 256), std::nullopt);
}

TEST(TextProblem, NamesWhatIsWrongAndWhere) {
    EXPECT_EQ(text_problem(std::string(257, 'x'), 256),
              "is 257 bytes long, more than the limit of 256");
    EXPECT_EQ(text_problem("ab\ncd", 256),
              "contains the control character U+000A at byte 2 (names are printable text)");
    EXPECT_EQ(text_problem("\xff", 256), "is not valid UTF-8 (byte 0)");
    EXPECT_EQ(text_problem("ok\xe2\x81\xa6", 256),  // U+2066 LEFT-TO-RIGHT ISOLATE
              "contains the control character U+2066 at byte 2 (names are printable text)");
}

// Issue 30.5: the noncharacters (Unicode 15 §23.7) are refused by the one rule, which the DCC
// applies too; free text may keep its line breaks there.
TEST(TextProblem, NoncharactersAreRefusedNamingTheCodePoint) {
    const std::string reserved = " (a code point Unicode reserves as never a character)";
    EXPECT_EQ(text_problem("a\xef\xbf\xbe", 256),
              "contains the noncharacter U+FFFE at byte 1" + reserved);
    EXPECT_EQ(text_problem("\xef\xb7\x90", 256),
              "contains the noncharacter U+FDD0 at byte 0" + reserved);
    EXPECT_EQ(text_problem("\xef\xb7\xaf", 256),
              "contains the noncharacter U+FDEF at byte 0" + reserved);
    EXPECT_EQ(text_problem("\xf4\x8f\xbf\xbf", 256),  // U+10FFFF, plane 16's last
              "contains the noncharacter U+10FFFF at byte 0" + reserved);
    // Their neighbours are characters.
    EXPECT_EQ(text_problem("\xef\xb7\x8f\xef\xb7\xb0\xef\xbf\xbd", 256), std::nullopt);
    const auto fault = first_text_fault("Road 1\nCity", /*allow_line_breaks=*/true);
    EXPECT_EQ(fault, std::nullopt);
    const auto nonchar = first_text_fault("Road\n\xef\xbf\xbf", true);
    ASSERT_TRUE(nonchar.has_value());
    EXPECT_EQ(nonchar->kind, TextFault::Kind::noncharacter);
    EXPECT_EQ(nonchar->byte, 5U);
    EXPECT_EQ(nonchar->code, 0xFFFFU);
    EXPECT_EQ(code_points("a\xe4\xb8\xad\xff"), (std::vector<char32_t>{'a', 0x4E2D}));
}

}  // namespace
}  // namespace gyrocal::control
