#pragma once
// Recording (`gyrocal-sim --record DIR`, docs/simulator.md "Record and replay"): every protocol
// server runs as it always does, on a private endpoint, and a WireTap stands on the endpoint the
// configuration names. The tap forwards every byte both ways unchanged and writes each read
// to the device's capture (gyrocal/sim/capture.hpp). The servers' protocol logic and fault
// injection are untouched: what the tap sees is what went over the wire.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/sim/capture.hpp"

namespace gyrocal::sim {

// One capture being written: DIR/<link>.capture.tmp while recording, renamed over
// DIR/<link>.capture by finish(), so a capture in its place is always whole. Records past
// kMaxCaptureFileBytes are left out, and a comment at the end says so (replay then stops
// where the file does). Called from one tap's thread, then finish() after it has stopped.
class CaptureWriter {
  public:
    // Throws std::system_error when the file cannot be created.
    CaptureWriter(const std::filesystem::path& dir, const CaptureHeader& header);
    CaptureWriter(const CaptureWriter&) = delete;
    CaptureWriter& operator=(const CaptureWriter&) = delete;
    ~CaptureWriter();

    void write(const CaptureRecord& record);
    void finish();  // idempotent
    const std::filesystem::path& path() const { return path_; }

  private:
    void append(const std::string& text);

    std::filesystem::path path_;
    std::filesystem::path tmp_;
    std::FILE* file_ = nullptr;
    std::size_t bytes_ = 0;
    bool truncated_ = false;
};

// A recording proxy in front of one server. Lifecycle: made (its endpoint listening) →
// start() → finish() (stops the thread, then finishes the capture; the destructor does it
// too). Its one thread accepts, forwards and writes; nothing else touches its state.
class WireTap {
  public:
    // Listens on TCP bind:port (0: ephemeral); each client gets its own connection to the
    // server at server_host:server_port.
    static std::unique_ptr<WireTap> tcp(const std::string& bind, int port,
                                        const std::string& server_host, int server_port,
                                        std::unique_ptr<CaptureWriter> writer, Clock& clock);
    // Listens on an AF_UNIX SOCK_SEQPACKET socket at `path` (the CAN carrier); each client
    // gets its own connection to the server's socket at `server_path`.
    static std::unique_ptr<WireTap> unix_socket(const std::string& path,
                                                const std::string& server_path,
                                                std::unique_ptr<CaptureWriter> writer,
                                                Clock& clock);
    WireTap(const WireTap&) = delete;
    WireTap& operator=(const WireTap&) = delete;
    ~WireTap();

    // "127.0.0.1:PORT" or the socket's path: where the driver connects.
    const std::string& endpoint() const { return endpoint_; }
    void start();
    void finish();  // stops the thread and finishes the capture; idempotent

  private:
    enum class Kind { tcp, unix_socket };
    struct Leg {
        int outer = -1;  // the client's side
        int inner = -1;  // the server's side
        int id = 0;      // the capture's connection number
    };

    WireTap(Kind kind, std::unique_ptr<CaptureWriter> writer, Clock& clock);
    void loop();
    void accept_client();
    int connect_server() const;
    // Reads once from one side and forwards to the other; false when that side has closed.
    bool forward(const Leg& leg, bool from_host);
    void record(CaptureDirection direction, int connection, const std::uint8_t* bytes,
                std::size_t size, bool by_device = false);

    Kind kind_;
    std::unique_ptr<CaptureWriter> writer_;
    Clock& clock_;
    int stop_fd_ = -1;
    int listen_fd_ = -1;
    std::string server_host_;
    int server_port_ = 0;
    std::string server_path_;
    std::string unlink_path_;
    std::vector<Leg> legs_;
    int opened_ = 0;
    std::string endpoint_;
    std::thread thread_;
    bool finished_ = false;
};

}  // namespace gyrocal::sim
