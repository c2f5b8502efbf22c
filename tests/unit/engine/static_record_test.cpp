// The static_record step (issue 27 item 1): compiled into its op inside a run, its duration in
// the plan's estimate, refused outside a run and with a rate the DAQ cannot stream.
#include <gtest/gtest.h>

#include <string>

#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "temp_file.hpp"

namespace gyrocal::engine {
namespace {

CompileResult compile_text(test::TempDir& dir, const std::string& text) {
    return compile_procedure(dir.write("allan.yaml", text), StationLimits{});
}

std::string procedure(const std::string& record, bool in_run = true) {
    std::string out =
        "procedure: allan\nspec_clause: supplementary\nparameters: { hz: 100 }\n"
        "steps:\n";
    if (in_run) {
        out += "  - run:\n      - dwell: 1 h\n      - zero: [turntable, gyro]\n      - " + record +
               "\n";
    } else {
        out += "  - " + record + "\n";
    }
    return out;
}

TEST(StaticRecord, CompilesToItsOpAndCountsInTheEstimate) {
    test::TempDir dir;
    const auto r = compile_text(dir, procedure("static_record: { duration: 2 h, rate_hz: $hz }"));
    ASSERT_TRUE(r.ok()) << r.errors.front().describe();
    ASSERT_EQ(r.plan.ops.size(), 3U);
    const auto* rec = std::get_if<StaticRecord>(&r.plan.ops[2].kind);
    ASSERT_NE(rec, nullptr);
    EXPECT_DOUBLE_EQ(rec->duration_s, 7200.0);
    EXPECT_DOUBLE_EQ(rec->rate_hz, 100.0);
    EXPECT_EQ(rec->record, 0U);
    EXPECT_EQ(r.plan.static_records, 1U);
    EXPECT_EQ(r.plan.ops[2].run, 0U);
    EXPECT_EQ(describe(r.plan.ops[2]), "static_record 7200 s at 100 Hz");
    // 1 h of warm-up and 2 h of record: 10 800 s.
    EXPECT_DOUBLE_EQ(estimate_duration(r.plan, StationLimits{}), 10800.0);
}

TEST(StaticRecord, IsRefusedOutsideARun) {
    test::TempDir dir;
    const auto r =
        compile_text(dir, procedure("static_record: { duration: 1 s, rate_hz: 10 }", false));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.errors.front().message.find("inside a run"), std::string::npos)
        << r.errors.front().describe();
}

TEST(StaticRecord, RefusesARateTheDaqCannotStreamAndAMissingDuration) {
    for (const char* bad :
         {"static_record: { duration: 1 s, rate_hz: 0.5 }",
          "static_record: { duration: 1 s, rate_hz: 12.5 }",
          "static_record: { duration: 1 s, rate_hz: 20000 }",
          "static_record: { duration: 0 s, rate_hz: 10 }", "static_record: { rate_hz: 10 }",
          "static_record: { duration: 1 deg, rate_hz: 10 }",
          "static_record: { duration: 1 s, rate_hz: 10, extra: 1 }"}) {
        test::TempDir dir;
        EXPECT_FALSE(compile_text(dir, procedure(bad)).ok()) << bad;
    }
}

}  // namespace
}  // namespace gyrocal::engine
