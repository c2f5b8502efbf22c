// The runner on the in-process simulated station: a fault mid-session stops the table and
// keeps every reading taken; a late reading and a slow move are flagged.

#include "gyrocal/runner/runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/sim/sim_station.hpp"
#include "gyrocal/station/station.hpp"
#include "temp_file.hpp"

namespace gyrocal::runner {
namespace {

using ::testing::HasSubstr;

const std::string kStation = std::string{GYROCAL_SOURCE_DIR} + "/config/sim.yaml";

class RunnerOnSim : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_TRUE(registry_.load_directory(GYROCAL_PLUGIN_BUILD_DIR).empty());
        const station::Station s = station::load_station(kStation, &registry_);
        limits_ = s.limits;
        devices_ = station::make_devices(s, registry_, clock_);
    }
    engine::Plan compile(const std::string& yaml) {
        const auto file = dir_.write("p.yaml", yaml);
        auto r = engine::compile_procedure(file, limits_);
        for (const auto& e : r.errors) {
            ADD_FAILURE() << e.describe();
        }
        return r.plan;
    }
    sim::SimStation& sim() {
        return *std::static_pointer_cast<sim::SimStation>(devices_.host->shared.at("sim.station"));
    }

    drivers::PluginRegistry registry_;
    VirtualClock clock_;
    engine::StationLimits limits_;
    drivers::StationDevices devices_;
    test::TempDir dir_;
};

// Two 7.4-style runs with an operator prompt between them.
constexpr const char* kTwoRuns = R"(procedure: two-runs
spec_clause: "7.4"
steps:
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 30 deg, rate: 60 deg/s }
      - settle: 2 s
      - sample: { item: E, point: 30 deg, average: 1 s }
  - prompt: "between the runs"
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 60 deg, rate: 60 deg/s }
      - settle: 2 s
      - sample: { item: E, point: 60 deg, average: 1 s }
)";

TEST_F(RunnerOnSim, AFaultStopsTheSessionAndKeepsTheReadings) {
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, limits_, devices_, clock_);
    int committed = 0;
    runner.on_reading([&](const ReadingRecord&) -> Result<void> {
        ++committed;
        return {};
    });
    // The operator "answers" while someone hits the e-stop: the next move must fail.
    runner.on_prompt([&](const std::string&) {
        sim().press_estop();
        return true;
    });
    const auto r = runner.run();
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::fault);
    EXPECT_THAT(r.error().message, HasSubstr("p.yaml:"));
    // The first run's reading was taken and handed on before the fault.
    ASSERT_EQ(runner.readings().size(), 1U);
    EXPECT_EQ(committed, 1);
    EXPECT_EQ(runner.readings()[0].point_deg, 30.0);
    EXPECT_FALSE(sim().table().status.moving);
}

TEST_F(RunnerOnSim, ReadingsCarryTheirLabelsAndTimes) {
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, limits_, devices_, clock_);
    runner.on_prompt([](const std::string&) { return true; });
    ASSERT_TRUE(runner.run().ok());
    ASSERT_EQ(runner.readings().size(), 2U);
    const analysis::RawReading& r = runner.readings()[1];
    EXPECT_EQ(r.item, analysis::Item::E);
    EXPECT_EQ(r.point_deg, 60.0);
    // The table reads its target at rest.
    EXPECT_DOUBLE_EQ(*r.table_deg, 60.0);
    // From the zero: 0→60° at 60 °/s with 120 °/s² is 0.5 + 0.5 + 0.5 = 1.5 s, the stop is
    // seen at the next 0.05 s status poll, 2 s settle, then ten triggers 0.1 s apart whose
    // mean time is 0.45 s in: t ≈ 1.5 + 2 + 0.45 = 3.95 s (+ at most one poll, 0.05 s).
    EXPECT_GE(*r.t_s, 3.95 - 1e-9);
    EXPECT_LE(*r.t_s, 4.0 + 1e-9);
}

TEST_F(RunnerOnSim, ALateReadingIsFlagged) {
    // (A move slower than its bound is refused by the validator before anything runs, so
    // only a table slower than its stated limits would reach the runner's own check.)
    const engine::Plan plan = compile(R"(procedure: late
spec_clause: "7.4"
steps:
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 90 deg, rate: 10 deg/s }
      - settle: 2 s
      - sample: { item: E, point: 90 deg, average: 1 s, max_delay: 5 s }
)");
    Runner runner(plan, limits_, devices_, clock_);
    ASSERT_TRUE(runner.run().ok());
    // 90° at 10 °/s takes 9 + 10/120 = 9.08 s, then 2 s settle and 0.45 s into the average:
    // the reading comes about 11.5 s after the zero, beyond 5 s.
    ASSERT_EQ(runner.flags().size(), 1U);
    EXPECT_EQ(runner.flags()[0].code, "read_delay");
    EXPECT_THAT(runner.flags()[0].message, HasSubstr("beyond 5 s (Appendix A)"));
}

