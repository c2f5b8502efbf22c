// Fuzz target: the station file's readers, analysis::load_station_inputs (the Type B inputs)
// and engine::load_station_limits (the turntable's limits), each on the input written to a
// file in a scratch folder of this process. InputError is their documented error channel and
// is caught; anything else is a finding.
//
// Kept to the two calls on purpose: the station readers are being replaced by one
// parse_station(text, file) model, and this file is the only place to adapt.

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "gyrocal/analysis/station_inputs.hpp"
#include "gyrocal/engine/compiler.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const gyrocal::fuzz::ScratchDir scratch{"station"};
    const auto file = scratch.write("station.yaml", gyrocal::fuzz::as_text(data, size));
    try {
        (void)gyrocal::analysis::load_station_inputs(file);
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    try {
        (void)gyrocal::engine::load_station_limits(file);
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
