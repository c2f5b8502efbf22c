// Fuzz target: the simulator's configuration, sim::parse_sim_config, on one station file's text
// (its sim: section and site.latitude_deg; gyrocal-sim(1) and the in-process sim plugin read it,
// docs/simulator.md): the physics' bounded numbers, the servers' links and ports, the scheduled
// faults and their lists. The station target parses the same files without reaching this
// section. InputError (the YAML reader's limits and syntax, or the section) is its documented
// error channel and is caught; anything else is a finding. An accepted section must have its
// bounded values inside their bounds and every protocol file's path absolute.

#include "gyrocal/sim/sim_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const YAML::Node root =
            gyrocal::parse_yaml(gyrocal::fuzz::as_text(data, size), "station.yaml");
        const auto c = gyrocal::sim::parse_sim_config(root, "station.yaml", "/etc/gyrocal");
        GYROCAL_FUZZ_CHECK(c.servers.turntable_map.is_absolute());
        GYROCAL_FUZZ_CHECK(c.servers.env_map.is_absolute());
        GYROCAL_FUZZ_CHECK(c.servers.gyro_can_layout.is_absolute());
        GYROCAL_FUZZ_CHECK(c.params.site.latitude_deg >= -90.0 &&
                           c.params.site.latitude_deg <= 90.0);
        for (const auto& w : c.faults.link_loss) {
            GYROCAL_FUZZ_CHECK(w.start_s >= 0.0 && w.duration_s >= 0.0);
        }
        for (const auto& w : c.faults.gyro_status) {
            GYROCAL_FUZZ_CHECK(w.start_s >= 0.0 && w.duration_s >= 0.0);
        }
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
