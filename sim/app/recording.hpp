#pragma once
// gyrocal-sim --record DIR: every server of a SimConfig, with a WireTap (sim/capture) in
// front of each one a tap can stand before, recording to DIR/<link>.capture.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/sim/record.hpp"
#include "gyrocal/sim/sim_config.hpp"
#include "gyrocal/sim/sim_servers.hpp"

namespace gyrocal::sim {

// The provenance every capture of one recording shares.
struct RecordingProvenance {
    std::string config;         // the configuration file, as given
    std::string config_sha256;  // of its bytes
    std::string clock;          // "real" or "scaled N"
    std::string date;           // UTC, YYYY-MM-DDTHH:MM:SSZ
};

// Lifecycle: made (servers started on private endpoints under runtime_dir/server, taps
// listening where SimServers would have listened: the configured TCP port,
// runtime_dir/can0.sock) → stop(). Recorded: modbus_tcp, and can on the unix carrier; every
// other server runs as usual, unrecorded, and not_recorded() names it. Throws what SimServers
// throws, and std::system_error when a tap or a capture cannot be made.
class RecordingServers {
  public:
    RecordingServers(const SimConfig& config, Clock& clock,
                     const std::filesystem::path& runtime_dir, const std::filesystem::path& dir,
                     const RecordingProvenance& provenance);
    RecordingServers(const RecordingServers&) = delete;
    RecordingServers& operator=(const RecordingServers&) = delete;
    ~RecordingServers();

    const SimEndpoints& endpoints() const { return endpoints_; }
    const std::vector<std::string>& not_recorded() const { return not_recorded_; }
    const std::vector<std::filesystem::path>& captures() const { return captures_; }
    // Stops the taps and finishes every capture, then stops the servers. Idempotent.
    void stop();

  private:
    std::unique_ptr<SimServers> servers_;
    std::vector<std::unique_ptr<WireTap>> taps_;
    SimEndpoints endpoints_;
    std::vector<std::string> not_recorded_;
    std::vector<std::filesystem::path> captures_;
};

}  // namespace gyrocal::sim
