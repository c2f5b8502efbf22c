// The start policy (daemon/gyrocald start_policy.hpp) without a socket, a journal or a device:
// each rule on a station value and a plan built here, the expected texts from the rules.

#include "gyrocal/daemon/start_policy.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "temp_file.hpp"

namespace gyrocal::daemon {
namespace {

using ::testing::HasSubstr;

engine::Op op_at(engine::OpKind kind, int line) {
    return engine::Op{std::move(kind), SourceLocation{"p.yaml", line, 5}, engine::kNoRun};
}

station::StandardIdentity standard(std::string role, std::string due) {
    station::StandardIdentity s;
    s.role = std::move(role);
    s.manufacturer = "ACME";
    s.model = "T-1";
    s.serial = "42";
    s.due = std::move(due);
    return s;
}

class StartPolicy : public ::testing::Test {
  protected:
    StartPolicy() {
        station_.text = "station: { name: bay1 }\n";
        station_.sha256 = "00ff";
        station_.limits.motorised_pointing = true;
        station_.standards = {standard("turntable", "2027-01-31")};
        plan_.ops = {op_at(engine::Settle{1.0}, 3)};
        request_.station = "bay1";
        request_.procedure = "clause7/full";
        request_.instrument_model = "G-9";
        request_.instrument_serial = "S1";
        request_.operator_name = "ana";
        request_.manufacturer = "Gyro AG";
        request_.customer = "Client Ltd";
        request_.customer_address = "1 Road";
        request_.language = "en";
    }

    std::variant<StartPlan, StartRefusal> decide(const std::string& today = "2026-12-24") const {
        // "abc": its SHA-256 is the FIPS 180-2 example, checked below.
        const StartCandidate c{"bay1", "/etc/gyrocal/stations/bay1.yaml",     station_,
                               plan_,  "/srv/procedures/./clause7/full.yaml", "abc"};
        return plan_start(request_, c, laboratory_, today);
    }
    StartRefusal refusal(const std::string& today = "2026-12-24") const {
        auto d = decide(today);
        EXPECT_TRUE(std::holds_alternative<StartRefusal>(d));
        return std::holds_alternative<StartRefusal>(d)
                   ? std::get<StartRefusal>(d)
                   : StartRefusal{control::ErrorCode::internal, "accepted"};
    }
    StartPlan accepted(const std::string& today = "2026-12-24") const {
        auto d = decide(today);
        EXPECT_TRUE(std::holds_alternative<StartPlan>(d)) << std::get<StartRefusal>(d).message;
        return std::holds_alternative<StartPlan>(d) ? std::get<StartPlan>(d) : StartPlan{};
    }

