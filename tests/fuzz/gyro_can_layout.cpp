// Fuzz target: the gyro DAQ's CAN layout file (protocol::parse_gyro_can_layout). InputError is
// its documented error channel and is caught; anything else is a finding. A layout that loads
// must keep the header's promises: standard ids, all distinct, a 16- or 32-bit counter.

#include <array>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "gyrocal/api/protocol/gyro_can.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace gyrocal::protocol;
    GyroCanLayout layout;
    try {
        layout = parse_gyro_can_layout(gyrocal::fuzz::as_text(data, size), "fuzz.yaml");
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
        return 0;
    }
    const std::array<std::uint32_t, 6> ids{layout.sample_id,  layout.angle_id, layout.sync_id,
                                           layout.command_id, layout.reply_id, layout.heartbeat_id};
    for (std::size_t i = 0; i < ids.size(); ++i) {
        GYROCAL_FUZZ_CHECK(ids[i] <= kCanSffMask);
        for (std::size_t j = 0; j < i; ++j) {
            GYROCAL_FUZZ_CHECK(ids[i] != ids[j]);
        }
    }
    GYROCAL_FUZZ_CHECK(layout.counter_bits == 16 || layout.counter_bits == 32);
    return 0;
}
