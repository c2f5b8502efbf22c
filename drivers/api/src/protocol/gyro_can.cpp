#include "gyrocal/api/protocol/gyro_can.hpp"

#include <array>
#include <cstdio>

#include "yaml_support.hpp"

namespace gyrocal::protocol {

// ---- the layout file ----

namespace {

struct IdKey {
    const char* name;
    std::uint32_t GyroCanLayout::*member;
};

constexpr std::array<IdKey, 6> kIdKeys = {{
    {"sample_id", &GyroCanLayout::sample_id},
    {"angle_id", &GyroCanLayout::angle_id},
    {"sync_id", &GyroCanLayout::sync_id},
    {"command_id", &GyroCanLayout::command_id},
    {"reply_id", &GyroCanLayout::reply_id},
    {"heartbeat_id", &GyroCanLayout::heartbeat_id},
}};

std::string hex_id(std::uint32_t id) {
    char text[16];
    std::snprintf(text, sizeof text, "0x%03X", id);
    return text;
}

}  // namespace

GyroCanLayout parse_gyro_can_layout(std::string_view yaml_text, const std::string& source_name) {
    using detail::location;
    const std::string& file = source_name;
    const YAML::Node root = detail::parse_yaml(yaml_text, file);
    if (!root.IsMap()) {
        throw InputError(Diagnostic{location(file, root.Mark()), "",
                                    "a gyro CAN layout is a YAML mapping (sample_id: 0x181, …)"});
    }

    GyroCanLayout layout;
    detail::SortedSink sink;
    // Where each id key was set in the file, to place and word the duplicate-id diagnostics.
    std::array<std::optional<SourceLocation>, kIdKeys.size()> set_at;

    for (const auto& kv : root) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string{};
        const YAML::Node& value = kv.second;
        const auto where = location(file, value.Mark());
        std::size_t index = 0;
        while (index < kIdKeys.size() && key != kIdKeys[index].name) {
            ++index;
        }
        if (index == kIdKeys.size() && key != "counter_bits") {
            sink.add(location(file, kv.first.Mark()), key,
                     "unknown key '" + key +
                         "' (expected sample_id, angle_id, sync_id, command_id, reply_id, "
                         "heartbeat_id, counter_bits)");
            continue;
        }
        const auto v = value.IsScalar() ? detail::parse_integer(value.Scalar()) : std::nullopt;
        if (!v) {
            sink.add(where, key,
                     "expected an integer, got '" + (value.IsScalar() ? value.Scalar() : "") + "'");
            continue;
        }
        if (index == kIdKeys.size()) {
            if (*v != 16 && *v != 32) {
                sink.add(where, key, "must be 16 or 32, got " + value.Scalar());
            } else {
                layout.counter_bits = static_cast<int>(*v);
            }
            continue;
        }
        if (*v < 0 || *v > kCanSffMask) {
            sink.add(where, key, "a standard CAN id is in [0, 0x7FF], got " + value.Scalar());
            continue;
        }
        layout.*kIdKeys[index].member = static_cast<std::uint32_t>(*v);
        set_at[index] = where;
    }

    // Ids must be distinct, or the DAQ and the driver would read one frame as another. Each
    // clash is reported once, at the later key set in the file.
    for (std::size_t j = 0; j < kIdKeys.size(); ++j) {
        for (std::size_t i = 0; i < j; ++i) {
            const std::uint32_t id = layout.*kIdKeys[i].member;
            if (id != layout.*kIdKeys[j].member) {
                continue;
            }
            const auto position = [&](std::size_t k) {
                return set_at[k] ? std::pair{set_at[k]->line, set_at[k]->column}
                                 : std::pair{-1, -1};
            };
            const std::size_t later = position(j) > position(i) ? j : i;
            const std::size_t other = later == j ? i : j;
            const std::string other_text =
                set_at[other] ? "set at " + set_at[other]->describe() : std::string{"by default"};
            sink.add(set_at[later].value_or(SourceLocation{file, 0, 0}), kIdKeys[later].name,
                     "id " + hex_id(id) + " is also " + kIdKeys[other].name + "'s (" + other_text +
                         "); ids must be distinct");
        }
    }
    sink.throw_if_any();
    return layout;
}