// Forwards every operation to the simulated gyro; a test overrides what it changes.
class ForwardingGyro : public drivers::GyroDaq {
  public:
    ForwardingGyro(std::string name, std::unique_ptr<drivers::GyroDaq> inner)
        : GyroDaq(std::move(name)), inner_(std::move(inner)) {}

  protected:
    Result<void> do_connect() override { return inner_->connect(); }
    Result<void> do_activate() override { return inner_->activate(); }
    void do_deactivate() override { inner_->deactivate(); }
    void do_disconnect() override { inner_->disconnect(); }
    Result<void> do_zero() override { return inner_->zero(); }
    Result<drivers::GyroSample> do_read_latched(std::uint32_t trigger, Seconds timeout) override {
        return inner_->read_latched(trigger, timeout);
    }
    Result<void> do_start_stream(double rate_hz) override { return inner_->start_stream(rate_hz); }
    Result<void> do_stop_stream() override { return inner_->stop_stream(); }
    Result<std::vector<drivers::GyroSample>> do_take_samples() override {
        return inner_->take_samples();
    }
    Result<void> do_software_trigger(std::uint32_t trigger) override {
        return inner_->software_trigger(trigger);
    }

  private:
    std::unique_ptr<drivers::GyroDaq> inner_;
};

// Forwards to the simulated gyro, but reports the count n at an even trigger and n + 1 at an
// odd one, as a count sitting on a pulse edge does.
class EdgeCountGyro : public ForwardingGyro {
  public:
    static constexpr std::int64_t kBase = 166'200;
    explicit EdgeCountGyro(std::unique_ptr<drivers::GyroDaq> inner)
        : ForwardingGyro("edge", std::move(inner)) {}

  protected:
    Result<drivers::GyroSample> do_read_latched(std::uint32_t trigger, Seconds timeout) override {
        auto s = ForwardingGyro::do_read_latched(trigger, timeout);
        if (s) {
            s.value().counts = kBase + static_cast<std::int64_t>(trigger % 2U);
        }
        return s;
    }
};

TEST_F(RunnerOnSim, AKReadingKeepsTheFractionOfItsMeanCount) {
    // Issue 11.1: a 1 s average at 10 samples/s is ten consecutive triggers, five odd and five
    // even, so the counts are five 166200 and five 166201: their mean is 166200.5, and the
    // half count (3 ppm of Kᵢ at 60°) must not be rounded away.
    devices_.gyro = std::make_unique<EdgeCountGyro>(std::move(devices_.gyro));
    const engine::Plan plan = compile(R"(procedure: k-edge
spec_clause: "7.1"
steps:
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 60 deg, rate: 60 deg/s }
      - settle: 2 s
      - sample: { item: K, point: 60 deg, average: 1 s }
)");
    Runner runner(plan, limits_, devices_, clock_);
    ASSERT_TRUE(runner.run().ok());
    ASSERT_EQ(runner.readings().size(), 1U);
    ASSERT_TRUE(runner.readings()[0].gyro_counts.has_value());
    EXPECT_DOUBLE_EQ(*runner.readings()[0].gyro_counts, 166'200.5);
}

// Forwards to the simulated gyro, but each latched read costs `kLatency` of station time first,
// as a real link's round trips do (a trigger, a latch request and its read-back).
class SlowLatchGyro : public ForwardingGyro {
  public:
    static constexpr auto kLatency = std::chrono::milliseconds(4);
    SlowLatchGyro(std::unique_ptr<drivers::GyroDaq> inner, Clock& clock)
        : ForwardingGyro("slow", std::move(inner)), clock_(clock) {}

  protected:
    Result<drivers::GyroSample> do_read_latched(std::uint32_t trigger, Seconds timeout) override {
        clock_.sleep_for(kLatency);
        return ForwardingGyro::do_read_latched(trigger, timeout);
    }

  private:
    Clock& clock_;
};

