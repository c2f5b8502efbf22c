// serial-turntable's hang-up on a request that must not be repeated blindly (issue 24.4,
// docs/protocols.md "A hang-up on a request that must not be repeated blindly"): the
// simulator's controller executes a TRG or an MVR and hangs up instead of answering; the pty
// comes back at the same path 300 ms later (a symlink re-pointed, as udev does), the same
// controller behind it. The driver reads the state back (LAT?, TGT?) and neither fails nor
// repeats the request. Quiet params: the encoder reads the target exactly.

#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "gyrocal/drivers/serial/line_turntable.hpp"
#include "gyrocal/sim/line_turntable_server.hpp"
#include "gyrocal/sim/serial_gyro_server.hpp"
#include "line_variants.hpp"
#include "quiet_params.hpp"

namespace gyrocal::drivers::serial {
namespace {

using namespace std::chrono_literals;

class LineHangUp : public ::testing::TestWithParam<LineDriver> {
  protected:
    void SetUp() override {
        first_->start();
        std::filesystem::create_directories(dir_);
        std::filesystem::remove(link_);
        std::filesystem::create_symlink(first_->endpoint(), link_);
        TurntableParams p;
        p.link.device = link_.string();
        p.link.timeout_ms = 200;
        p.link.retries = 2;
        p.link.poll_interval_ms = 10;
        p.latch = LatchMode::command;
        log_ = std::make_shared<spdlog::logger>("test", sink_);
        table_ = make_line_table(GetParam(), p, clock_, log_);
        ASSERT_TRUE(table_->connect().ok());
        ASSERT_TRUE(table_->activate().ok());
    }
    void TearDown() override {
        if (replug_.joinable()) {
            replug_.join();
        }
        table_->disconnect();
        if (first_) {
            first_->stop();
        }
        second_.stop();
        std::filesystem::remove_all(dir_);
    }
    // The next command is executed and not answered; the pty is back 300 ms later. The link
    // goes with the device, as udev removes /dev/serial/by-id/… at the unplug (the driver's
    // open descriptor does not need it): left pointing at the dead /dev/pts/N, it would lead
    // the driver's reopen to whatever pty the kernel hands that index to next — under ctest -j
    // another test's simulator, whose LAT? showed no latch 7, took a second TRG 7 and latched
    // its own table at 0° (the race this test was disabled for).
    void hang_up_at_next_command() {
        first_faults_.close_after_command = 1;
        std::filesystem::remove(link_);
        replug_ = std::thread([this] {
            std::this_thread::sleep_for(300ms);
            second_.start();
            const auto tmp = dir_ / "ttyUSB0.new";
            std::filesystem::remove(tmp);
            std::filesystem::create_symlink(second_.endpoint(), tmp);
            std::filesystem::rename(tmp, link_);
        });
    }
    bool logged(const std::string& text) const {
        for (const auto& line : sink_->last_formatted()) {
            if (line.find(text) != std::string::npos) {
                return true;
            }
        }
        return false;
    }

