// socketcan-gyro applies the one sequencing rule (protocol/sample_sequencer.hpp, tested there
// case by case): here only that the driver routes a repeat, a late frame and a stream-queue
// overflow into its samples and stats. A scripted carrier stands in for the bus: it answers
// every command at once and hands out the frames a test queued, in order.

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/api/protocol/sample_sequencer.hpp"
#include "gyrocal/drivers/can/socketcan_gyro.hpp"

namespace gyrocal::drivers {
namespace {

// The frames the carrier hands out; the driver's receive thread takes them while the test
// queues more, so under a lock.
struct Inbox {
    void push_back(const protocol::CanFrame& f) {
        const std::lock_guard<std::mutex> lock(mutex);
        frames.push_back(f);
    }
    std::mutex mutex;
    std::deque<protocol::CanFrame> frames;
};

class ScriptedCarrier final : public CanCarrier {
  public:
    explicit ScriptedCarrier(std::shared_ptr<Inbox> inbox) : inbox_(std::move(inbox)) {}

    Result<void> send(const protocol::CanFrame& frame) override {
        if (const auto command = protocol::decode_command(layout_, frame)) {
            inbox_->push_back(protocol::encode_reply(layout_, command.value().first, 0));
        }
        return {};
    }
    Result<std::optional<ReceivedFrame>> receive(std::chrono::milliseconds wait) override {
        {
            const std::lock_guard<std::mutex> lock(inbox_->mutex);
            if (!inbox_->frames.empty()) {
                ReceivedFrame r{inbox_->frames.front(), std::nullopt};
                inbox_->frames.pop_front();
                return std::optional<ReceivedFrame>{r};
            }
        }
        std::this_thread::sleep_for(std::min(wait, std::chrono::milliseconds{1}));
        return std::optional<ReceivedFrame>{};
    }
    const std::string& describe() const override { return description_; }

  private:
    protocol::GyroCanLayout layout_;
    std::shared_ptr<Inbox> inbox_;
    std::string description_ = "scripted";
};

class CanGyroSequencing : public ::testing::Test {
  protected:
    void SetUp() override {
        gyro_ = std::make_unique<SocketCanGyro>(
            "gyro", clock_, CanGyroOptions{}, [this]() -> Result<std::unique_ptr<CanCarrier>> {
                return std::unique_ptr<CanCarrier>(std::make_unique<ScriptedCarrier>(inbox_));
            });
        ASSERT_TRUE(gyro_->connect().ok());
        ASSERT_TRUE(gyro_->activate().ok());
    }
    // Queues frames A and B of a streamed sample with this wire sequence number.
    void queue_sample(std::uint8_t sequence, std::uint8_t status = protocol::kStatusStreaming) {
        protocol::GyroSampleWire w;
        w.sequence = sequence;
        w.status = status;
        const auto frames = protocol::encode_sample(protocol::GyroCanLayout{}, w);
        ASSERT_TRUE(frames.ok());
        inbox_->push_back(frames.value().first);
        inbox_->push_back(frames.value().second);
    }

    VirtualClock clock_;
    std::shared_ptr<Inbox> inbox_ = std::make_shared<Inbox>();
    std::unique_ptr<SocketCanGyro> gyro_;
};

TEST_F(CanGyroSequencing, ARepeatIsADuplicateAndALateFrameIsDiscarded) {
    // 11 twice (a repeat, not 255 lost), 13 (12 lost), 12 (late: stays lost), 14.
    for (const int seq : {10, 11, 11, 13, 12, 14}) {
        queue_sample(static_cast<std::uint8_t>(seq));
    }
    const auto taken = gyro_->take_samples();
    ASSERT_TRUE(taken.ok());
    const auto& s = taken.value();
    ASSERT_EQ(s.size(), 4U);
    EXPECT_EQ(s[0].sequence, 10U);
    EXPECT_EQ(s[1].sequence, 11U);
    EXPECT_EQ(s[2].sequence, 13U);
    EXPECT_EQ(s[2].lost_before, 1U);
    EXPECT_EQ(s[3].sequence, 14U);
    EXPECT_EQ(s[3].lost_before, 0U);
    const DeviceStats st = gyro_->stats();
    EXPECT_EQ(st.frames_lost, 1U);
    EXPECT_EQ(st.frames_duplicate, 1U);
    EXPECT_EQ(st.frames_late, 1U);
    EXPECT_EQ(st.errors, 0U);
}

TEST_F(CanGyroSequencing, AStreamQueueOverflowIsLostSamplesNotAnError) {
    // Two more samples than the queue holds, in order; the stop command's reply comes after
    // them, so waiting for it ingests them all without taking any.
    const std::size_t n = protocol::kStreamQueueCapacity + 2;
    for (std::size_t i = 0; i < n; ++i) {
        queue_sample(static_cast<std::uint8_t>(i));
    }
    ASSERT_TRUE(gyro_->stop_stream().ok());
    const auto taken = gyro_->take_samples();
    ASSERT_TRUE(taken.ok());
    const auto& s = taken.value();
    // Samples 0 and 1 were pushed out: the oldest left, 2, says two are missing before it.
    ASSERT_EQ(s.size(), protocol::kStreamQueueCapacity);
    EXPECT_EQ(s.front().sequence, 2U);
    EXPECT_EQ(s.front().lost_before, 2U);
    EXPECT_EQ(s.back().sequence, n - 1);
    const DeviceStats st = gyro_->stats();
    EXPECT_EQ(st.frames_lost, 2U);
    EXPECT_EQ(st.errors, 0U);
    EXPECT_EQ(gyro_->state(), DeviceState::active);
}

// The driver decodes the wire's status byte into GyroSample::status: 0x04 is warm-up and 0x80 a
// fault (docs/protocols.md "Protocols", gyro CAN frame A byte 5), whatever the frame's kind bits.
TEST_F(CanGyroSequencing, DecodesTheWiresStatusIntoTheTypedStatus) {
    queue_sample(1, 0x02);                // streaming only
    queue_sample(2, 0x02 | 0x04);         // warm-up
    queue_sample(3, 0x02 | 0x80);         // fault
    queue_sample(4, 0x02 | 0x04 | 0x80);  // both
    const auto taken = gyro_->take_samples();
    ASSERT_TRUE(taken.ok());
    const auto& s = taken.value();
    ASSERT_EQ(s.size(), 4U);
    EXPECT_EQ(s[0].status, (GyroStatus{.fault = false, .warmup = false}));
    EXPECT_EQ(s[1].status, (GyroStatus{.fault = false, .warmup = true}));
    EXPECT_EQ(s[2].status, (GyroStatus{.fault = true, .warmup = false}));
    EXPECT_EQ(s[3].status, (GyroStatus{.fault = true, .warmup = true}));
    EXPECT_FALSE(s[0].trigger.has_value());  // streamed: the kind bit routes, it is no status
}

}  // namespace
}  // namespace gyrocal::drivers
