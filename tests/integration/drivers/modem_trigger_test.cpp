// modem-trigger. A Linux pseudo-terminal has no modem control lines: TIOCMGET and TIOCMBIS on
// a pty slave fail with ENOTTY ("Inappropriate ioctl for device"), and libserial's SetRTS /
// SetDTR throw that as std::runtime_error. So on a pty the driver can only show that it says so
// clearly; the pulse itself needs a real UART, named by GYROCAL_TEST_MODEM_TTY (skipped
// otherwise, with the reason).

#include "gyrocal/drivers/serial/modem_trigger.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>

#include "gyrocal/sim/pty.hpp"

namespace gyrocal::drivers::serial {
namespace {

using namespace std::chrono_literals;

ModemTriggerParams trigger_params(const std::string& device, ModemLine line) {
    ModemTriggerParams p;
    p.device = device;
    p.line = line;
    p.pulse_ms = 2.0;
    return p;
}

TEST(ModemTriggerOnPty, APtyReallyHasNoModemLines) {
    // The premise, checked with the bare ioctl and no driver code.
    sim::Pty pty;
    const int fd = ::open(pty.slave_path().c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    int bits = 0;
    errno = 0;
    EXPECT_EQ(::ioctl(fd, TIOCMGET, &bits), -1);
    EXPECT_EQ(errno, ENOTTY);
    int rts = TIOCM_RTS;
    errno = 0;
    EXPECT_EQ(::ioctl(fd, TIOCMBIS, &rts), -1);
    EXPECT_EQ(errno, ENOTTY);
    ::close(fd);
}

TEST(ModemTriggerOnPty, ConnectSaysTheLineCannotBeDriven) {
    sim::Pty pty;
    for (const ModemLine line : {ModemLine::rts, ModemLine::dtr}) {
        VirtualClock clock;
        ModemTrigger trigger{"trigger", trigger_params(pty.slave_path(), line), clock};
        auto r = trigger.connect();
        ASSERT_FALSE(r.ok());
        EXPECT_EQ(r.error().code, Errc::not_supported);
        const std::string& m = r.error().message;
        EXPECT_NE(m.find(line == ModemLine::rts ? "RTS" : "DTR"), std::string::npos) << m;
        EXPECT_NE(m.find("no modem control lines"), std::string::npos) << m;
        EXPECT_NE(m.find(pty.slave_path()), std::string::npos) << m;
        EXPECT_EQ(trigger.state(), DeviceState::unconfigured);
        // Nothing fires from an unconnected trigger, and no id is used up.
        auto fired = trigger.fire();
        ASSERT_FALSE(fired.ok());
        EXPECT_EQ(fired.error().code, Errc::invalid_state);
        EXPECT_EQ(trigger.stats().errors, 1U);
    }
}

TEST(ModemTriggerOnPty, AMissingDeviceIsAnIoError) {
    VirtualClock clock;
    ModemTrigger trigger{"trigger", trigger_params("/dev/gyrocal-no-such-tty", ModemLine::rts),
                         clock};
    auto r = trigger.connect();
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
}

// A clock that looks at the line while the driver holds the pulse (its only sleep).
class ProbeClock final : public Clock {
  public:
    ProbeClock(int fd, int bit) : fd_(fd), bit_(bit) {}
    time_point now() const override { return inner_.now(); }
    void sleep_for(duration d) override {
        int bits = 0;
        if (::ioctl(fd_, TIOCMGET, &bits) == 0) {
            high_during_pulse_ += (bits & bit_) != 0 ? 1 : 0;
        }
        ++sleeps_;
        inner_.sleep_for(d);
    }
    bool is_virtual() const override { return true; }
    int sleeps_ = 0;
    int high_during_pulse_ = 0;

  private:
    VirtualClock inner_;
    int fd_;
    int bit_;
};

TEST(ModemTriggerHardware, PulsesTheLineWithIdsAndTimestamps) {
    const char* tty = std::getenv("GYROCAL_TEST_MODEM_TTY");
    if (tty == nullptr || *tty == '\0') {
        GTEST_SKIP() << "needs a real UART with modem lines: set GYROCAL_TEST_MODEM_TTY "
                        "(a pty has none, see ModemTriggerOnPty)";
    }
    const int probe = ::open(tty, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    ASSERT_GE(probe, 0) << tty;
    ProbeClock clock{probe, TIOCM_RTS};
    ModemTrigger trigger{"trigger", trigger_params(tty, ModemLine::rts), clock};
    ASSERT_TRUE(trigger.connect().ok());
    ASSERT_TRUE(trigger.activate().ok());
    int bits = 0;
    ASSERT_EQ(::ioctl(probe, TIOCMGET, &bits), 0);
    EXPECT_EQ(bits & TIOCM_RTS, 0);  // released after connect
    const auto t0 = clock.now();
    auto train = trigger.fire_train(3, 10ms);
    ASSERT_TRUE(train.ok()) << train.error().describe();
    ASSERT_EQ(train.value().size(), 3U);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(train.value()[i].id, i + 1);  // ids from 1
        // Leading edges 10 ms apart from t0 (each pulse of 2 ms fits inside its period).
        EXPECT_EQ(train.value()[i].t - t0, std::chrono::milliseconds(10 * i));
    }
    EXPECT_EQ(clock.high_during_pulse_, 3);  // asserted during each of the 3 pulse sleeps
    ASSERT_EQ(::ioctl(probe, TIOCMGET, &bits), 0);
    EXPECT_EQ(bits & TIOCM_RTS, 0);  // released after the last
    trigger.disconnect();
    ::close(probe);
}

}  // namespace
}  // namespace gyrocal::drivers::serial