    station::Station station_;
    engine::Plan plan_;
    control::StartRequest request_;
    std::optional<station::Laboratory> laboratory_;
};

// Issue 27: a static record's Allan deviation needs the station's nominal K; without it the
// start is refused naming the key and the file, before two hours are recorded for nothing.
TEST_F(StartPolicy, AStaticRecordNeedsTheStationsNominalScaleFactor) {
    plan_.static_records = 1;
    const StartRefusal r = refusal();
    EXPECT_EQ(r.code, control::ErrorCode::invalid_state);
    EXPECT_THAT(r.message, HasSubstr("set gyro.counts_per_deg (counts per degree) in "
                                     "/etc/gyrocal/stations/bay1.yaml"));
    station_.inputs.counts_per_deg = 2768.0;
    (void)accepted();
}

TEST_F(StartPolicy, AnAcceptedStartRecordsTheRequestTheStationAndTheLaboratory) {
    laboratory_ = station::Laboratory{};
    laboratory_->file = "/etc/gyrocal/laboratory.yaml";
    laboratory_->text = "laboratory: { name: Lab }\n";
    const StartPlan p = accepted();
    const auto& rec = p.record;
    EXPECT_TRUE(rec.id.empty());  // the caller's to draw
    EXPECT_EQ(rec.state, journal::SessionState::running);
    EXPECT_EQ(rec.station_file, "/etc/gyrocal/stations/bay1.yaml");
    EXPECT_EQ(rec.station_snapshot, "station: { name: bay1 }\n");
    EXPECT_EQ(rec.station_sha256, "00ff");
    EXPECT_EQ(rec.procedure_file, "/srv/procedures/clause7/full.yaml");  // normalised
    EXPECT_EQ(rec.procedure_snapshot, "abc");
    EXPECT_EQ(rec.procedure_sha256,
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(rec.instrument_model, "G-9");
    EXPECT_EQ(rec.instrument_serial, "S1");
    EXPECT_EQ(rec.instrument_manufacturer, "Gyro AG");
    EXPECT_EQ(rec.customer_name, "Client Ltd");
    EXPECT_EQ(rec.customer_address, "1 Road");
    EXPECT_EQ(rec.language, "en");
    EXPECT_EQ(rec.operator_name, "ana");
    EXPECT_FALSE(rec.unattended);
    EXPECT_EQ(rec.laboratory_file, "/etc/gyrocal/laboratory.yaml");
    EXPECT_EQ(rec.laboratory_snapshot, "laboratory: { name: Lab }\n");
    EXPECT_TRUE(rec.overrides.empty());
    EXPECT_TRUE(p.overrides.empty());
    ASSERT_EQ(p.events.size(), 1U);
    EXPECT_EQ(p.events[0].first, journal::EventKind::start);
    EXPECT_EQ(p.events[0].second, "operator ana: clause7/full on bay1 for G-9 S1");
}

TEST_F(StartPolicy, WithoutALaboratoryTheRecordNamesNone) {
    const StartPlan p = accepted();
    EXPECT_TRUE(p.record.laboratory_file.empty());
    EXPECT_TRUE(p.record.laboratory_snapshot.empty());
}

TEST_F(StartPolicy, AnUnattendedSessionCannotPrompt) {
    request_.unattended = true;
    plan_.ops.push_back(op_at(engine::Prompt{"mount the gyro"}, 12));
    const StartRefusal r = refusal();
    EXPECT_EQ(r.code, control::ErrorCode::invalid_state);
    EXPECT_EQ(r.message,
              "an unattended session cannot need an operator, but p.yaml:12:5: prompt \"mount "
              "the gyro\"");
}

TEST_F(StartPolicy, AnUnattendedSessionCannotNeedAPointingTheTableCannotMake) {
    request_.unattended = true;
    station_.limits.motorised_pointing = false;
    plan_.ops.push_back(op_at(engine::SetPointing{Pointing::north, false}, 7));
    EXPECT_EQ(refusal().message,
              "an unattended session cannot need an operator, but p.yaml:7:5: set_pointing north "
              "(operator) (the table cannot point its own axis)");
}

TEST_F(StartPolicy, AnUnattendedSessionCannotNeedAnOperatorSetCompensation) {
    request_.unattended = true;
    plan_.ops.push_back(op_at(engine::EarthRateCompensation{Pointing::up, true}, 4));
    EXPECT_THAT(refusal().message, HasSubstr("p.yaml:4:5: earth_rate_compensation for pointing "
                                             "up (operator)"));
}

TEST_F(StartPolicy, AnUnattendedSessionRunsWhatTheStationDoesByItself) {
    request_.unattended = true;
    plan_.ops.push_back(op_at(engine::SetPointing{Pointing::north, true}, 7));
    plan_.ops.push_back(op_at(engine::EarthRateCompensation{Pointing::north, false}, 8));
    const StartPlan p = accepted();
    EXPECT_TRUE(p.record.unattended);
    EXPECT_EQ(p.events[0].second, "operator ana: clause7/full on bay1 for G-9 S1 (unattended)");
}

TEST_F(StartPolicy, AnAttendedSessionMayPrompt) {
    plan_.ops.push_back(op_at(engine::Prompt{"mount the gyro"}, 12));
    (void)accepted();
}

TEST_F(StartPolicy, AStandardPastItsDueDateIsRefusedWithoutAnOverride) {
    station_.standards = {standard("turntable", "2026-12-23")};
    const StartRefusal r = refusal("2026-12-24");
    EXPECT_EQ(r.code, control::ErrorCode::invalid_state);
    EXPECT_EQ(r.message,
              "station bay1: turntable ACME T-1 serial 42 was due 2026-12-23: a standard past its "
              "due date is refused (the field override gives the reason to run it anyway)");
}

TEST_F(StartPolicy, AStandardDueTodayIsNotYetOverdue) {
    station_.standards = {standard("turntable", "2026-12-24"), standard("trigger", "")};
    (void)accepted("2026-12-24");
}

TEST_F(StartPolicy, EveryOverdueStandardIsNamedInOrder) {
    station_.standards = {standard("turntable", "2026-01-31"), standard("trigger", "2027-01-01"),
                          standard("environment", "2026-06-30")};
    EXPECT_THAT(refusal().message,
                HasSubstr("turntable ACME T-1 serial 42 was due 2026-01-31; environment ACME "
                          "T-1 serial 42 was due 2026-06-30: "));
}

TEST_F(StartPolicy, AnOverrideRunsTheStartAndRecordsEachOverdueStandard) {
    station_.standards = {standard("turntable", "2026-01-31"),
                          standard("environment", "2026-06-30")};
    request_.override_reason = "recalibration booked";
    const StartPlan p = accepted();
    ASSERT_EQ(p.overrides.size(), 2U);
    EXPECT_EQ(p.overrides[0].what, "turntable ACME T-1 serial 42 was due 2026-01-31");
    EXPECT_EQ(p.overrides[0].reason, "recalibration booked");
    EXPECT_EQ(p.overrides[0].by, "ana");
    EXPECT_EQ(p.overrides[1].what, "environment ACME T-1 serial 42 was due 2026-06-30");
    EXPECT_FALSE(p.record.overrides.empty());  // journalled for the certificate
    ASSERT_EQ(p.events.size(), 3U);            // the start, then one per override
    EXPECT_EQ(p.events[0].first, journal::EventKind::start);
    EXPECT_EQ(p.events[1].first, journal::EventKind::override);
    EXPECT_EQ(p.events[1].second,
              "turntable ACME T-1 serial 42 was due 2026-01-31: overridden by ana: "
              "recalibration booked");
    EXPECT_EQ(p.events[2].second,
              "environment ACME T-1 serial 42 was due 2026-06-30: overridden by ana: "
              "recalibration booked");
}

TEST_F(StartPolicy, AnOverrideWithNothingOverdueRecordsNoOverride) {
    request_.override_reason = "just in case";
    const StartPlan p = accepted();
    EXPECT_TRUE(p.overrides.empty());
    EXPECT_TRUE(p.record.overrides.empty());
    EXPECT_EQ(p.events.size(), 1U);
}

TEST_F(StartPolicy, TheUnattendedRuleComesBeforeTheDueDates) {
    request_.unattended = true;
    plan_.ops.push_back(op_at(engine::Prompt{"x"}, 2));
    station_.standards = {standard("turntable", "2020-01-01")};
    EXPECT_THAT(refusal().message, HasSubstr("an unattended session cannot need an operator"));
}

TEST(ResolveProcedure, APathInsideTheFolderWithYamlOptional) {
    const test::TempDir dir;
    std::filesystem::create_directories(dir.path() / "clause7");
    const auto full = dir.write("clause7/full.yaml", "procedure: full\n");
    const auto a = resolve_procedure(dir.path(), "clause7/full");
    ASSERT_TRUE(std::holds_alternative<std::filesystem::path>(a));
    EXPECT_EQ(std::get<std::filesystem::path>(a), full);
    const auto b = resolve_procedure(dir.path(), "clause7/full.yaml");
    ASSERT_TRUE(std::holds_alternative<std::filesystem::path>(b));
    EXPECT_EQ(std::get<std::filesystem::path>(b), full);
}

TEST(ResolveProcedure, AnAbsolutePathOrOneThatClimbsOutIsABadRequest) {
    const test::TempDir dir;
    for (const std::string p : {"/etc/passwd", "../outside", "clause7/../../x"}) {
        const auto r = resolve_procedure(dir.path(), p);
        ASSERT_TRUE(std::holds_alternative<StartRefusal>(r)) << p;
        EXPECT_EQ(std::get<StartRefusal>(r).code, control::ErrorCode::bad_request) << p;
        EXPECT_EQ(std::get<StartRefusal>(r).message,
                  "procedure: '" + p + "' must be a path inside the procedures folder " +
                      dir.path().string());
    }
}

TEST(ResolveProcedure, AMissingFileIsNotFound) {
    const test::TempDir dir;
    const auto r = resolve_procedure(dir.path(), "nothing");
    ASSERT_TRUE(std::holds_alternative<StartRefusal>(r));
    EXPECT_EQ(std::get<StartRefusal>(r).code, control::ErrorCode::not_found);
    EXPECT_EQ(std::get<StartRefusal>(r).message,
              "procedure: no file 'nothing' in " + dir.path().string());
}

}  // namespace
}  // namespace gyrocal::daemon