TEST_F(RunnerOnSim, LatchRoundTripsDoNotStretchAReadingsWindow) {
    // Two 1 s readings back to back, each latch costing 4 ms. Triggers fire at the window's
    // start + k × 0.1 s, so the second window starts exactly 1 s after the first, and its ten
    // triggers (hence the mean time t_s of its samples) 1 s after the first's. Had each latch
    // pushed the next trigger on, a window would be 10 × (0.1 + 0.004) = 1.04 s and the
    // difference 1.04 s: 3 % of every reading, 0.12 s of a 12 s procedure.
    devices_.gyro = std::make_unique<SlowLatchGyro>(std::move(devices_.gyro), clock_);
    const engine::Plan plan = compile(R"(procedure: slow-latch
spec_clause: "7.4"
steps:
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 30 deg, rate: 60 deg/s }
      - settle: 2 s
      - sample: { item: E, point: 30 deg, average: 1 s }
      - sample: { item: E, point: 30 deg, average: 1 s }
)");
    Runner runner(plan, limits_, devices_, clock_);
    ASSERT_TRUE(runner.run().ok());
    ASSERT_EQ(runner.readings().size(), 2U);
    EXPECT_NEAR(*runner.readings()[1].t_s - *runner.readings()[0].t_s, 1.0, 1e-9);
}

// Two compensations for "up" around a run, then a re-pointing north and one for north.
constexpr const char* kCompensated = R"(procedure: compensated
spec_clause: "7"
steps:
  - earth_rate_compensation: {}
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 30 deg, rate: 60 deg/s }
      - settle: 2 s
      - sample: { item: E, point: 30 deg, average: 1 s }
  - earth_rate_compensation: {}
  - set_pointing: north
  - earth_rate_compensation: {}
)";

TEST_F(RunnerOnSim, TheOperatorSetsTheEarthRateCompensationOncePerPointing) {
    // Issue 11.5: with gyro.earth_rate_compensation: operator the step asks for the
    // compensation of the pointing in force, stating the Earth rate along the axis at the
    // site (sim.yaml: φ = 40°; up: Ωe·sin 40° = 15.041067 × 0.642788 = 9.668 °/h; north:
    // Ωe·cos 40° = 11.522 °/h), records it, and does not ask again for the same pointing.
    limits_.earth_rate_compensation = engine::StationLimits::Compensation::operator_set;
    const engine::Plan plan = compile(kCompensated);
    Runner runner(plan, limits_, devices_, clock_);
    std::vector<std::string> prompts;
    runner.on_prompt([&](const std::string& text) {
        prompts.push_back(text);
        return true;
    });
    ASSERT_TRUE(runner.run().ok());
    ASSERT_EQ(prompts.size(), 2U);  // up and north (the sim points its own axis)
    EXPECT_THAT(prompts[0], HasSubstr("Earth-rate compensation for the axis up"));
    EXPECT_THAT(prompts[0], HasSubstr("9.668"));
    EXPECT_THAT(prompts[1], HasSubstr("axis north"));
    EXPECT_THAT(prompts[1], HasSubstr("11.52"));
    std::vector<std::string> records;
    for (const auto& f : runner.flags()) {
        if (f.code == "earth_rate_compensation") {
            records.push_back(f.message);
        }
    }
    ASSERT_EQ(records.size(), 2U);
    EXPECT_THAT(records[0], HasSubstr("axis up: set by the operator"));
    EXPECT_THAT(records[1], HasSubstr("axis north: set by the operator"));
}

TEST_F(RunnerOnSim, AnUnconfirmedCompensationStopsAndNoneIsFlagged) {
    limits_.earth_rate_compensation = engine::StationLimits::Compensation::operator_set;
    const engine::Plan plan = compile(kCompensated);
    Runner refused(plan, limits_, devices_, clock_);
    refused.on_prompt([](const std::string&) { return false; });
    const auto r = refused.run();
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(r.error().message, HasSubstr("did not confirm"));
    EXPECT_TRUE(refused.readings().empty());

    limits_.earth_rate_compensation = engine::StationLimits::Compensation::none;
    const engine::Plan plain = compile(kCompensated);
    Runner none(plain, limits_, devices_, clock_);
    none.on_prompt([](const std::string&) { return true; });
    ASSERT_TRUE(none.run().ok());
    std::size_t uncompensated = 0;
    for (const auto& f : none.flags()) {
        uncompensated += f.code == "earth_rate_uncompensated" ? 1U : 0U;
    }
    EXPECT_EQ(uncompensated, 2U);
}

}  // namespace
}  // namespace gyrocal::runner

namespace gyrocal::runner {
namespace {

// An immediate pause stops the table with its deceleration; a resume (a new runner on the same,
// still active devices) may come before it stands still. The runner waits for standstill
// instead of commanding a move the controller refuses ("table is moving"), which faulted the
// session: found by daemon.http.plain's pause and resume over HTTP.
TEST_F(RunnerOnSim, AResumedRunWaitsForTheTableToStopBraking) {
    const engine::Plan plan = compile(kTwoRuns);
    {
        Runner first(plan, limits_, devices_, clock_);
        first.on_prompt([](const std::string&) { return true; });
        ASSERT_TRUE(first.run().ok());  // the devices are active now, as after a pause
    }
    // Spinning at 60 °/s, then stopped: at 120 °/s² it brakes for 0.5 s of station time.
    ASSERT_TRUE(devices_.turntable->spin(AngularRate::deg_per_s(60.0)).ok());
    clock_.advance(std::chrono::seconds(2));
    ASSERT_TRUE(devices_.turntable->stop().ok());
    ASSERT_TRUE(devices_.turntable->status().value().moving);
    Runner resumed(plan, limits_, devices_, clock_);
    resumed.on_prompt([](const std::string&) { return true; });
    const auto r = resumed.run();
    EXPECT_TRUE(r.ok()) << r.error().describe();
    EXPECT_EQ(resumed.readings().size(), 2U);
}

}  // namespace
}  // namespace gyrocal::runner

