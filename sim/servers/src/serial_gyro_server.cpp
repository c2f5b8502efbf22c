#include "gyrocal/sim/serial_gyro_server.hpp"

#include <cmath>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "wire_sample.hpp"

namespace gyrocal::sim {

SerialGyroServer::SerialGyroServer(SimStation& station, LinkFaults& faults)
    : PtyServer(faults), station_(station), port_(station.open_daq_port()) {}

SerialGyroServer::~SerialGyroServer() {
    stop();
}

void SerialGyroServer::send(const protocol::SerialFrame& frame) {
    const auto bytes = protocol::encode_frame(frame);
    reply(bytes);
}

void SerialGyroServer::received(std::span<const std::uint8_t> bytes) {
    using protocol::SerialType;
    for (const auto& frame : framer_.push(bytes)) {
        // docs/protocols.md "Protocols": every frame is acknowledged, 0 ok, 1 unknown type, 2 bad
        // argument (a payload length wrong for the type, rate 0); a refused frame changes nothing.
        std::uint8_t result = 0;
        switch (static_cast<SerialType>(frame.type)) {
            case SerialType::zero:
                if (frame.payload.empty()) {
                    station_.daq_zero();
                } else {
                    result = 2;
                }
                break;
            case SerialType::trigger: {
                const auto id = protocol::decode_u16_argument(frame, SerialType::trigger);
                if (id) {
                    station_.trigger(id.value());
                } else {
                    result = 2;
                }
                break;
            }
            case SerialType::stream_start: {
                const auto rate = protocol::decode_u16_argument(frame, SerialType::stream_start);
                if (rate && rate.value() > 0) {
                    station_.daq_stream(port_, rate.value());
                } else {
                    result = 2;
                }
                break;
            }
            case SerialType::stream_stop:
                if (frame.payload.empty()) {
                    station_.daq_stream(port_, 0.0);
                } else {
                    result = 2;
                }
                break;
            default:
                result = 1;  // not a command this DAQ knows
                break;
        }
        send(protocol::encode_ack({frame.type, result}));
        tick();  // the ack first, then at once a trigger's latched sample (docs/protocols.md)
    }
}

void SerialGyroServer::tick() {
    for (const GyroSample& s : station_.daq_drain(port_)) {
        if (LinkFaults::take(faults().lose_frames)) {
            continue;
        }
        const auto wire = to_wire_sample<protocol::SerialGyroSample>(s);
        send(protocol::encode_sample(wire));
        ++sent_;
    }
}

void SerialGyroServer::corrupt(std::string& bytes) const {
    if (!bytes.empty()) {
        bytes.back() = static_cast<char>(bytes.back() ^ 0x5A);  // the CRC's high byte
    }
}

}  // namespace gyrocal::sim
