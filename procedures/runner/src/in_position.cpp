// The runner's in-position hold and its reading-window flags (docs/protocols.md "In position"
// and "One round trip"; issue 24.4): a reading is taken only after the table's in-position
// flag has held for the station's turntable.in_position_hold_ms in every status read, so a
// flag that bounces after a move (in position 50 ms, out, settled 300 ms later) gives no
// reading in the bounce; a window that runs long for its link is flagged with its cause.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gyrocal/runner/runner.hpp"

namespace gyrocal::runner {

namespace {

std::string where(const engine::Op& op) {
    return op.where.describe() + ": ";
}

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

Clock::duration hold_duration(int ms) {
    return std::chrono::milliseconds{ms};
}

}  // namespace

Result<bool> Runner::hold_read(const engine::Op& op) {
    const auto s = devices_.turntable->status();
    if (!s) {
        return make_error(s.error().code, where(op) + s.error().message);
    }
    if (s.value().fault || s.value().estop) {
        return make_error(Errc::fault, where(op) + "the table reports a fault (code " +
                                           std::to_string(s.value().fault_code) + ")");
    }
    return s.value().in_position && !s.value().moving && !s.value().pointing_busy;
}

Result<void> Runner::hold_in_position(const engine::Op& op) {
    const int hold_ms = limits_.in_position_hold_ms;
    if (hold_ms <= 0) {
        held_ = true;
        return {};
    }
    const auto hold = hold_duration(hold_ms);
    // Reads a quarter of the hold apart at most: a bounce shorter than the gap between two
    // reads could pass unseen; a chain with a longer gap (a settle, a slow link) starts again.
    const auto gap = hold / 4;
    const auto poll = std::max(std::chrono::duration_cast<Clock::duration>(options_.status_poll),
                               std::min<Clock::duration>(gap, std::chrono::milliseconds{10}));
    const auto deadline =
        clock_.now() + std::chrono::duration_cast<Clock::duration>(options_.move_timeout_margin);
    for (;;) {
        const auto before = clock_.now();
        if (held_since_ && before - last_hold_read_ > gap) {
            held_since_.reset();
        }
        auto in = hold_read(op);
        if (!in) {
            return in.error();
        }
        const auto now = clock_.now();
        last_hold_read_ = now;
        if (!in.value()) {
            held_since_.reset();
        } else {
            if (!held_since_) {
                held_since_ = before;
            }
            if (now - *held_since_ >= hold) {
                held_ = true;
                return {};
            }
        }
        if (now >= deadline) {
            return make_error(Errc::timeout,
                              where(op) + "the table's in-position flag did not hold " +
                                  std::to_string(hold_ms) + " ms (in_position_hold_ms) within " +
                                  num(options_.move_timeout_margin.count()) + " s");
        }
        const auto left = held_since_ ? *held_since_ + hold - now : hold;
        if (auto w = wait_for(std::clamp<Clock::duration>(left, Clock::duration{1}, poll)); !w) {
            return w;
        }
    }
}

Result<void> Runner::settle(double duration_s, std::optional<Clock::time_point> at_rest,
                            const engine::Op& op) {
    const auto d =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration_s));
    // Right after a move, from when the table was seen at rest (its in-position read's round
    // trip is part of the settle, not added to it); else from now.
    auto start = at_rest && !clock_.is_virtual() ? std::min(*at_rest, clock_.now()) : clock_.now();
    if (next_is_table_zero_ && !clock_.is_virtual()) {
        // A table zero after the settle acts half its command's round trip after it goes
        // out: sent that much early, it zeroes the table at the settle's end, not 75 ms past
        // it behind a 150 ms gateway (the hold below still ends before it is sent).
        start -=
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(
                devices_.turntable->stats().last_latency_ms / 2.0));
    }
    const auto hold = hold_duration(limits_.in_position_hold_ms);
    if (held_ || limits_.in_position_hold_ms <= 0 || d < hold) {
        return wait_until(start + d);
    }
    // The settle's tail is the hold: no time beyond the settle when the table stays put. On
    // the real clock it starts one status round trip early, so its last read returns by the
    // settle's end (a 150 ms gateway; a virtual clock's reads take no station time).
    auto tail = std::chrono::duration_cast<Clock::duration>(hold);
    if (!clock_.is_virtual()) {
        tail += std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double, std::milli>(devices_.turntable->stats().last_latency_ms));
    }
    if (auto w = wait_until(start + d - std::min(tail, d)); !w) {
        return w;
    }
    held_since_.reset();
    if (auto h = hold_in_position(op); !h) {
        return h;
    }
    return wait_until(start + d);  // never shorter than the procedure's settle
}

