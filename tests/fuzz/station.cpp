// Fuzz target: the station model, station::parse_station, on one station file's text: the
// schema, duplicate keys, the engine's limits and the analysis's Type B inputs read from the one
// parsed document (without plugins: the driver: mappings' shape only). InputError is its
// documented error channel and is caught; anything else is a finding.

#include "gyrocal/station/station.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        (void)gyrocal::station::parse_station(std::string{gyrocal::fuzz::as_text(data, size)},
                                              "station.yaml");
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