GyroCanLayout load_gyro_can_layout(const std::filesystem::path& path) {
    return parse_gyro_can_layout(detail::read_text(path), path.string());
}

// ---- frames ----

namespace {

void put_u16(std::uint8_t* p, std::uint16_t v) {
    p[0] = static_cast<std::uint8_t>(v);
    p[1] = static_cast<std::uint8_t>(v >> 8U);
}

std::uint16_t get_u16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8U));
}

std::uint32_t counter_mask(const GyroCanLayout& layout) {
    return layout.counter_bits == 16 ? 0xFFFFU : 0xFFFFFFFFU;
}

Error frame_error(const std::string& what, const CanFrame& frame, const std::string& why) {
    return make_error(Errc::protocol, what + " (id " + hex_id(frame.id) + ", len " +
                                          std::to_string(frame.len) + "): " + why);
}

}  // namespace

Result<std::pair<CanFrame, CanFrame>> encode_sample(const GyroCanLayout& layout,
                                                    const GyroSampleWire& sample) {
    if (sample.angle_ndeg < kMinAngleNdeg || sample.angle_ndeg > kMaxAngleNdeg) {
        return make_error(Errc::protocol, "angle " + std::to_string(sample.angle_ndeg) +
                                              " ndeg does not fit 56 bits (|angle| <= 2^55)");
    }
    CanFrame a;
    a.id = layout.sample_id;
    a.len = 8;
    const std::uint32_t counter = sample.counter & counter_mask(layout);
    for (std::size_t i = 0; i < 4; ++i) {
        a.data[i] = static_cast<std::uint8_t>(counter >> (8U * i));
    }
    a.data[4] = sample.sequence;
    a.data[5] = sample.status;
    put_u16(&a.data[6], sample.trigger_id);

    CanFrame b;
    b.id = layout.angle_id;
    b.len = 8;
    const auto angle = static_cast<std::uint64_t>(sample.angle_ndeg);
    for (std::size_t i = 0; i < 7; ++i) {
        b.data[i] = static_cast<std::uint8_t>(angle >> (8U * i));
    }
    b.data[7] = sample.sequence;
    return std::pair{a, b};
}

Result<GyroSampleWire> decode_sample(const GyroCanLayout& layout, const CanFrame& a,
                                     const CanFrame& b) {
    if (a.id != layout.sample_id) {
        return frame_error("sample frame A", a, "expected id " + hex_id(layout.sample_id));
    }
    if (b.id != layout.angle_id) {
        return frame_error("sample frame B", b, "expected id " + hex_id(layout.angle_id));
    }
    if (a.len != 8) {
        return frame_error("sample frame A", a, "expected len 8");
    }
    if (b.len != 8) {
        return frame_error("sample frame B", b, "expected len 8");
    }
    if (a.data[4] != b.data[7]) {
        return make_error(Errc::protocol, "sample frames A and B of different samples: sequence " +
                                              std::to_string(a.data[4]) + " and " +
                                              std::to_string(b.data[7]));
    }
    GyroSampleWire s;
    std::uint32_t counter = 0;
    for (std::size_t i = 0; i < 4; ++i) {
        counter |= std::uint32_t{a.data[i]} << (8U * i);
    }
    s.counter = counter & counter_mask(layout);
    s.sequence = a.data[4];
    s.status = a.data[5];
    s.trigger_id = get_u16(&a.data[6]);
    std::uint64_t angle = 0;
    for (std::size_t i = 0; i < 7; ++i) {
        angle |= std::uint64_t{b.data[i]} << (8U * i);
    }
    // Sign-extend from bit 55.
    if ((angle & (std::uint64_t{1} << 55U)) != 0) {
        angle |= 0xFF00000000000000ULL;
    }
    s.angle_ndeg = static_cast<std::int64_t>(angle);
    return s;
}

std::string_view to_string(GyroCommand command) {
    switch (command) {
        case GyroCommand::zero:
            return "zero";
        case GyroCommand::stream_start:
            return "stream_start";
        case GyroCommand::stream_stop:
            return "stream_stop";
        case GyroCommand::status:
            return "status";
    }
    return "unknown";
}