    VirtualClock clock_;
    sim::SimStation station_{sim::test::quiet_params(), clock_};
    sim::LinkFaults first_faults_;
    sim::LinkFaults second_faults_;
    std::unique_ptr<sim::LineTurntableServer> first_ =
        std::make_unique<sim::LineTurntableServer>(station_, first_faults_);
    sim::LineTurntableServer second_{station_, second_faults_};
    std::filesystem::path dir_ = std::filesystem::temp_directory_path() /
                                 ("gyrocal-line-hangup-" + std::to_string(::getpid()));
    std::filesystem::path link_ = dir_ / "ttyUSB0";
    std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_ =
        std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
    std::shared_ptr<spdlog::logger> log_;
    std::unique_ptr<Turntable> table_;
    std::thread replug_;
};

TEST_P(LineHangUp, ATrgExecutedBeforeTheHangUpIsTakenNotRepeated) {
    ASSERT_TRUE(table_->move_to(Angle::degrees(30.0), AngularRate::deg_per_s(60.0)).ok());
    clock_.sleep_for(2s);  // 30° at 60 °/s, 120 °/s²: 0.5 s up, 0.5 s down
    // The table at rest at 30° before the hang-up, as the runner has it before a reading: on
    // a loaded machine the server's thread may take the move later than the clock's step.
    for (int i = 0; i < 50; ++i) {
        auto at = table_->position();
        ASSERT_TRUE(at.ok()) << at.error().describe();
        if (std::abs(at.value().angle.deg() - 30.0) < 1e-9) {
            break;
        }
        clock_.sleep_for(100ms);
    }
    hang_up_at_next_command();
    auto r = table_->position_latch()->request_latch(7);
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_EQ(table_->stats().reconnects, 1U);
    EXPECT_EQ(table_->state(), DeviceState::active);
    // Each driver says it in its own words; both read the latch back before deciding.
    EXPECT_TRUE(
        GetParam() == LineDriver::native
            ? logged("LAT? shows latch 7: the TRG was executed, not sent again")
            : logged("latch 7; reopened, the controller shows it: executed, not sent again"));
    auto p = table_->position_latch()->latched_position(7);
    ASSERT_TRUE(p.ok()) << p.error().describe();
    EXPECT_NEAR(p.value().angle.deg(), 30.0, 1e-9);
    EXPECT_EQ(station_.table_latch()->trigger_id, 7U);
}

// Another device back at the path (here the simulator's gyro DAQ, which answers no IDN?): the
// driver's IDN? after the reopen fails, so it neither reads that device's state as the
// controller's nor sends it the TRG again. Both drivers ask who answers after every reopen
// (the protocol file's identify operation for stream-turntable).
TEST_P(LineHangUp, AnotherDeviceAtThePathIsNotTakenForTheController) {
    sim::LinkFaults gyro_faults;
    sim::SerialGyroServer gyro{station_, gyro_faults};
    gyro.start();
    first_faults_.close_after_command = 1;
    std::filesystem::remove(link_);
    std::filesystem::create_symlink(gyro.endpoint(), link_);
    auto r = table_->position_latch()->request_latch(7);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_NE(r.error().message.find("reopened after it"), std::string::npos) << r.error().message;
    EXPECT_FALSE(logged("TRG was not executed, sent again"));
    table_->disconnect();
    gyro.stop();
}

TEST_P(LineHangUp, AnMvrAcceptedBeforeTheHangUpMovesOnce) {
    hang_up_at_next_command();
    auto r = table_->move_by(Angle::degrees(10.0), AngularRate::deg_per_s(60.0));
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_TRUE(logged("the move was accepted, not sent again"));
    clock_.sleep_for(2s);
    // Once: 10°, not 20°.
    EXPECT_EQ(station_.truth().moves, 1U);
    EXPECT_NEAR(station_.table().position_deg, 10.0, 1e-9);
    EXPECT_NEAR(station_.table().target_deg, 10.0, 1e-9);
}

// A MOV executed, its reply lost in the hang-up: the MOV sent again after the reopen finds the
// table moving and is refused (ERR 1); TGT? shows the target sent, so the move is taken as
// accepted, not failed, and the table moves once (seen under ctest -j4, where the peer's
// timed hang-up fell on a MOV).
TEST_P(LineHangUp, AMovExecutedBeforeTheHangUpIsNotFailedWhenItsRepeatIsRefused) {
    hang_up_at_next_command();
    auto r = table_->move_to(Angle::degrees(30.0), AngularRate::deg_per_s(60.0));
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_EQ(table_->stats().reconnects, 1U);
    EXPECT_TRUE(logged("the repeated MOV was refused while it runs: the move was accepted") ||
                logged("the repeated move was refused while it runs: the move was accepted"));
    clock_.sleep_for(2s);
    EXPECT_EQ(station_.truth().moves, 1U);
    EXPECT_NEAR(station_.table().target_deg, 30.0, 1e-9);
}

// The controller gone before the MOV is written (the write fails), back 300 ms later, longer
// than the 200 ms reply timeout: the reply is awaited from the send after the reopen, so the
// MOV goes out once and its OK is taken (before, the deadline counted from the failed write
// had passed, the OK was discarded and the MOV sent again, refused as the first one ran).
TEST_P(LineHangUp, AReplyAfterALongReopenIsAwaitedFromTheSendThatMadeIt) {
    first_.reset();  // its pty closed: the driver's next write fails
    std::filesystem::remove(link_);
    replug_ = std::thread([this] {
        std::this_thread::sleep_for(300ms);
        second_.start();
        const auto tmp = dir_ / "ttyUSB0.new";
        std::filesystem::remove(tmp);
        std::filesystem::create_symlink(second_.endpoint(), tmp);
        std::filesystem::rename(tmp, link_);
    });
    auto r = table_->move_to(Angle::degrees(30.0), AngularRate::deg_per_s(60.0));
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_EQ(table_->stats().reconnects, 1U);
    EXPECT_EQ(table_->stats().retries, 0U);
    clock_.sleep_for(2s);
    EXPECT_EQ(station_.truth().moves, 1U);
    EXPECT_NEAR(station_.table().position_deg, 30.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Lines, LineHangUp,
                         ::testing::Values(LineDriver::native, LineDriver::stream),
                         line_driver_name);

}  // namespace
}  // namespace gyrocal::drivers::serial
