#pragma once
// The turntable over its ASCII line protocol on a pty (docs/protocols.md "Protocols"): one
// checksummed request line, one checksummed reply line (protocol/line_protocol.hpp frames them).
//
//   IDN?                  → IDN gyrocal-sim turntable
//   POS?                  → POS <position_deg> <rate_deg_s> <status_hex> <time_s>
//   STA?                  → STA <status_hex> <fault_code> <pointing>
//   MOV <target> <rate>   → OK MOV           move_to
//   MVR <delta> <rate>    → OK MVR           move_by
//   SPN <rate>            → OK SPN
//   STP | EST | CLR | ZER → OK STP | …       stop, e-stop, clear fault, zero
//   PNT <pointing>        → OK PNT           up | north | south | east | west
//   TRG <id>              → OK TRG <id>      latch the position (and the trigger line)
//   LAT?                  → LAT <id> <position_deg> <time_s>
//   anything refused      → ERR <code> <text>   1 invalid state, 2 fault, 3 not supported,
//                                                4 unknown command, 5 bad request line

#include <string>

#include "gyrocal/api/protocol/line_protocol.hpp"
#include "gyrocal/sim/pty_server.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

class LineTurntableServer final : public PtyServer {
  public:
    LineTurntableServer(SimStation& station, LinkFaults& faults);
    ~LineTurntableServer() override;

    // The reply payload (without framing) to one request payload; public for unit tests.
    std::string answer(const std::string& request);

  private:
    void received(std::span<const std::uint8_t> bytes) override;
    void corrupt(std::string& bytes) const override;

    SimStation& station_;
    protocol::LineFramer framer_;
};

}  // namespace gyrocal::sim
