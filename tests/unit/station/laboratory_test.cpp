// The laboratory model and the standards' identity and due dates (issue 12; ISO/IEC 17025
// 7.8.2.1 b and o, 7.8.4.1, 6.5). Lines and columns are counted by hand from the texts below.

#include "gyrocal/station/laboratory.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::station {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string problems(const std::string& text) {
    try {
        (void)parse_laboratory(text, "lab.yaml");
    } catch (const InputError& e) {
        std::string out;
        for (const auto& d : e.diagnostics()) {
            out += d.describe() + "\n";
        }
        return out;
    }
    return "";
}

TEST(Laboratory, ParsesTheIdentityTheSignatoriesAndTheNumbering) {
    const auto lab = parse_laboratory(
        "laboratory:\n"
        "  name: Example Lab\n"
        "  address: 1 Road\n"
        "  accreditation: CNAS L0000\n"
        "  certificate_number: \"GC-{year}-{serial:4}\"\n"
        "signatories:\n"
        "  - { name: Li Wei, function: technical manager }\n"
        "  - { name: Anna }\n",
        "lab.yaml");
    EXPECT_EQ(lab.identity.name, "Example Lab");
    EXPECT_EQ(lab.identity.accreditation, "CNAS L0000");
    ASSERT_EQ(lab.signatories.size(), 2U);
    EXPECT_EQ(lab.signatory("Li Wei")->function, "technical manager");
    EXPECT_FALSE(lab.signatory("Mallory").has_value());
    // {serial:4}: zero-padded to four digits; a wider serial keeps all its digits.
    EXPECT_EQ(lab.certificate_number(7, 2026), "GC-2026-0007");
    EXPECT_EQ(lab.certificate_number(12345, 2027), "GC-2027-12345");
    EXPECT_EQ(lab.sha256.size(), 64U);
}

TEST(Laboratory, TheDefaultNumberIsTheSerialOnSixDigits) {
    const auto lab = parse_laboratory("laboratory: { name: L }\n", "lab.yaml");
    EXPECT_EQ(lab.certificate_number(42, 2026), "000042");
}

TEST(Laboratory, EveryProblemIsAtItsLineAndColumn) {
    const std::string text =
        "laboratory:\n"                            // 1
        "  name: L\n"                              // 2
        "  adress: typo\n"                         // 3
        "  certificate_number: \"GC-{year}\"\n"    // 4
        "signatories:\n"                           // 5
        "  - { name: Li Wei }\n"                   // 6
        "  - { name: Li Wei, function: again }\n"  // 7
        "  - { function: nobody }\n";              // 8
    const std::string p = problems(text);
    EXPECT_THAT(p, HasSubstr("lab.yaml:3:3: laboratory.adress: unknown key"));
    EXPECT_THAT(p, HasSubstr("lab.yaml:4:23: laboratory.certificate_number: it needs {serial}"));
    EXPECT_THAT(p, HasSubstr("lab.yaml:7:"));
    EXPECT_THAT(p, HasSubstr("'Li Wei' is listed twice"));
    EXPECT_THAT(p, HasSubstr("signatories[2].name: required"));
}

TEST(Laboratory, RefusesAnEmptyNameAControlCharacterAndAnUnknownToken) {
    EXPECT_THAT(problems("laboratory: { name: \"\" }\n"), HasSubstr("laboratory.name: required"));
    EXPECT_THAT(problems("laboratory: { name: \"a\\u001b[2Jb\" }\n"),
                HasSubstr("a control character"));
    EXPECT_THAT(problems("laboratory: { name: L, certificate_number: \"{serial}-{month}\" }\n"),
                HasSubstr("{month} is not {year}, {serial} or {serial:N}"));
    EXPECT_THAT(problems("signatories: []\n"), HasSubstr("laboratory.name: required"));
    EXPECT_THAT(problems("laboratory: { name: " + std::string(257, 'x') + " }\n"),
                HasSubstr("at most 256 bytes"));
}

TEST(Laboratory, AtMostSixtyFourSignatories) {
    std::string text = "laboratory: { name: L }\nsignatories:\n";
    for (int i = 0; i < 65; ++i) {
        text += "  - { name: s" + std::to_string(i) + " }\n";
    }
    EXPECT_THAT(problems(text), HasSubstr("signatories: at most 64"));
}

TEST(StandardDates, IsoDatesAreRealDays) {
    EXPECT_TRUE(is_iso_date("2026-01-31"));
    EXPECT_TRUE(is_iso_date("2024-02-29"));   // a leap year
    EXPECT_FALSE(is_iso_date("2026-02-29"));  // not one
    EXPECT_FALSE(is_iso_date("1900-02-29"));  // a century that is not
    EXPECT_TRUE(is_iso_date("2000-02-29"));   // one that is
    EXPECT_FALSE(is_iso_date("2026-13-01"));
    EXPECT_FALSE(is_iso_date("2026-1-31"));
    EXPECT_FALSE(is_iso_date("31.01.2026"));
}

TEST(StandardDates, DueBeforeTheDateOnlyAndEachStandardNamed) {
    const auto st = parse_station(
        "turntable:\n"
        "  model: T-1\n"
        "  serial: 42\n"
        "  certificate: C-1\n"
        "  due: 2026-01-31\n"
        "  driver: { type: sim-turntable }\n"
        "gyro: { driver: { type: sim-gyro } }\n"
        "trigger: { model: TT, due: 2026-12-21, driver: { type: sim-trigger } }\n"
        "environment: { driver: { type: sim-environment } }\n"
        "sim: {}\n",
        "s.yaml");
    // The environment sensor states nothing of itself: it is not listed as a standard.
    ASSERT_EQ(st.standards.size(), 2U);
    EXPECT_EQ(st.standards[1].role, "trigger");
    EXPECT_TRUE(standards_due(st.standards, "2026-01-31").empty());  // due that day: in date
    const auto due = standards_due(st.standards, "2026-12-21");
    ASSERT_EQ(due.size(), 1U);
    EXPECT_EQ(describe_due(due[0]), "turntable T-1 serial 42 (certificate C-1) was due 2026-01-31");
    EXPECT_EQ(standards_due(st.standards, "2026-12-22").size(), 2U);
}

TEST(StandardDates, ABadDueDateIsAnErrorAtItsKey) {
    try {
        (void)parse_station(
            "turntable:\n"         // 1
            "  due: 2026-02-30\n"  // 2
            "  driver: { type: sim-turntable }\n"
            "gyro: { driver: { type: sim-gyro } }\n"
            "sim: {}\n",
            "s.yaml");
        FAIL() << "accepted 2026-02-30";
    } catch (const InputError& e) {
        EXPECT_THAT(e.diagnostics().front().describe(),
                    HasSubstr("s.yaml:2:8: turntable.due: '2026-02-30' is not a date YYYY-MM-DD"));
    }
}

}  // namespace
}  // namespace gyrocal::station
