#include "gyrocal/api/diagnostic.hpp"

#include <gtest/gtest.h>

namespace gyrocal {
namespace {

TEST(Diagnostic, NamesFileLineColumnAndField) {
    const Diagnostic d{{"data.csv", 12, 31}, "gyro_counts", "expected an integer, got '12x'"};
    EXPECT_EQ(d.describe(), "data.csv:12:31: gyro_counts: expected an integer, got '12x'");
}

TEST(Diagnostic, LeavesOutUnknownParts) {
    EXPECT_EQ((Diagnostic{{"s.yaml", 0, 0}, "", "cannot open"}).describe(), "s.yaml: cannot open");
    EXPECT_EQ((Diagnostic{{"s.yaml", 4, 0}, "", "x"}).describe(), "s.yaml:4: x");
}

TEST(DiagnosticSink, ThrowsEveryCollectedDiagnosticAtOnce) {
    DiagnosticSink sink;
    sink.throw_if_any();  // nothing collected: no throw
    sink.add({"a.csv", 2, 1}, "item", "unknown item 'Q'");
    sink.add({"a.csv", 3, 5}, "", "too few cells");
    try {
        sink.throw_if_any();
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        ASSERT_EQ(e.diagnostics().size(), 2U);
        EXPECT_STREQ(e.what(), "a.csv:2:1: item: unknown item 'Q'\na.csv:3:5: too few cells");
    }
    EXPECT_TRUE(sink.empty());
}

}  // namespace
}  // namespace gyrocal