namespace gyrocal::runner {
namespace {

// Issue 27 item 1: a static record of 25 s at 100 Hz, after its run's zero.
constexpr const char* kStatic = R"(procedure: static
spec_clause: supplementary
steps:
  - run:
      - zero: [turntable, gyro]
      - static_record: { duration: 25 s, rate_hz: 100 }
)";

TEST_F(RunnerOnSim, AStaticRecordIsHandedOverInChunksOfAThousandGapFree) {
    const engine::Plan plan = compile(kStatic);
    Runner r(plan, limits_, devices_, clock_);
    std::vector<StaticChunk> chunks;
    r.on_static_chunk([&](const StaticChunk& c) -> Result<void> {
        chunks.push_back(c);
        return {};
    });
    const double t0 = seconds_between(Clock::time_point{}, clock_.now());
    ASSERT_TRUE(r.run().ok());
    // 2500 samples: two whole chunks and the last 500.
    ASSERT_EQ(chunks.size(), 3U);
    const std::vector<std::size_t> sizes{chunks[0].counts.size(), chunks[1].counts.size(),
                                         chunks[2].counts.size()};
    EXPECT_EQ(sizes, (std::vector<std::size_t>{1000, 1000, 500}));
    for (std::size_t i = 0; i < chunks.size(); ++i) {
        EXPECT_EQ(chunks[i].segment, 0);
        EXPECT_EQ(chunks[i].chunk, static_cast<std::int64_t>(i));
        EXPECT_EQ(chunks[i].first_sample, static_cast<std::int64_t>(1000 * i));
        EXPECT_DOUBLE_EQ(chunks[i].rate_hz, 100.0);
    }
    // The samples are 10 ms apart: the second chunk starts 10 s after the first.
    EXPECT_NEAR(chunks[1].t0_s - chunks[0].t0_s, 10.0, 1e-6);
    EXPECT_GE(chunks[0].t0_s, t0);
    // At rest the counts grow at the Earth rate along the vertical, compensated or not in the
    // angle output but not in the counts: Ωe·sin 40° · 2768 counts/° = 7.434 counts/s, so
    // 25 s hold 186 counts, give or take the noise and the counter's steps.
    const double earth =
        7.292115e-5 * 180.0 / std::numbers::pi * 3600.0 * std::sin(40.0 * std::numbers::pi / 180.0);
    EXPECT_NEAR(static_cast<double>(chunks[2].counts.back()), earth / 3600.0 * 2768.0 * 25.0, 3.0);
}

TEST_F(RunnerOnSim, AResumedStaticRecordIsANewSegmentForWhatIsLeft) {
    const engine::Plan plan = compile(kStatic);
    Runner r(plan, limits_, devices_, clock_);
    std::vector<StaticChunk> chunks;
    r.on_static_chunk([&](const StaticChunk& c) -> Result<void> {
        chunks.push_back(c);
        return {};
    });
    // The journal holds two segments, 20 s of samples: segment 2 records the last 5 s.
    r.on_static_resume([](std::size_t, std::size_t) { return StaticResume{2, 20.0}; });
    ASSERT_TRUE(r.run().ok());
    ASSERT_EQ(chunks.size(), 1U);
    EXPECT_EQ(chunks[0].segment, 2);
    EXPECT_EQ(chunks[0].chunk, 0);
    EXPECT_EQ(chunks[0].first_sample, 0);
    EXPECT_EQ(chunks[0].counts.size(), 500U);
}

TEST_F(RunnerOnSim, AStaticChunkTheJournalRefusesStopsTheRunner) {
    const engine::Plan plan = compile(kStatic);
    Runner r(plan, limits_, devices_, clock_);
    r.on_static_chunk(
        [](const StaticChunk&) -> Result<void> { return make_error(Errc::io, "disk full"); });
    const auto result = r.run();
    ASSERT_FALSE(result.ok());
    EXPECT_THAT(result.error().message, HasSubstr("disk full"));
}

}  // namespace
}  // namespace gyrocal::runner
