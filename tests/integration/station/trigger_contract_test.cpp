// The trigger contract (docs/devices.md "Trigger contract") on the in-process simulated station,
// made from config/sim.yaml by the plugins with the station file's trigger and latch changed and
// the simulator's coupling between the devices switched off (sim.coupled_trigger: false), so that
// the table latches only when told and the gyro only on its own trigger, as separate
// controllers do. Issue 10 items 1, 2 and 4; issue 16 items 2 and 3.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/runner/runner.hpp"
#include "gyrocal/sim/sim_station.hpp"
#include "gyrocal/station/station.hpp"
#include "temp_file.hpp"

namespace gyrocal::runner {
namespace {

using ::testing::HasSubstr;

const std::string kStationFile = std::string{GYROCAL_SOURCE_DIR} + "/config/sim.yaml";

// Two 7.4-style runs. Run 1: 0→30° at 60 °/s with 120 °/s² takes 1 s (0.5 s up to 60 °/s over
// 15°, 0.5 s down), 2 s settle, its reading's ten triggers over 1 s: it ends near 4.1 s. Run
// 2: back to 0° (1 s), 0→60° (1.5 s), 2 s settle, its reading from about 8.6 s to 9.6 s.
constexpr const char* kTwoRuns = R"(procedure: two-runs
spec_clause: "7.4"
steps:
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 30 deg, rate: 60 deg/s }
      - settle: 2 s
      - sample: { item: E, point: 30 deg, average: 1 s }
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - move_to: { angle: 60 deg, rate: 60 deg/s }
      - settle: 2 s
      - sample: { item: E, point: 60 deg, average: 1 s }
)";

class TriggerContract : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_TRUE(registry_.load_directory(GYROCAL_PLUGIN_BUILD_DIR).empty());
    }

    // config/sim.yaml with `edit` applied to its document, made into devices.
    void make_station(const std::function<void(YAML::Node&)>& edit) {
        YAML::Node root = YAML::LoadFile(kStationFile);
        edit(root);
        std::ostringstream text;
        text << root;
        station_ = station::parse_station(text.str(), kStationFile, &registry_);
        devices_ = station::make_devices(station_, registry_, clock_);
    }
    static void decoupled(YAML::Node& root) { root["sim"]["coupled_trigger"] = false; }
    static void host_trigger(YAML::Node& root) {
        root["trigger"]["driver"] = YAML::Load("{ type: host-trigger }");
    }

    engine::Plan compile(const std::string& yaml) {
        const auto file = dir_.write("p.yaml", yaml);
        auto r = engine::compile_procedure(file, station_.limits);
        for (const auto& e : r.errors) {
            ADD_FAILURE() << e.describe();
        }
        return r.plan;
    }
    sim::SimStation& sim() {
        return *std::static_pointer_cast<sim::SimStation>(devices_.host->shared.at("sim.station"));
    }
    std::vector<std::string> flag_codes(const Runner& runner) {
        std::vector<std::string> codes;
        for (const auto& f : runner.flags()) {
            codes.push_back(f.code);
        }
        return codes;
    }

    drivers::PluginRegistry registry_;
    VirtualClock clock_;
    station::Station station_;
    drivers::StationDevices devices_;
    test::TempDir dir_;
};

TEST_F(TriggerContract, AHostTriggerReachesTheGyroAndLatchesTheTableByCommand) {
    make_station([](YAML::Node& root) {
        decoupled(root);
        host_trigger(root);
    });
    // Decoupled, the sim table defaults to latch: command; the host trigger reaches the DAQ
    // by its software trigger and the table by its latch request.
    EXPECT_EQ(devices_.turntable->latch_mode(), drivers::LatchMode::command);
    EXPECT_FALSE(devices_.trigger->reaches_daq());
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, station_.limits, devices_, clock_);
    const auto r = runner.run();
    ASSERT_TRUE(r.ok()) << r.error().describe();
    ASSERT_EQ(runner.readings().size(), 2U);
    // Latched at rest on the target: the mean of ten latches is the target itself.
    EXPECT_DOUBLE_EQ(*runner.readings()[0].table_deg, 30.0);
    EXPECT_DOUBLE_EQ(*runner.readings()[1].table_deg, 60.0);
    EXPECT_TRUE(runner.flags().empty()) << runner.flags().front().message;
    // 20 triggers, each latching the table under its own id: the last one is 20.
    ASSERT_TRUE(sim().table_latch().has_value());
    EXPECT_EQ(sim().table_latch()->trigger_id, 20U);
    // Each trigger is one latch request to the table and one software trigger to the DAQ:
    // the trigger counts 2 × 20 target calls.
    EXPECT_EQ(devices_.trigger->stats().requests, 40U);
}

