// serial-gyro applies the one sequencing rule (protocol/sample_sequencer.hpp, tested there case
// by case): here only that the driver routes a repeat, a late frame and a gap into its samples
// and stats. A scripted DAQ on a pty stands in for the instrument: it acknowledges every
// command, answers a trigger with a latched sample numbered as the test says, and sends the
// streamed samples the test writes.

#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "can_test_support.hpp"  // test::collect, for any GyroDaq
#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/api/protocol/serial_gyro.hpp"
#include "gyrocal/drivers/serial/framed_gyro.hpp"
#include "gyrocal/sim/pty.hpp"

namespace gyrocal::drivers::serial {
namespace {

using namespace std::chrono_literals;

class ScriptedDaq {
  public:
    ScriptedDaq() : thread_([this] { serve(); }) {}
    ScriptedDaq(const ScriptedDaq&) = delete;
    ScriptedDaq& operator=(const ScriptedDaq&) = delete;
    ~ScriptedDaq() {
        stop_ = true;
        thread_.join();
    }

    const std::string& device() const { return pty_.slave_path(); }
    // The wire sequence number of the next latched sample.
    void number_next_latch(std::uint16_t sequence) { latch_sequence_ = sequence; }
    void send_sample(std::uint16_t sequence, std::uint8_t status = protocol::kStatusStreaming,
                     std::uint16_t trigger = 0) {
        protocol::SerialGyroSample s;
        s.sequence = sequence;
        s.status = status;
        s.trigger_id = trigger;
        send(protocol::encode_sample(s));
    }

  private:
    void send(const protocol::SerialFrame& frame) {
        const auto bytes = protocol::encode_frame(frame);
        const std::lock_guard<std::mutex> lock(write_mutex_);
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(pty_.master(), bytes.data() + done, bytes.size() - done);
            if (n > 0) {
                done += static_cast<std::size_t>(n);
            } else if (n < 0 && errno != EAGAIN && errno != EINTR) {
                return;
            } else {
                std::this_thread::sleep_for(1ms);
            }
        }
    }
    void serve() {
        std::uint8_t buf[256];
        while (!stop_) {
            pollfd p{pty_.master(), POLLIN, 0};
            if (::poll(&p, 1, 5) <= 0) {
                continue;
            }
            const ssize_t n = ::read(pty_.master(), buf, sizeof buf);
            if (n <= 0) {
                continue;
            }
            for (const auto& frame :
                 framer_.push(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)))) {
                send(protocol::encode_ack({frame.type, 0}));
                const auto trigger =
                    protocol::decode_u16_argument(frame, protocol::SerialType::trigger);
                if (trigger) {
                    send_sample(latch_sequence_, protocol::kStatusLatched, trigger.value());
                }
            }
        }
    }

    sim::Pty pty_;
    protocol::SerialFramer framer_;
    std::mutex write_mutex_;
    std::atomic<std::uint16_t> latch_sequence_{0};
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

class SerialGyroSequencing : public ::testing::Test {
  protected:
    void SetUp() override {
        ASSERT_TRUE(gyro_.connect().ok());
        ASSERT_TRUE(gyro_.activate().ok());
    }
    // Takes streamed samples until `n` are in (or `real_ms` of real time has passed).
    std::vector<GyroSample> gather(std::size_t n, int real_ms = 1000) {
        std::vector<GyroSample> all;
        test::collect(gyro_, all, n, real_ms);
        return all;
    }
    static GyroParams params(const std::string& device) {
        GyroParams p;
        p.link.device = device;
        p.link.timeout_ms = 200;
        return p;
    }

    ScriptedDaq daq_;
    VirtualClock clock_;
    FramedGyro gyro_{"gyro", params(daq_.device()), clock_};
};

TEST_F(SerialGyroSequencing, ARepeatIsADuplicateAndALateFrameIsDiscarded) {
    // 100 twice (a repeat: once it came out twice and numbered the next 102), 103 (102
    // lost), 102 (late: stays lost), 104.
    for (const int seq : {100, 100, 101, 103, 102, 104}) {
        daq_.send_sample(static_cast<std::uint16_t>(seq));
    }
    const auto s = gather(4);
    ASSERT_EQ(s.size(), 4U);
    EXPECT_EQ(s[0].sequence, 100U);
    EXPECT_EQ(s[1].sequence, 101U);
    EXPECT_EQ(s[2].sequence, 103U);
    EXPECT_EQ(s[2].lost_before, 1U);
    EXPECT_EQ(s[3].sequence, 104U);
    EXPECT_EQ(s[3].lost_before, 0U);
    EXPECT_TRUE(gather(1, 50).empty());  // nothing more: the repeat and the late one are gone
    const DeviceStats st = gyro_.stats();
    EXPECT_EQ(st.frames_lost, 1U);
    EXPECT_EQ(st.frames_duplicate, 1U);
    EXPECT_EQ(st.frames_late, 1U);
    EXPECT_EQ(st.errors, 0U);
}

TEST_F(SerialGyroSequencing, ALossBeforeTheZerosBaselineSampleIsToldOnTheNextSample) {
    daq_.send_sample(1);
    daq_.send_sample(2);
    ASSERT_EQ(gather(2).size(), 2U);
    // The zero's baseline latch comes as 5: 3 and 4 are lost before a sample only the driver
    // sees, so the next one the caller takes, 6, reports them.
    daq_.number_next_latch(5);
    ASSERT_TRUE(gyro_.zero().ok());
    daq_.send_sample(6);
    const auto s = gather(1);
    ASSERT_EQ(s.size(), 1U);
    EXPECT_EQ(s[0].sequence, 6U);
    EXPECT_EQ(s[0].lost_before, 2U);
    EXPECT_EQ(gyro_.stats().frames_lost, 2U);
}

// The driver decodes the wire's status byte into GyroSample::status: 0x04 is warm-up and 0x80 a
// fault (docs/protocols.md "Protocols", serial sample frame byte 6), whatever the frame's kind
// bits.
TEST_F(SerialGyroSequencing, DecodesTheWiresStatusIntoTheTypedStatus) {
    daq_.send_sample(1, 0x02);
    daq_.send_sample(2, 0x02 | 0x04);
    daq_.send_sample(3, 0x02 | 0x80);
    daq_.send_sample(4, 0x02 | 0x04 | 0x80);
    const auto s = gather(4);
    ASSERT_EQ(s.size(), 4U);
    EXPECT_EQ(s[0].status, (GyroStatus{.fault = false, .warmup = false}));
    EXPECT_EQ(s[1].status, (GyroStatus{.fault = false, .warmup = true}));
    EXPECT_EQ(s[2].status, (GyroStatus{.fault = true, .warmup = false}));
    EXPECT_EQ(s[3].status, (GyroStatus{.fault = true, .warmup = true}));
    EXPECT_FALSE(s[0].trigger.has_value());  // streamed: the kind bit routes, it is no status
}

}  // namespace
}  // namespace gyrocal::drivers::serial
