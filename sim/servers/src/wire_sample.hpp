#pragma once
// One simulated gyro sample as a DAQ puts it on its wire (CAN frame pair or serial frame):
// the same fields, each cut to the wire's width (sequence 8 or 16 bits, trigger id 16 bits),
// the angle in nano-degrees.

#include <cmath>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

template <class Wire>
Wire to_wire_sample(const GyroSample& s) {
    Wire w;
    w.counter = s.reading.counter;
    w.sequence = static_cast<decltype(w.sequence)>(s.sequence);  // modulo its width
    w.status = static_cast<std::uint8_t>(
        (s.latched ? protocol::kStatusLatched : protocol::kStatusStreaming) | s.status);
    w.trigger_id = static_cast<decltype(w.trigger_id)>(s.trigger_id);  // low 16 bits
    w.angle_ndeg = std::llround(s.reading.angle_deg * 1e9);
    return w;
}

}  // namespace gyrocal::sim