std::uint64_t Runner::link_reopenings() const {
    return devices_.turntable->stats().reconnects + devices_.gyro->stats().reconnects;
}

void Runner::flag_window(const engine::Sample& s, const engine::Op& op, double window_s,
                         double max_latch_s, int retried, std::uint64_t reopened) {
    const std::string reading = where(op) + "reading " + std::to_string(s.reading + 1) + ": ";
    if (reopened > 0) {
        flag("link_reopened",
             reading + "a device link hung up and was reopened " + std::to_string(reopened) +
                 " time(s) during the reading; the driver read the device's state back before "
                 "it went on (its device log says what it found)");
    }
    const auto n = std::max(1.0, std::round(s.average_s * options_.samples_per_second));
    const double spacing = s.average_s / n;
    // 10 % over the plan, or half a spacing on a short window: a link's jitter is no cause.
    if (window_s <= s.average_s * 1.1 && window_s <= s.average_s + spacing / 2) {
        return;
    }
    std::string cause;
    if (retried > 0) {
        cause = std::to_string(retried) + " trigger(s) taken again (sample_retried)";
    } else if (max_latch_s > spacing) {
        const auto st = devices_.turntable->stats();
        cause = "a trigger's latch took up to " + num(std::round(max_latch_s * 1e4) / 10.0) +
                " ms, more than the " + num(spacing * 1e3) +
                " ms between triggers: the link's latency (the table's round trip up to " +
                num(std::round(st.max_latency_ms * 10.0) / 10.0) + " ms)";
    } else {
        cause = "the waits between triggers ran late";
    }
    flag("reading_window", reading + "the window lasted " + num(std::round(window_s * 1e3) / 1e3) +
                               " s from its first trigger, planned " + num(s.average_s) +
                               " s: " + cause);
}

Result<void> Runner::take_from_fifo(drivers::LatchFifo& fifo, std::vector<Latched>& slots,
                                    const engine::Op& op, ReadingNotes& notes) {
    std::vector<std::size_t> waiting;
    std::vector<std::uint32_t> triggers;
    for (std::size_t i = 0; i < slots.size(); ++i) {
        if (slots[i].deferred) {
            waiting.push_back(i);
            triggers.push_back(slots[i].trigger);
        }
    }
    if (waiting.empty()) {
        return {};
    }
    auto got = fifo.latched_positions(triggers);
    if (!got) {
        return make_error(got.error().code, where(op) + got.error().message);
    }
    for (std::size_t j = 0; j < waiting.size(); ++j) {
        Latched& l = slots[waiting[j]];
        l.deferred = false;
        const auto& p = got.value()[j];
        if (!p) {
            // Not in the FIFO (the latch input missed the trigger): the table is read now,
            // flagged with its skew, as an unlatched trigger (docs/devices.md "Trigger contract").
            auto now = devices_.turntable->position();
            if (!now) {
                return make_error(now.error().code, where(op) + now.error().message);
            }
            l.table_deg = now.value().angle.deg();
            ++notes.unlatched;
            notes.max_skew_s =
                std::max(notes.max_skew_s, std::abs(seconds_between(l.gyro.t, now.value().t)));
            notes.unlatched_reason =
                "the latch FIFO held no latch for trigger " + std::to_string(l.trigger);
            continue;
        }
        l.table_deg = p->angle.deg();
        l.in_position = p->in_position;
    }
    // A latch whose status showed the table out of position (a bounce) is taken again once the
    // flag has held, with a single latch (issue 24.4): at most latch_retries a reading.
    for (const std::size_t i : waiting) {
        if (!slots[i].in_position || *slots[i].in_position) {
            continue;
        }
        if (notes.out_of_position >= options_.latch_retries) {
            notes.not_in_position = true;
            continue;
        }
        ++notes.retried;
        ++notes.out_of_position;
        notes.retry_reason = "the table's status at the latch of trigger " +
                             std::to_string(slots[i].trigger) + " showed it out of position";
        held_ = false;
        held_since_.reset();
        if (auto h = hold_in_position(op); !h) {
            return h;
        }
        auto again = latch_one(op, notes, false);
        if (!again) {
            return again.error();
        }
        slots[i] = again.value();
    }
    return {};
}

}  // namespace gyrocal::runner
