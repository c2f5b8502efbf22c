#pragma once
// The gyro DAQ over its framed serial protocol on a pty (protocol/serial_gyro.hpp): zero,
// trigger and stream commands in, acknowledgements and samples out. Samples answer triggers
// (latched) or come from the stream, in virtual time as the station's clock advances.

#include "gyrocal/api/protocol/serial_gyro.hpp"
#include "gyrocal/sim/pty_server.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

class SerialGyroServer final : public PtyServer {
  public:
    SerialGyroServer(SimStation& station, LinkFaults& faults);
    ~SerialGyroServer() override;
    std::uint64_t samples_sent() const { return sent_.load(); }

  private:
    void received(std::span<const std::uint8_t> bytes) override;
    void tick() override;
    int tick_ms() const override { return 2; }
    void corrupt(std::string& bytes) const override;
    void send(const protocol::SerialFrame& frame);

    SimStation& station_;
    int port_;
    protocol::SerialFramer framer_;
    std::atomic<std::uint64_t> sent_{0};
};

}  // namespace gyrocal::sim
