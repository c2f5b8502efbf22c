#pragma once
// The gyro DAQ on a CAN bus (protocol/gyro_can.hpp): SYNC triggers and commands in; sample
// frame pairs, command replies and a heartbeat out. The frames are the 16 bytes of SocketCAN's
// struct can_frame, carried by
//   socketpair  an AF_UNIX SOCK_SEQPACKET pair, one frame per datagram (in-process tests),
//   unix        a listening AF_UNIX SOCK_SEQPACKET socket at a path (a separate gyrocal-sim),
//   socketcan   a CAN_RAW socket on an interface, where the kernel has AF_CAN.
// Every connected client is on the same bus: what the DAQ sends, every client receives.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gyrocal/api/protocol/gyro_can.hpp"
#include "gyrocal/sim/faults.hpp"
#include "gyrocal/sim/server_thread.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

class CanGyroServer final : public ServerThread {
  public:
    // The returned server owns one end; *client_fd receives the other (the caller owns it).
    static std::unique_ptr<CanGyroServer> socketpair(SimStation& station, LinkFaults& faults,
                                                     protocol::GyroCanLayout layout,
                                                     int* client_fd);
    static std::unique_ptr<CanGyroServer> unix_socket(SimStation& station, LinkFaults& faults,
                                                      protocol::GyroCanLayout layout,
                                                      const std::string& path);
    // Throws std::system_error naming the reason where AF_CAN or the interface is missing.
    static std::unique_ptr<CanGyroServer> socketcan(SimStation& station, LinkFaults& faults,
                                                    protocol::GyroCanLayout layout,
                                                    const std::string& interface);
    ~CanGyroServer() override;

    std::string endpoint() const { return endpoint_; }
    std::uint64_t frames_sent() const { return sent_.load(); }
    std::uint64_t samples_lost() const { return lost_.load(); }  // dropped by the fault

  private:
    CanGyroServer(SimStation& station, LinkFaults& faults, protocol::GyroCanLayout layout);
    bool serve_once() override;
    void handle(const protocol::CanFrame& frame);
    void broadcast(const protocol::CanFrame& frame);
    void pump();  // sends queued samples and, each second of station time, a heartbeat

    SimStation& station_;
    LinkFaults& faults_;
    protocol::GyroCanLayout layout_;
    int port_;
    int listen_fd_ = -1;
    std::vector<int> clients_;
    std::string endpoint_;
    std::string unlink_path_;
    double next_heartbeat_s_ = 0.0;
    std::atomic<std::uint64_t> sent_{0};
    std::atomic<std::uint64_t> lost_{0};
};

}  // namespace gyrocal::sim
