#pragma once
// The carrier seam of the CAN drivers: what moves the 16 bytes of SocketCAN's struct can_frame
// between the host and the bus. The drivers speak only to CanCarrier, so the same code reads
//   SocketCanCarrier  a PF_CAN CAN_RAW socket bound to an interface (a real station), or
//   SeqpacketCarrier  an AF_UNIX SOCK_SEQPACKET socket, one frame per datagram: connected to a
//                     path (the unix carrier of gyrocal-sim) or adopting an open descriptor
//                     (a socketpair, for in-process tests), where the kernel lacks AF_CAN.
// Both take receive timestamps from the kernel (SO_TIMESTAMPNS, read from recvmsg's control
// messages), in CLOCK_REALTIME.
//
// Lifecycle: open when constructed (by its factory), closed when destroyed. Threading: one
// thread uses a carrier; it is not shared.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/protocol/can_frame.hpp"
#include "gyrocal/api/protocol/gyro_can.hpp"
#include "gyrocal/api/result.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::drivers {

struct ReceivedFrame {
    protocol::CanFrame frame;
    // When the kernel queued the frame, CLOCK_REALTIME; absent if the kernel gave none.
    std::optional<std::chrono::nanoseconds> kernel_time;
};

class CanCarrier {
  public:
    CanCarrier() = default;
    CanCarrier(const CanCarrier&) = delete;
    CanCarrier& operator=(const CanCarrier&) = delete;
    virtual ~CanCarrier() = default;

    // Errc::io when the link is gone.
    virtual Result<void> send(const protocol::CanFrame& frame) = 0;
    // The next frame, waiting up to `wait` of real time (zero: only what is already queued);
    // nullopt when none came. Errc::io when the link is gone (the peer closed it), Errc::protocol
    // for a datagram that is not a classical can_frame (the caller counts it and reads on).
    virtual Result<std::optional<ReceivedFrame>> receive(std::chrono::milliseconds wait) = 0;
    // "unix:/run/gyrocal/can0.sock", "socketcan:can0", "fd:7": for messages.
    virtual const std::string& describe() const = 0;
};

// The common part of both socket carriers: send, recvmsg with the timestamp, poll.
class SocketCarrier : public CanCarrier {
  public:
    ~SocketCarrier() override;
    Result<void> send(const protocol::CanFrame& frame) override;
    Result<std::optional<ReceivedFrame>> receive(std::chrono::milliseconds wait) override;
    const std::string& describe() const override { return description_; }

  protected:
    // Takes ownership of `fd`; asks the kernel for receive timestamps.
    SocketCarrier(int fd, std::string description);

  private:
    int fd_;
    std::string description_;
};

class SeqpacketCarrier final : public SocketCarrier {
  public:
    // Connects to a listening AF_UNIX SOCK_SEQPACKET socket at `path`.
    static Result<std::unique_ptr<CanCarrier>> connect(const std::filesystem::path& path);
    // Adopts an open SOCK_SEQPACKET descriptor (one end of a socketpair); owns it from now on.
    static Result<std::unique_ptr<CanCarrier>> adopt(int fd);

  private:
    using SocketCarrier::SocketCarrier;
};

class SocketCanCarrier final : public SocketCarrier {
  public:
    // A CAN_RAW socket bound to `interface`, receiving only `receive_ids` (standard ids; none:
    // it only sends) and, with `error_frames`, every class of error frame (CAN_RAW_ERR_FILTER).
    // Errc::io naming the reason where AF_CAN or the interface is missing.
    static Result<std::unique_ptr<CanCarrier>> open(const std::string& interface,
                                                    const std::vector<std::uint32_t>& receive_ids,
                                                    bool error_frames);

  private:
    using SocketCarrier::SocketCarrier;
};

// Opens a carrier; a driver calls it on every connect, so a reconnect gets a fresh link.
using CarrierFactory = std::function<Result<std::unique_ptr<CanCarrier>>()>;

// The carrier parameters every CAN driver takes.
struct CarrierOptions {
    std::string carrier = "socketcan";  // socketcan | unix
    std::string interface = "can0";     // socketcan
    std::filesystem::path path;         // unix: the socket path of gyrocal-sim
};

// Reads `carrier`, `interface` and `path` (relative paths resolved against `config_dir`);
// the unix carrier without a path is a diagnostic.
CarrierOptions read_carrier_options(YamlMapReader& reader, const std::filesystem::path& config_dir);

// Reads `layout`, the path of a CAN layout file (protocol::load_gyro_can_layout) relative to
// `config_dir`; absent, the default layout (config/protocols/gyro-can.yaml's values). The
// layout file's own errors are added to `sink` with their file:line:column.
protocol::GyroCanLayout read_can_layout(YamlMapReader& reader,
                                        const std::filesystem::path& config_dir,
                                        DiagnosticSink& sink);

CarrierFactory make_carrier_factory(const CarrierOptions& options,
                                    std::vector<std::uint32_t> receive_ids, bool error_frames);

// A factory that hands out duplicates of `fd` (dup(2)): the caller keeps `fd` open, and every
// connect of the driver adopts a fresh duplicate. For in-process tests over a socketpair.
CarrierFactory socketpair_carrier_factory(int fd);

}  // namespace gyrocal::drivers