TEST_F(TriggerContract, NoTriggerInTheFileIsTheHostsTrigger) {
    make_station([](YAML::Node& root) {
        decoupled(root);
        root.remove("trigger");
    });
    ASSERT_NE(devices_.trigger, nullptr);
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, station_.limits, devices_, clock_);
    ASSERT_TRUE(runner.run().ok());
    EXPECT_EQ(runner.readings().size(), 2U);
    EXPECT_TRUE(runner.flags().empty());
}

TEST_F(TriggerContract, ATableThatIsNotLatchedIsReadAndFlaggedWithItsSkew) {
    // latch: hardware on a decoupled simulator: the sim trigger line reaches only the DAQ, so
    // no latch is there to read back; the position is read at once and the reading flagged.
    make_station([](YAML::Node& root) {
        decoupled(root);
        root["turntable"]["driver"]["latch"] = "hardware";
    });
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, station_.limits, devices_, clock_);
    const auto r = runner.run();
    ASSERT_TRUE(r.ok()) << r.error().describe();
    ASSERT_EQ(runner.readings().size(), 2U);
    EXPECT_DOUBLE_EQ(*runner.readings()[1].table_deg, 60.0);
    EXPECT_THAT(flag_codes(runner), ::testing::ElementsAre("table_unlatched", "table_unlatched"));
    // On the virtual clock the read is at the trigger's instant: 0 ms of skew, ten triggers.
    EXPECT_THAT(runner.flags()[0].message, HasSubstr("reading 1: the table's position was read, "
                                                     "not latched, at 10 trigger(s), up to 0 ms"));
}

TEST_F(TriggerContract, LatchNoneIsReadAtTheTriggerAndFlagged) {
    make_station([](YAML::Node& root) {
        decoupled(root);
        host_trigger(root);
        root["turntable"]["driver"]["latch"] = "none";
    });
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, station_.limits, devices_, clock_);
    ASSERT_TRUE(runner.run().ok());
    ASSERT_EQ(runner.flags().size(), 2U);
    EXPECT_THAT(runner.flags()[1].message, HasSubstr("(the table has no latch (latch: none))"));
    // Nothing asked the table to latch.
    EXPECT_FALSE(sim().table_latch().has_value());
}

TEST_F(TriggerContract, AGyroFaultBitMidRunIsADeviceFaultAndItsReadingIsNotCommitted) {
    // The instrument reports a fault from 6 s on: after run 1's reading, before run 2's.
    make_station([](YAML::Node& root) {
        decoupled(root);
        host_trigger(root);
        root["sim"]["faults"]["gyro_status"] =
            YAML::Load("[{ status: fault, start_s: 6, duration_s: 100 }]");
    });
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, station_.limits, devices_, clock_);
    std::vector<std::size_t> committed_runs;
    runner.on_reading([&](const ReadingRecord& record) -> Result<void> {
        committed_runs.push_back(record.run);
        return {};
    });
    const auto r = runner.run();
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::fault);
    EXPECT_THAT(r.error().message, HasSubstr("gyro: the instrument reports a fault at trigger"));
    // 0x81: latched (0x01) and fault (0x80). Only run 1's reading reached the journal.
    EXPECT_EQ(committed_runs, std::vector<std::size_t>{0});
    EXPECT_FALSE(sim().table().status.moving);
}

TEST_F(TriggerContract, WarmUpIsFlaggedNotAFault) {
    make_station([](YAML::Node& root) {
        decoupled(root);
        host_trigger(root);
        root["sim"]["faults"]["gyro_status"] =
            YAML::Load("[{ status: warmup, start_s: 0, duration_s: 6 }]");
    });
    const engine::Plan plan = compile(kTwoRuns);
    Runner runner(plan, station_.limits, devices_, clock_);
    ASSERT_TRUE(runner.run().ok());
    // Run 1's reading (3–4.1 s) is in the warm-up window, run 2's (8.6 s on) is not.
    EXPECT_THAT(flag_codes(runner), ::testing::ElementsAre("gyro_warmup"));
    EXPECT_THAT(runner.flags()[0].message, HasSubstr("reading 1: the instrument reported warm-up"));
}