namespace {

std::optional<GyroCommand> command_from_code(std::uint8_t code) {
    switch (code) {
        case 0x01:
            return GyroCommand::zero;
        case 0x02:
            return GyroCommand::stream_start;
        case 0x03:
            return GyroCommand::stream_stop;
        case 0x04:
            return GyroCommand::status;
        default:
            return std::nullopt;
    }
}

std::uint8_t command_len(GyroCommand command) {
    return command == GyroCommand::stream_start ? 3 : 1;
}

}  // namespace

CanFrame encode_command(const GyroCanLayout& layout, GyroCommand command, std::uint16_t arg) {
    CanFrame f;
    f.id = layout.command_id;
    f.len = command_len(command);
    f.data[0] = static_cast<std::uint8_t>(command);
    if (command == GyroCommand::stream_start) {
        put_u16(&f.data[1], arg);
    }
    return f;
}

Result<std::pair<GyroCommand, std::uint16_t>> decode_command(const GyroCanLayout& layout,
                                                             const CanFrame& frame) {
    if (frame.id != layout.command_id) {
        return frame_error("command", frame, "expected id " + hex_id(layout.command_id));
    }
    if (frame.len < 1) {
        return frame_error("command", frame, "no command code");
    }
    const auto command = command_from_code(frame.data[0]);
    if (!command) {
        return frame_error("command", frame,
                           "unknown command code " + std::to_string(frame.data[0]));
    }
    if (frame.len != command_len(*command)) {
        return frame_error(
            "command", frame,
            std::string{to_string(*command)} + " has len " + std::to_string(command_len(*command)));
    }
    const std::uint16_t arg = *command == GyroCommand::stream_start ? get_u16(&frame.data[1]) : 0;
    return std::pair{*command, arg};
}

CanFrame encode_reply(const GyroCanLayout& layout, GyroCommand command, std::uint8_t result) {
    CanFrame f;
    f.id = layout.reply_id;
    f.len = 2;
    f.data[0] = static_cast<std::uint8_t>(command);
    f.data[1] = result;
    return f;
}

Result<std::pair<GyroCommand, std::uint8_t>> decode_reply(const GyroCanLayout& layout,
                                                          const CanFrame& frame) {
    if (frame.id != layout.reply_id) {
        return frame_error("reply", frame, "expected id " + hex_id(layout.reply_id));
    }
    // [0] and [1] are the reply; a DAQ that sends more (a status, a vendor's extra bytes) is
    // answered by its first two, never taken for no reply at all (found by the independent
    // peer: a status reply of DLC 3 gave "no reply to status within 500 ms").
    if (frame.len < 2) {
        return frame_error("reply", frame, "expected len 2 or more");
    }
    const auto command = command_from_code(frame.data[0]);
    if (!command) {
        return frame_error("reply", frame, "unknown command code " + std::to_string(frame.data[0]));
    }
    return std::pair{*command, frame.data[1]};
}

CanFrame encode_sync(const GyroCanLayout& layout, std::uint16_t trigger_id) {
    CanFrame f;
    f.id = layout.sync_id;
    f.len = 2;
    put_u16(f.data.data(), trigger_id);
    return f;
}

std::optional<std::uint16_t> decode_sync(const GyroCanLayout& layout, const CanFrame& frame) {
    if (frame.id != layout.sync_id || frame.len != 2) {
        return std::nullopt;
    }
    return get_u16(frame.data.data());
}

CanFrame encode_heartbeat(const GyroCanLayout& layout, std::uint8_t status) {
    CanFrame f;
    f.id = layout.heartbeat_id;
    f.len = 1;
    f.data[0] = status;
    return f;
}

std::optional<std::uint8_t> decode_heartbeat(const GyroCanLayout& layout, const CanFrame& frame) {
    if (frame.id != layout.heartbeat_id || frame.len != 1) {
        return std::nullopt;
    }
    return frame.data[0];
}

}  // namespace gyrocal::protocol
