#include "gyrocal/drivers/modbus/modbus_turntable.hpp"

#include <spdlog/logger.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "gyrocal/api/hex.hpp"

namespace gyrocal::drivers::modbus {

namespace {

using protocol::RegisterField;

constexpr int kMaxReadRegisters = 125;   // Modbus: function 3 reads at most 125 registers
constexpr int kMaxWriteRegisters = 123;  // function 16 writes at most 123

// The fields of the command block, in no particular order; absent ones are skipped.
constexpr std::array<const char*, 6> kBlockFields = {
    "cmd_target_deg", "cmd_rate_deg_s", "cmd_pointing", "cmd_code", "cmd_seq", "cmd_trigger_id"};

// The state fields read with a command or a latch (docs/protocols.md "One round trip").
constexpr std::array<const char*, 9> kStateFields = {
    "status",           "fault_code",         "position_deg", "command_result", "command_ack",
    "latch_trigger_id", "latch_position_deg", "latch_time_s", "time_s"};

// command_result → the error it means (docs/protocols.md "Protocols").
Result<void> command_outcome(const std::string& who, const char* what, int result) {
    const std::string prefix = who + ": " + what + " refused by the controller: ";
    switch (result) {
        case 0:
            return {};
        case 1:
            return make_error(Errc::invalid_state, prefix + "invalid state (command_result 1)");
        case 2:
            return make_error(Errc::fault, prefix + "table in fault or e-stop (command_result 2)");
        case 3:
            return make_error(Errc::not_supported, prefix + "not supported (command_result 3)");
        case 4:
            return make_error(Errc::not_supported, prefix + "unknown command (command_result 4)");
        case 5:
            return make_error(Errc::invalid_argument, prefix + "bad parameter (command_result 5)");
        default:
            return make_error(Errc::protocol,
                              prefix + "unexpected command_result " + std::to_string(result));
    }
}

Clock::duration millis(int ms) {
    return std::chrono::milliseconds{ms};
}

}  // namespace

ModbusTurntable::ModbusTurntable(std::string name, TurntableConfig config, Clock& clock,
                                 std::shared_ptr<spdlog::logger> log)
    : Turntable(std::move(name)),
      config_(std::move(config)),
      clock_(clock),
      link_(
          config_.link, clock, this->name(),
          [this](const std::function<void(DeviceStats&)>& f) { update_stats(f); }, log),
      fifo_layout_(protocol::latch_fifo_layout(config_.map)),
      log_(std::move(log)) {
    for (const char* required : kRequiredFields) {
        if (field(required) == nullptr) {
            throw std::invalid_argument("register map '" + config_.map.name + "' has no field '" +
                                        required + "'");
        }
    }
    int lo = 0x10000;
    int hi = 0;
    for (const char* block_field : kBlockFields) {
        if (const RegisterField* f = field(block_field)) {
            lo = std::min(lo, f->address);
            hi = std::max(hi, f->end_address());
        }
    }
    if (hi - lo > kMaxWriteRegisters) {
        throw std::invalid_argument("register map '" + config_.map.name +
                                    "': the command block spans " + std::to_string(hi - lo) +
                                    " registers, more than one write of 123");
    }
    block_address_ = lo;
    block_count_ = hi - lo;

    // The state block: every state field the map has, read in one request (0–30 in ours).
    lo = 0x10000;
    hi = 0;
    for (const char* state_field : kStateFields) {
        if (const RegisterField* f = field(state_field)) {
            lo = std::min(lo, f->address);
            hi = std::max(hi, f->end_address());
        }
    }
    if (hi - lo <= kMaxReadRegisters) {
        snapshot_address_ = lo;
        snapshot_count_ = hi - lo;
    }

    const bool readable =
        field("latch_trigger_id") != nullptr && field("latch_position_deg") != nullptr;
    const bool requestable = readable && field("cmd_trigger_id") != nullptr;
    const LatchMode mode =
        config_.latch.value_or(requestable ? LatchMode::command : LatchMode::none);
    if (mode == LatchMode::command && !requestable) {
        throw std::invalid_argument(
            "latch: command needs the register map's cmd_trigger_id, "
            "latch_trigger_id and latch_position_deg ('" +
            config_.map.name + "' lacks one)");
    }
    if (mode == LatchMode::hardware && !readable) {
        throw std::invalid_argument(
            "latch: hardware needs the register map's latch_trigger_id "
            "and latch_position_deg ('" +
            config_.map.name + "' lacks one)");
    }
    set_latch_mode(mode);
}

ModbusTurntable::~ModbusTurntable() = default;

AxisPointer* ModbusTurntable::axis_pointer() {
    return field("cmd_pointing") != nullptr ? this : nullptr;
}

PositionLatch* ModbusTurntable::position_latch() {
    return latch_mode() != LatchMode::none ? this : nullptr;
}

LatchFifo* ModbusTurntable::latch_fifo() {
    return latch_mode() == LatchMode::hardware && fifo_depth_ > 0 ? this : nullptr;
}

// ---------------------------------------------------------------- register access

Result<void> ModbusTurntable::read_fields(std::span<const RegisterField* const> fields,
                                          std::span<double> values) {
    int lo = 0x10000;
    int hi = 0;
    for (const RegisterField* f : fields) {
        lo = std::min(lo, f->address);
        hi = std::max(hi, f->end_address());
    }
    if (hi - lo <= kMaxReadRegisters) {
        std::array<std::uint16_t, kMaxReadRegisters> words{};
        const auto span = std::span(words).first(static_cast<std::size_t>(hi - lo));
        if (auto r = link_.read(lo, span); !r) {
            return r;
        }
        for (std::size_t i = 0; i < fields.size(); ++i) {
            const auto offset = static_cast<std::size_t>(fields[i]->address - lo);
            values[i] = protocol::decode_field(
                *fields[i], span.subspan(offset, protocol::word_count(fields[i]->type)));
        }
        return {};
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
        auto v = read_field(*fields[i]);
        if (!v) {
            return v.error();
        }
        values[i] = v.value();
    }
    return {};
}

Result<double> ModbusTurntable::read_field(const RegisterField& f) {
    std::array<std::uint16_t, 4> words{};
    const auto span = std::span(words).first(protocol::word_count(f.type));
    if (auto r = link_.read(f.address, span); !r) {
        return r.error();
    }
    return protocol::decode_field(f, span);
}

Result<void> ModbusTurntable::command(const char* what, const Command& c) {
    const std::uint16_t seq = next_seq_;
    // 0 is the controller's "no command yet": never send it.
    next_seq_ = next_seq_ == 0xFFFF ? std::uint16_t{1} : static_cast<std::uint16_t>(next_seq_ + 1);

    std::vector<std::uint16_t> block(static_cast<std::size_t>(block_count_), 0);
    const auto put = [&](const char* key, double value) -> Result<void> {
        const RegisterField* f = field(key);
        if (f == nullptr) {
            return {};
        }
        const auto offset = static_cast<std::size_t>(f->address - block_address_);
        auto r = protocol::encode_field(
            *f, value, std::span(block).subspan(offset, protocol::word_count(f->type)));
        if (!r) {
            return make_error(Errc::invalid_argument,
                              name() + ": " + what + ": " + key + ": " + r.error().message);
        }
        return {};
    };
    for (auto r : {put("cmd_target_deg", c.target_deg), put("cmd_rate_deg_s", c.rate_deg_s),
                   put("cmd_pointing", c.pointing), put("cmd_code", static_cast<double>(c.code)),
                   put("cmd_seq", seq), put("cmd_trigger_id", c.trigger)}) {
        if (!r) {
            return r;
        }
    }
    // One write: the controller sees the whole block or none of it. Retries resend this same
    // block, same cmd_seq, so a command whose reply was lost is not executed twice.
    latch_.reset();
    std::optional<Snapshot> snap;
    if (write_read_ && snapshot_count_ > 0) {
        // Function 23: the write and then the state block, one round trip; the controller
        // acts before it reads, so the reply carries the outcome (and a latch's position).
        Snapshot got{std::vector<std::uint16_t>(static_cast<std::size_t>(snapshot_count_)), {}};
        auto r = link_.write_read(block_address_, block, snapshot_address_, got.words);
        if (r) {
            got.t = clock_.now();
            snap = std::move(got);
        } else if (r.error().code == Errc::not_supported) {
            // Exception 01: nothing was written. Fall back for good, and say so once.
            write_read_ = false;
            if (log_) {
                // docs/protocols.md "One round trip": the fallback.
                log_->warn(
                    "{}: the controller refused function 23 (read/write multiple): "
                    "two round trips a command and a latch from now on",
                    name());
            }
        } else {
            return r;
        }
    }
    if (!snap) {
        if (auto r = link_.write(block_address_, block); !r) {
            return r;
        }
    }

    const auto deadline = clock_.now() + millis(config_.command_timeout_ms);
    for (;;) {
        double ack = 0.0;
        double result = 0.0;
        if (snap) {
            ack = snapshot_field(*snap, "command_ack");
            result = snapshot_field(*snap, "command_result");
        } else if (snapshot_count_ > 0) {
            auto got = read_snapshot();
            if (!got) {
                return got.error();
            }
            snap = std::move(got.value());
            ack = snapshot_field(*snap, "command_ack");
            result = snapshot_field(*snap, "command_result");
        } else {
            const std::array<const RegisterField*, 2> ack_fields = {field("command_result"),
                                                                    field("command_ack")};
            std::array<double, 2> v{};
            if (auto r = read_fields(ack_fields, v); !r) {
                return r;
            }
            result = v[0];
            ack = v[1];
        }
        if (static_cast<std::uint16_t>(ack) == seq) {
            if (c.code == TableCommand::latch && snap) {
                if (auto p = snapshot_latch(*snap, c.trigger)) {
                    latch_ = Latch{c.trigger, *p,
                                   static_cast<unsigned>(snapshot_field(*snap, "status"))};
                }
            }
            return command_outcome(name(), what, static_cast<int>(result));
        }
        if (clock_.now() >= deadline) {
            return make_error(Errc::timeout,
                              name() + ": " + what + ": command_ack is " +
                                  std::to_string(static_cast<int>(ack)) + ", not cmd_seq " +
                                  std::to_string(seq) + ", after " +
                                  std::to_string(config_.command_timeout_ms) + " ms");
        }
        clock_.sleep_for(millis(config_.poll_interval_ms));
        snap.reset();  // a controller that acts after its reply: read the state again
    }
}

Result<ModbusTurntable::Snapshot> ModbusTurntable::read_snapshot() {
    Snapshot s{std::vector<std::uint16_t>(static_cast<std::size_t>(snapshot_count_)), {}};
    if (auto r = link_.read(snapshot_address_, s.words); !r) {
        return r.error();
    }
    s.t = clock_.now();
    return s;
}

double ModbusTurntable::snapshot_field(const Snapshot& s, const char* key) const {
    const RegisterField* f = field(key);
    if (f == nullptr) {
        return 0.0;
    }
    const auto offset = static_cast<std::size_t>(f->address - snapshot_address_);
    return protocol::decode_field(
        *f, std::span(s.words).subspan(offset, protocol::word_count(f->type)));
}

std::optional<TablePosition> ModbusTurntable::snapshot_latch(const Snapshot& s,
                                                             std::uint32_t trigger) const {
    if (field("latch_trigger_id") == nullptr || field("latch_position_deg") == nullptr ||
        static_cast<std::uint32_t>(snapshot_field(s, "latch_trigger_id")) != trigger) {
        return std::nullopt;
    }
    Clock::time_point t = s.t;
    if (field("latch_time_s") != nullptr && field("time_s") != nullptr) {
        // The controller's clock is not ours: take only the age of the latch from it.
        t -= std::chrono::duration_cast<Clock::duration>(
            Seconds{snapshot_field(s, "time_s") - snapshot_field(s, "latch_time_s")});
    }
    const auto bits = static_cast<unsigned>(snapshot_field(s, "status"));
    return TablePosition{Angle::degrees(snapshot_field(s, "latch_position_deg")), t, trigger,
                         ((bits >> 2) & 1U) != 0};
}

// ---------------------------------------------------------------- lifecycle

Result<void> ModbusTurntable::do_connect() {
    if (auto r = link_.open(); !r) {
        return r;
    }
    // command_ack, the limits and (latch: hardware) latch_fifo_depth in one read where they
    // fit one (16 … 113 in our map: a round trip is 150 ms behind a gateway); a controller
    // whose map ends before the FIFO refuses that read (exception 02), and is asked field by
    // field without it.
    std::vector<const RegisterField*> fields = {field("command_ack")};
    for (const char* key : {"max_rate_deg_s", "accel_deg_s2"}) {
        if (const RegisterField* f = field(key)) {
            fields.push_back(f);
        }
    }
    const std::size_t base_fields = fields.size();
    const bool ask_fifo = fifo_layout_ && latch_mode() == LatchMode::hardware;
    if (ask_fifo) {
        fields.push_back(&fifo_layout_->depth);
    }
    std::vector<double> values(fields.size(), 0.0);
    auto got = read_fields(fields, values);
    std::optional<Error> no_fifo;
    if (!got && ask_fifo && got.error().code != Errc::io && got.error().code != Errc::timeout) {
        no_fifo = got.error();
        fields.resize(base_fields);
        values.resize(base_fields);
        got = read_fields(fields, values);
    }
    if (!got) {
        link_.close();
        return got.error();
    }
    // Follow the controller's last sequence number, so a restarted driver never repeats it.
    const auto last = static_cast<std::uint16_t>(values[0]);
    next_seq_ = last == 0xFFFF ? std::uint16_t{1} : static_cast<std::uint16_t>(last + 1);

    TableLimits limits = this->limits();
    for (std::size_t i = 1; i < base_fields; ++i) {
        if (fields[i]->name == "max_rate_deg_s") {
            limits.max_rate = AngularRate::deg_per_s(values[i]);
        } else {
            limits.accel_deg_s2 = values[i];
        }
    }
    set_limits(limits);
    fifo_depth_ = 0;
    if (ask_fifo) {
        // The capability register: a controller without the FIFO answers 0 there, or
        // exception 02 where its map ends before it (docs/protocols.md "The latch FIFO").
        const int announced = no_fifo ? 0 : static_cast<int>(values[base_fields]);
        fifo_depth_ = std::min(announced, fifo_layout_->entries_in(kMaxReadRegisters));
        if (log_ && fifo_depth_ == 0) {
            log_->info("{}: no latch FIFO ({}): one latch read a trigger", name(),
                       no_fifo ? no_fifo->message : std::string{"latch_fifo_depth is 0"});
        }
    }
    return {};
}

void ModbusTurntable::do_disconnect() {
    link_.close();
}

// ---------------------------------------------------------------- commands

Result<void> ModbusTurntable::do_zero() {
    return command("zero", {TableCommand::zero});
}

Result<void> ModbusTurntable::do_move_to(Angle target, AngularRate rate) {
    return command("move_to", {TableCommand::move_to, target.deg(), std::abs(rate.deg_s())});
}

Result<void> ModbusTurntable::do_move_by(Angle delta, AngularRate rate) {
    return command("move_by", {TableCommand::move_by, delta.deg(), std::abs(rate.deg_s())});
}

Result<void> ModbusTurntable::do_spin(AngularRate rate) {
    return command("spin", {TableCommand::spin, 0.0, rate.deg_s()});
}

Result<void> ModbusTurntable::do_stop() {
    return command("stop", {TableCommand::stop});
}

Result<void> ModbusTurntable::do_emergency_stop() {
    link_.reopen_now();  // an e-stop does not wait out a reconnect backoff
    return command("emergency_stop", {TableCommand::emergency_stop});
}

Result<void> ModbusTurntable::do_clear_fault() {
    return command("clear_fault", {TableCommand::clear_fault});
}

Result<void> ModbusTurntable::set_pointing(Pointing pointing) {
    if (auto r = require_active("set_pointing"); !r) {
        return r;
    }
    if (field("cmd_pointing") == nullptr) {
        return make_error(Errc::not_supported, name() + ": the register map has no cmd_pointing");
    }
    Command c{TableCommand::set_pointing};
    c.pointing = static_cast<std::uint16_t>(pointing);
    return command("set_pointing", c);
}

Result<void> ModbusTurntable::request_latch(std::uint32_t trigger) {
    if (auto r = require_active("request_latch"); !r) {
        return r;
    }
    if (latch_mode() != LatchMode::command) {
        return make_error(Errc::not_supported, name() + ": latch is " +
                                                   std::string{to_string(latch_mode())} +
                                                   ", not command: the host does not request it");
    }
    Command c{TableCommand::latch};
    c.trigger = trigger;
    return command("latch", c);
}

// ---------------------------------------------------------------- reads

Result<void> ModbusTurntable::fault_in_status(unsigned bits, const char* operation) {
    const bool fault = ((bits >> 3) & 1U) != 0;
    const bool estop = ((bits >> 4) & 1U) != 0;
    if (!fault && !estop) {
        return {};
    }
    return make_error(Errc::fault, name() + ": " + operation + ": the table reports " +
                                       (estop ? "an e-stop" : "a fault") + " (status 0x" +
                                       hex_byte(static_cast<std::uint8_t>(bits), HexCase::upper) +
                                       ")");
}

Result<TablePosition> ModbusTurntable::do_position() {
    auto v = read_field(*field("position_deg"));
    if (!v) {
        return v.error();
    }
    return TablePosition{Angle::degrees(v.value()), clock_.now(), std::nullopt};
}

Result<TableStatus> ModbusTurntable::do_status() {
    const RegisterField* status = field("status");
    const RegisterField* fault_code = field("fault_code");
    std::array<double, 2> v{};
    const std::array<const RegisterField*, 2> both = {status, fault_code};
    auto r =
        fault_code != nullptr ? read_fields(both, v) : read_fields(std::span(both).first(1), v);
    if (!r) {
        return r.error();
    }
    const auto bits = static_cast<unsigned>(v[0]);
    const auto bit = [bits](unsigned n) { return ((bits >> n) & 1U) != 0; };
    TableStatus s;
    s.ready = bit(0);
    s.moving = bit(1);
    s.in_position = bit(2);
    s.fault = bit(3);
    s.estop = bit(4);
    s.remote = bit(5);
    s.pointing_busy = bit(6);
    s.fault_code = static_cast<int>(v[1]);
    return s;
}

Result<Pointing> ModbusTurntable::do_pointing() {
    const RegisterField* f = field("pointing");
    if (f == nullptr) {
        return make_error(Errc::not_supported, name() + ": the register map has no pointing");
    }
    auto v = read_field(*f);
    if (!v) {
        return v.error();
    }
    const int code = static_cast<int>(v.value());
    if (code < 0 || code > 4) {
        return make_error(Errc::protocol,
                          name() + ": pointing code " + std::to_string(code) + " is not 0…4");
    }
    return static_cast<Pointing>(code);  // 0 up, 1 north, 2 south, 3 east, 4 west
}

Result<std::vector<std::optional<TablePosition>>> ModbusTurntable::latched_positions(
    std::span<const std::uint32_t> triggers) {
    if (auto r = require_active("latched_positions", true); !r) {
        return r.error();
    }
    if (latch_fifo() == nullptr || triggers.size() > depth()) {
        return make_error(Errc::not_supported,
                          name() + ": latched_positions: " + std::to_string(triggers.size()) +
                              " latches, the latch FIFO holds " + std::to_string(fifo_depth_));
    }
    const protocol::LatchFifoLayout& l = *fifo_layout_;
    std::vector<std::uint16_t> words(
        static_cast<std::size_t>(l.end_address(fifo_depth_) - l.first_address()));
    if (auto r = link_.read(l.first_address(), words); !r) {
        return r.error();
    }
    const Clock::time_point read_at = clock_.now();
    const double now_s = protocol::decode_field(
        l.time_s, std::span<const std::uint16_t>(words).subspan(
                      static_cast<std::size_t>(l.time_s.address - l.first_address()),
                      protocol::word_count(l.time_s.type)));
    std::vector<std::optional<TablePosition>> out(triggers.size());
    for (int k = 0; k < fifo_depth_; ++k) {
        const protocol::LatchFifoEntry e = l.entry(words, k);
        if (e.trigger_id == 0) {
            break;  // entries fill from 0: the rest are empty too
        }
        for (std::size_t i = 0; i < triggers.size(); ++i) {
            if (triggers[i] != e.trigger_id || out[i]) {
                continue;
            }
            // The status rides with each latch: a fault or an e-stop at any of them is a
            // device fault (issue 16.3), not a position.
            if (auto f = fault_in_status(e.status, "latched_positions"); !f) {
                return f.error();
            }
            const auto age =
                std::chrono::duration_cast<Clock::duration>(Seconds{now_s - e.latch_time_s});
            out[i] = TablePosition{Angle::degrees(e.position_deg), read_at - age, e.trigger_id,
                                   ((e.status >> 2U) & 1U) != 0};
        }
    }
    return out;
}

Result<TablePosition> ModbusTurntable::latched_position(std::uint32_t trigger) {
    if (auto r = require_active("latched_position", true); !r) {
        return r.error();
    }
    if (position_latch() == nullptr) {
        return make_error(Errc::not_supported, name() + ": the register map has no latch fields");
    }
    const auto fault_check = [this](unsigned bits) {
        // The status rides along: a fault or an e-stop in any reply is a device fault at once
        // (issue 16.3), not a latched position.
        return fault_in_status(bits, "latched_position");
    };
    if (latch_ && latch_->trigger == trigger) {
        // Its request's function-23 reply carried it: no further round trip (issue 24.4).
        const Latch latch = *latch_;
        latch_.reset();
        if (auto f = fault_check(latch.status); !f) {
            return f.error();
        }
        return latch.position;
    }
    const auto deadline = clock_.now() + millis(config_.command_timeout_ms);
    for (;;) {
        std::uint32_t latched = 0;
        if (snapshot_count_ > 0) {
            auto snap = read_snapshot();
            if (!snap) {
                return snap.error();
            }
            if (auto f = fault_check(static_cast<unsigned>(snapshot_field(snap.value(), "status")));
                !f) {
                return f.error();
            }
            if (auto p = snapshot_latch(snap.value(), trigger)) {
                return *p;
            }
            latched = static_cast<std::uint32_t>(snapshot_field(snap.value(), "latch_trigger_id"));
        } else {
            const RegisterField* latch_time = field("latch_time_s");
            const RegisterField* time = field("time_s");
            const bool timed = latch_time != nullptr && time != nullptr;
            std::vector<const RegisterField*> fields = {
                field("latch_trigger_id"), field("latch_position_deg"), field("status")};
            if (timed) {
                fields.push_back(latch_time);
                fields.push_back(time);
            }
            std::array<double, 5> v{};
            if (auto r = read_fields(fields, std::span(v).first(fields.size())); !r) {
                return r.error();
            }
            const auto bits = static_cast<unsigned>(v[2]);
            if (auto f = fault_check(bits); !f) {
                return f.error();
            }
            latched = static_cast<std::uint32_t>(v[0]);
            if (latched == trigger) {
                Clock::time_point t = clock_.now();
                if (timed) {
                    t -= std::chrono::duration_cast<Clock::duration>(Seconds{v[4] - v[3]});
                }
                return TablePosition{Angle::degrees(v[1]), t, trigger, ((bits >> 2) & 1U) != 0};
            }
        }
        if (clock_.now() >= deadline) {
            return make_error(Errc::timeout, name() + ": no latch for trigger " +
                                                 std::to_string(trigger) + " after " +
                                                 std::to_string(config_.command_timeout_ms) +
                                                 " ms (latched: " + std::to_string(latched) + ")");
        }
        clock_.sleep_for(millis(config_.poll_interval_ms));
    }
}

}  // namespace gyrocal::drivers::modbus