TEST_F(TriggerContract, ALatchTheMapCannotDoIsRefusedWhenTheStationIsLoaded) {
    YAML::Node root = YAML::LoadFile(kStationFile);
    root["turntable"]["driver"]["latch"] = "sometimes";
    std::ostringstream text;
    text << root;
    try {
        const station::Station s = station::parse_station(text.str(), kStationFile, &registry_);
        (void)station::make_devices(s, registry_, clock_);
        ADD_FAILURE() << "latch: sometimes was accepted";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("turntable.driver.latch"));
    }
}

// Clause 7.1's six K runs (60° … 360° at 60 °/s, returns at 300 °/s) on the simulated gyro.
struct KRun {
    std::vector<analysis::RawReading> readings;
    std::optional<Error> error;
};

class CounterWidth : public TriggerContract {
  protected:
    KRun run_k(int counter_bits, std::optional<double> counts_per_deg) {
        make_station([&](YAML::Node& root) {
            root["sim"]["gyro"]["counter_bits"] = counter_bits;
            if (counts_per_deg) {
                root["gyro"]["counts_per_deg"] = *counts_per_deg;
            }
        });
        const auto file =
            std::string{GYROCAL_SOURCE_DIR} + "/procedures/clause7/k-scale-factor.yaml";
        auto c = engine::compile_procedure(file, station_.limits);
        EXPECT_TRUE(c.ok());
        Runner runner(c.plan, station_.limits, devices_, clock_);
        KRun out;
        if (auto r = runner.run(); !r) {
            out.error = r.error();
        }
        out.readings = runner.readings();
        return out;
    }
};

TEST_F(CounterWidth, ASixteenBitCounterIsFollowedThroughEveryMove) {
    // 2768 counts/°: a 16-bit counter wraps every 65536/2768 = 23.7°, 15 times in the 360°
    // run. Followed (streamed through each move), the unwrapped counts are those of a 32-bit
    // counter on the same physics, count for count: the same station, seed and schedule.
    const KRun wide = run_k(32, 2768.0);
    const KRun narrow = run_k(16, 2768.0);
    ASSERT_FALSE(wide.error) << wide.error->describe();
    ASSERT_FALSE(narrow.error) << narrow.error->describe();
    ASSERT_EQ(narrow.readings.size(), 6U);
    ASSERT_EQ(wide.readings.size(), 6U);
    for (std::size_t i = 0; i < 6; ++i) {
        const double theta = 60.0 * static_cast<double>(i + 1);
        EXPECT_EQ(*narrow.readings[i].gyro_counts, *wide.readings[i].gyro_counts) << theta;
        // And each Kᵢ = Cᵢ/θᵢ is the sim's 2768 · (1 + 0.4 ppm) within its quantisation and
        // the stated errors, once θᵢ is taken in inertial space (docs/metrology.md "The formulas"):
        // the axis up at 40°, Ω = 7.292115e-5 rad/s · sin 40° = 2.6858e-3 °/s over the reading's
        // t_s (4–10 s, 30 to 75 counts). Bound: ±1 count of the zero and the reading, the 0.5″
        // nonlinearity (2768 · 0.5/3600 = 0.38 count), 0.1 count for bias and noise, over θ.
        const double omega_deg_s = 7.292115e-5 * 180.0 / M_PI * std::sin(40.0 * M_PI / 180.0);
        const double inertial = theta + omega_deg_s * *narrow.readings[i].t_s;
        const double k_i = *narrow.readings[i].gyro_counts / inertial;
        const double bound = (1.0 + 0.39 + 0.1) / theta;
        EXPECT_NEAR(k_i, 2768.0 * (1.0 + 0.4e-6), bound) << theta;
    }
}

TEST_F(CounterWidth, ASixteenBitCounterWithoutTheScaleFactorIsRefusedBeforeItMoves) {
    const KRun narrow = run_k(16, std::nullopt);
    ASSERT_TRUE(narrow.error);
    EXPECT_EQ(narrow.error->code, Errc::invalid_state);
    EXPECT_THAT(narrow.error->message,
                HasSubstr("16-bit counter can wrap unseen during a move: the station file must "
                          "give gyro.counts_per_deg"));
    EXPECT_TRUE(narrow.readings.empty());
}

}  // namespace
}  // namespace gyrocal::runner
