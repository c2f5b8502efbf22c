#pragma once
// A protocol server on a pseudo-terminal: reads what the driver writes, hands it to the
// protocol, and writes replies through the link faults (drop, delay, garbage, corrupt,
// hang up, silence). Subclasses are the turntable's line protocol and the gyro DAQ's framed
// serial protocol.

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "gyrocal/sim/faults.hpp"
#include "gyrocal/sim/pty.hpp"
#include "gyrocal/sim/server_thread.hpp"

namespace gyrocal::sim {

class PtyServer : public ServerThread {
  public:
    explicit PtyServer(LinkFaults& faults);
    ~PtyServer() override;
    const std::string& endpoint() const { return endpoint_; }

  protected:
    // Bytes the driver wrote.
    virtual void received(std::span<const std::uint8_t> bytes) = 0;
    // Called at least every tick_ms() while idle (streaming servers emit samples here).
    virtual void tick() {}
    virtual int tick_ms() const { return -1; }  // −1: no ticks

    // Writes a reply, applying the faults. `corrupt` turns the reply into a damaged copy of
    // itself (the subclass knows how to break its checksum).
    void reply(std::span<const std::uint8_t> bytes);
    virtual void corrupt(std::string& bytes) const = 0;
    // Writes raw bytes with no fault applied (the subclass's own garbage, streamed frames
    // already filtered).
    bool write_all(std::span<const std::uint8_t> bytes);
    LinkFaults& faults() { return faults_; }
    bool is_open() const { return pty_ && pty_->open(); }
    // Closes the pty under the driver, as a pulled USB adapter does.
    void hang_up() { pty_->hang_up(); }

  private:
    bool serve_once() override;

    LinkFaults& faults_;
    std::unique_ptr<Pty> pty_;
    std::string endpoint_;
};

}  // namespace gyrocal::sim
