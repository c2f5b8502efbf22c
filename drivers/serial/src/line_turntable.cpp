#include "gyrocal/drivers/serial/line_turntable.hpp"

#include <spdlog/logger.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <vector>

namespace gyrocal::drivers::serial {

namespace {

using SteadyClock = std::chrono::steady_clock;

// TGT? prints nine decimals: a target within a micro-degree is the one sent.
constexpr double kSameTargetDeg = 1e-6;

std::vector<std::string> words(std::string_view s) {
    std::istringstream in{std::string{s}};
    std::vector<std::string> out;
    for (std::string w; in >> w;) {
        out.push_back(w);
    }
    return out;
}

std::optional<double> to_double(const std::string& s) {
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || ptr != s.data() + s.size()) {
        return std::nullopt;
    }
    return v;
}

template <class T>
std::optional<T> to_integer(const std::string& s, int base = 10) {
    T v{};
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
    if (ec != std::errc{} || ptr != s.data() + s.size()) {
        return std::nullopt;
    }
    return v;
}

std::string number_text(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

Error malformed(std::string_view reply) {
    return make_error(Errc::protocol, "malformed reply '" + std::string{reply} + "'");
}

// "ERR <code> <text>" → its Errc (docs/protocols.md: 1 invalid state, 2 fault, 3 not supported, 4
// unknown command, 5 bad request).
Error err_reply(const std::string& request, std::string_view reply) {
    const auto w = words(reply);
    // Assigned in an if, not by a ternary with std::nullopt: GCC 12 at -O1 (the sanitizer
    // builds) takes the ternary's empty branch for an uninitialised read (-Wmaybe-uninitialized).
    std::optional<int> code;
    if (w.size() >= 2) {
        code = to_integer<int>(w[1]);
    }
    Errc errc = Errc::protocol;
    if (code == 1) {
        errc = Errc::invalid_state;
    } else if (code == 2) {
        errc = Errc::fault;
    } else if (code == 3 || code == 4) {
        errc = Errc::not_supported;
    } else if (code == 5) {
        errc = Errc::invalid_argument;
    }
    const auto text_at = reply.find(' ', 4);
    const std::string text =
        text_at == std::string_view::npos ? std::string{} : std::string{reply.substr(text_at + 1)};
    return make_error(errc, "controller refused '" + request +
                                "': " + (code ? "ERR " + std::to_string(*code) + " " : "") + text);
}

bool is_hex(char c) {
    return (c >= '0' && c <= '9') || (c >= 'A' && c <= 'F') || (c >= 'a' && c <= 'f');
}

// A line shaped like "<printable payload>*XY" whose checksum simply does not match is a
// damaged reply; anything else that fails to parse is noise.
bool checksum_shaped(std::string_view line) {
    if (!line.empty() && line.back() == '\r') {
        line.remove_suffix(1);
    }
    const auto star = line.rfind('*');
    if (star == std::string_view::npos || star + 3 != line.size() || !is_hex(line[star + 1]) ||
        !is_hex(line[star + 2])) {
        return false;
    }
    for (std::size_t i = 0; i < star; ++i) {
        const auto b = static_cast<unsigned char>(line[i]);
        if (b < 0x20 || b > 0x7E || b == '*') {
            return false;
        }
    }
    return true;
}

}  // namespace

LineTurntable::LineTurntable(std::string name, TurntableParams params, Clock& clock,
                             std::shared_ptr<spdlog::logger> log)
    : Turntable(std::move(name)), params_(std::move(params)), clock_(clock), log_(std::move(log)) {
    set_limits(TableLimits{AngularRate::deg_per_s(params_.max_rate_deg_s), params_.accel_deg_s2});
    set_latch_mode(params_.latch);
}

LineTurntable::~LineTurntable() {
    link_.close();
}

Error LineTurntable::failed(Error error) {
    update_stats([](DeviceStats& s) { ++s.errors; });
    if (error.code == Errc::io) {
        link_.close();
        return fail(std::move(error));
    }
    return error;
}

void LineTurntable::discard(const std::string& line) {
    const bool damaged = checksum_shaped(line);
    update_stats([&](DeviceStats& s) { ++(damaged ? s.bad_checksums : s.garbage); });
}

Result<void> LineTurntable::do_connect() {
    if (link_.is_open()) {
        link_.close();
        update_stats([](DeviceStats& s) { ++s.reconnects; });
    }
    framer_ = protocol::LineFramer{};
    partial_pending_ = false;
    if (auto r = link_.open(params_.link.device, params_.link.baud); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return r;
    }
    identity_.clear();
    auto idn = transact("IDN?", "IDN", Retry::safe);
    if (!idn) {
        link_.close();
        return idn.error();
    }
    identity_ = idn.value();
    return {};
}

void LineTurntable::do_disconnect() {
    link_.close();
}

Result<void> LineTurntable::reconnect(const std::string& cause) {
    if (auto r = link_.reopen(std::chrono::milliseconds(params_.link.reconnect_ms), cause); !r) {
        return failed(make_error(Errc::io, name() + ": " + r.error().message));
    }
    update_stats([](DeviceStats& s) { ++s.reconnects; });
    framer_ = protocol::LineFramer{};
    partial_pending_ = false;
    if (identity_.empty() || verifying_identity_) {
        return {};  // connecting (IDN? follows), or a hang-up during this very check
    }
    // Whatever answers at the path is asked who it is before the state read-back is trusted: a
    // freed /dev/pts/N or /dev/ttyUSB0 is handed to the next device that asks for one, and a
    // LAT? answered by another controller would take its latch for this one's (docs/protocols.md
    // "A hang-up on a request that must not be repeated blindly").
    verifying_identity_ = true;
    auto idn = transact("IDN?", "IDN", Retry::safe);
    verifying_identity_ = false;
    if (!idn) {
        return failed(make_error(Errc::io, name() + ": " + link_.device() + " reopened after it " +
                                               cause +
                                               ", but IDN? failed: " + idn.error().message));
    }
    if (idn.value() != identity_) {
        return failed(make_error(Errc::io, name() + ": " + link_.device() + " reopened after it " +
                                               cause + ", but another device answers: '" +
                                               idn.value() + "', not '" + identity_ + "'"));
    }
    return {};
}

Result<std::string> LineTurntable::transact(const std::string& request, std::string_view keyword,
                                            Retry retry) {
    if (!link_.is_open()) {
        if (auto r = reconnect("was closed"); !r) {
            return r.error();
        }
    }
    update_stats([](DeviceStats& s) { ++s.requests; });
    hung_up_after_send_ = false;
    const std::string framed = protocol::frame_line(request);
    const auto timeout = std::chrono::milliseconds(params_.link.timeout_ms);
    Error last{Errc::timeout, {}};
    for (int attempt = 0; attempt <= params_.link.retries; ++attempt) {
        if (attempt > 0) {
            update_stats([](DeviceStats& s) { ++s.retries; });
        }
        // Whatever is left from an earlier, failed exchange is not this request's reply.
        link_.discard_input();
        if (partial_pending_) {
            update_stats([](DeviceStats& s) { ++s.garbage; });
        }
        framer_ = protocol::LineFramer{};
        partial_pending_ = false;

        auto sent = SteadyClock::now();
        if (auto w = link_.write(framed); !w) {
            // Nothing was sent: reopen and send it again, whatever the request (issue 16.4).
            if (auto r = reconnect("hung up (" + w.error().message + ")"); !r) {
                return r.error();
            }
            if (auto again = link_.write(framed); !again) {
                return failed(again.error());
            }
            // The reply is awaited from this send: the reopen may have taken seconds, and a
            // deadline counted from the failed write would have passed, the reply discarded
            // and the request sent a second time (a MOV refused as the first one runs).
            sent = SteadyClock::now();
        }
        // Latency is the link's real round trip, so it is measured on the steady clock, not the
        // station clock (which stands still in virtual time).
        const auto deadline = sent + timeout;
        bool damaged = false;
        while (!damaged) {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                deadline - SteadyClock::now());
            if (left.count() <= 0) {
                break;
            }
            auto bytes = link_.read_some(left);
            if (!bytes) {
                // A hang-up while waiting for the reply: the request may have reached the
                // controller. Reopened, a safe request is asked again; MVR and TRG are not.
                const std::string cause = "hung up (" + bytes.error().message + ")";
                if (auto r = reconnect(cause); !r) {
                    return r.error();
                }
                // Errc::protocol: the reply was lost, the link is back (not a lost device).
                last = make_error(Errc::protocol, name() + ": " + link_.device() + " " + cause +
                                                      " during '" + request + "'; reopened");
                hung_up_after_send_ = true;
                damaged = true;
                break;
            }
            if (bytes.value().empty()) {
                continue;
            }
            partial_pending_ = bytes.value().back() != '\n';
            for (const std::string& line : framer_.push(bytes.value())) {
                auto payload = protocol::parse_line(line);
                if (!payload) {
                    discard(line);
                    if (checksum_shaped(line)) {
                        damaged = true;  // this was the reply, broken on the wire
                        last =
                            make_error(Errc::protocol, name() + ": reply to '" + request +
                                                           "' damaged: " + payload.error().message);
                    }
                    continue;
                }
                const std::string& p = payload.value();
                const bool is_err = p.rfind("ERR ", 0) == 0;
                const bool is_reply = p.rfind(std::string{keyword}, 0) == 0 &&
                                      (p.size() == keyword.size() || p[keyword.size()] == ' ');
                if (!is_err && !is_reply) {
                    discard(line);  // a late answer to an earlier request
                    continue;
                }
                const double ms =
                    std::chrono::duration<double, std::milli>(SteadyClock::now() - sent).count();
                update_stats([&](DeviceStats& s) { s.record_latency(ms); });
                if (is_err) {
                    update_stats([](DeviceStats& s) { ++s.errors; });
                    return err_reply(request, p);
                }
                return p;
            }
        }
        if (!damaged) {
            update_stats([](DeviceStats& s) { ++s.timeouts; });
            last = make_error(Errc::timeout, name() + ": no reply to '" + request + "' within " +
                                                 std::to_string(params_.link.timeout_ms) + " ms");
        }
        if (retry == Retry::unsafe) {
            last.message += " (not retried: the controller may have acted on it)";
            break;
        }
    }
    if (params_.link.retries > 0 && retry == Retry::safe) {
        last.message += " (after " + std::to_string(params_.link.retries + 1) + " attempts)";
    }
    return failed(std::move(last));
}

Result<void> LineTurntable::command(const std::string& request, std::string_view command_name,
                                    Retry retry) {
    auto r = transact(request, "OK", retry);
    if (!r) {
        return r.error();
    }
    const auto w = words(r.value());
    if (w.size() < 2 || w[1] != command_name) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return malformed(r.value());
    }
    return {};
}

Result<void> LineTurntable::do_zero() {
    return command("ZER", "ZER", Retry::safe);
}

Result<void> LineTurntable::do_move_to(Angle target, AngularRate rate) {
    const std::string request =
        "MOV " + number_text(target.deg(), 9) + " " + number_text(rate.deg_s(), 6);
    auto r = command(request, "MOV", Retry::safe);
    if (r || !hung_up_after_send_ || r.error().code != Errc::invalid_state) {
        return r;
    }
    // A hang-up after the MOV went out, and the MOV sent again refused with ERR 1 (the table
    // is moving): the first one was executed if the controller's target is this one. An
    // absolute move is safe to repeat at rest, not while it runs (docs/protocols.md "A hang-up
    // on a request that must not be repeated blindly").
    auto t = this->target();
    if (t && t.value() && std::abs(*t.value() - target.deg()) <= kSameTargetDeg) {
        note(name() + ": hung up during '" + request + "'; reopened, TGT? says " +
             number_text(*t.value(), 9) +
             " and the repeated MOV was refused while it runs: the move was accepted");
        return {};
    }
    return r;
}

void LineTurntable::note(const std::string& line) {
    if (log_) {
        log_->warn("{}", line);
    }
}

Result<std::optional<double>> LineTurntable::target() {
    if (!tgt_supported_) {
        return std::optional<double>{};
    }
    auto r = transact("TGT?", "TGT", Retry::safe);
    if (!r) {
        if (r.error().code == Errc::not_supported) {
            tgt_supported_ = false;
            note(name() + ": the controller has no TGT? (" + r.error().message +
                 "): a hang-up during MVR cannot be resolved and fails the move");
            return std::optional<double>{};
        }
        return r.error();
    }
    const auto w = words(r.value());  // TGT <target_deg>
    const auto deg = w.size() == 2 ? to_double(w[1]) : std::nullopt;
    if (!deg) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return malformed(r.value());
    }
    return std::optional<double>{*deg};
}

Result<void> LineTurntable::do_move_by(Angle delta, AngularRate rate) {
    const std::string request =
        "MVR " + number_text(delta.deg(), 9) + " " + number_text(rate.deg_s(), 6);
    // The target before, so that a hang-up before the reply can be told apart (issue 24.4).
    auto before = target();
    if (!before) {
        return before.error();
    }
    for (int attempt = 0;; ++attempt) {
        auto r = command(request, "MVR", Retry::unsafe);
        if (r || !hung_up_after_send_) {
            return r;
        }
        if (!before.value()) {
            return make_error(
                Errc::protocol,
                r.error().message + "; the controller has no TGT? to tell whether it moved");
        }
        auto after = target();
        if (!after) {
            return after.error();
        }
        if (after.value() && *after.value() != *before.value()) {
            note(name() + ": hung up during '" + request + "'; reopened, TGT? says " +
                 number_text(*after.value(), 9) + " (was " + number_text(*before.value(), 9) +
                 "): the move was accepted, not sent again");
            return {};
        }
        if (attempt >= 1) {
            return make_error(Errc::protocol, r.error().message +
                                                  "; the target is unchanged after a second "
                                                  "hang-up: the move was not accepted");
        }
        note(name() + ": hung up during '" + request + "'; reopened, TGT? is unchanged (" +
             number_text(*before.value(), 9) + "): the move was not accepted, sent again");
    }
}

Result<void> LineTurntable::do_spin(AngularRate rate) {
    return command("SPN " + number_text(rate.deg_s(), 6), "SPN", Retry::safe);
}

Result<void> LineTurntable::do_stop() {
    return command("STP", "STP", Retry::safe);
}

Result<void> LineTurntable::do_emergency_stop() {
    return command("EST", "EST", Retry::safe);
}

Result<void> LineTurntable::do_clear_fault() {
    return command("CLR", "CLR", Retry::safe);
}

Result<TablePosition> LineTurntable::do_position() {
    auto r = transact("POS?", "POS", Retry::safe);
    if (!r) {
        return r.error();
    }
    // POS <position_deg> <rate_deg_s> <status_hex> <time_s>
    const auto w = words(r.value());
    const auto deg = w.size() == 5 ? to_double(w[1]) : std::nullopt;
    const auto bits = w.size() == 5 ? to_integer<unsigned>(w[3], 16) : std::nullopt;
    if (!deg || !bits) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return malformed(r.value());
    }
    if ((*bits & 0x18U) != 0) {  // bit 3 fault, bit 4 e-stop
        return make_error(Errc::fault, name() + ": position: the table reports " +
                                           ((*bits & 0x10U) != 0 ? "an e-stop" : "a fault") +
                                           " (status " + std::string{w[3]} + ")");
    }
    return TablePosition{Angle::degrees(*deg), clock_.now(), std::nullopt};
}

Result<TableStatus> LineTurntable::do_status() {
    auto r = transact("STA?", "STA", Retry::safe);
    if (!r) {
        return r.error();
    }
    // STA <status_hex> <fault_code> <pointing>
    const auto w = words(r.value());
    const auto bits = w.size() == 4 ? to_integer<unsigned>(w[1], 16) : std::nullopt;
    const auto code = w.size() == 4 ? to_integer<int>(w[2]) : std::nullopt;
    if (!bits || !code) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return malformed(r.value());
    }
    // Bits as the register map: 0 ready, 1 moving, 2 in position, 3 fault, 4 e-stop, 5 remote,
    // 6 re-pointing.
    TableStatus s;
    s.ready = (*bits & 0x01U) != 0;
    s.moving = (*bits & 0x02U) != 0;
    s.in_position = (*bits & 0x04U) != 0;
    s.fault = (*bits & 0x08U) != 0;
    s.estop = (*bits & 0x10U) != 0;
    s.remote = (*bits & 0x20U) != 0;
    s.pointing_busy = (*bits & 0x40U) != 0;
    s.fault_code = *code;
    return s;
}

Result<Pointing> LineTurntable::do_pointing() {
    auto r = transact("STA?", "STA", Retry::safe);
    if (!r) {
        return r.error();
    }
    const auto w = words(r.value());
    const auto p = w.size() == 4 ? parse_pointing(w[3]) : std::nullopt;
    if (!p) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return malformed(r.value());
    }
    return *p;
}

Result<void> LineTurntable::set_pointing(Pointing pointing) {
    if (auto r = require_active("set_pointing"); !r) {
        return r;
    }
    return command("PNT " + std::string{to_string(pointing)}, "PNT", Retry::safe);
}

Result<TablePosition> LineTurntable::latched_position(std::uint32_t trigger) {
    if (auto r = require_active("latched_position", true); !r) {
        return r.error();
    }
    const auto deadline = clock_.now() + std::chrono::milliseconds(params_.link.timeout_ms);
    while (true) {
        auto r = transact("LAT?", "LAT", Retry::safe);
        if (r) {
            // LAT <id> <position_deg> <time_s>
            const auto w = words(r.value());
            const auto id = w.size() == 4 ? to_integer<std::uint32_t>(w[1]) : std::nullopt;
            const auto deg = w.size() == 4 ? to_double(w[2]) : std::nullopt;
            if (!id || !deg) {
                update_stats([](DeviceStats& s) { ++s.errors; });
                return malformed(r.value());
            }
            if (*id == trigger) {
                return TablePosition{Angle::degrees(*deg), clock_.now(), trigger};
            }
        } else if (r.error().code != Errc::invalid_state) {
            return r.error();  // ERR 1 is "no position latched yet": keep asking
        }
        if (clock_.now() >= deadline) {
            update_stats([](DeviceStats& s) { ++s.timeouts; });
            return make_error(Errc::timeout, name() + ": no position latched at trigger " +
                                                 std::to_string(trigger) + " within " +
                                                 std::to_string(params_.link.timeout_ms) + " ms");
        }
        clock_.sleep_for(std::chrono::milliseconds(params_.link.poll_interval_ms));
    }
}

Result<void> LineTurntable::request_latch(std::uint32_t id) {
    if (auto r = require_active("request_latch", true); !r) {
        return r;
    }
    if (latch_mode() != LatchMode::command) {
        return make_error(Errc::not_supported, name() + ": latch is " +
                                                   std::string{to_string(latch_mode())} +
                                                   ", not command: the host does not request it");
    }
    const std::string request = "TRG " + std::to_string(id);
    // The reply names its id: a late "OK TRG <older id>" (a TRG answered after a hang-up and
    // the retry with a new trigger) is discarded as a late answer, not taken for this one.
    const std::string keyword = "OK " + request;
    auto r = transact(request, keyword, Retry::unsafe);
    for (int attempt = 0; !r && hung_up_after_send_; ++attempt) {
        // The link hung up between the TRG and its reply: LAT? tells whether it latched
        // (docs/protocols.md "A hang-up on a request that must not be repeated blindly").
        auto lat = transact("LAT?", "LAT", Retry::safe);
        if (!lat && lat.error().code != Errc::invalid_state) {
            return lat.error();  // ERR 1: nothing latched yet, so not this TRG either
        }
        const auto w = lat ? words(lat.value()) : std::vector<std::string>{};
        const auto latched = w.size() == 4 ? to_integer<std::uint32_t>(w[1]) : std::nullopt;
        if (latched && *latched == id) {
            note(name() + ": hung up during '" + request + "'; reopened, LAT? shows latch " +
                 std::to_string(id) + ": the TRG was executed, not sent again");
            return {};
        }
        if (attempt >= 1) {
            return make_error(Errc::timeout, r.error().message + "; no latch " +
                                                 std::to_string(id) + " after a second hang-up");
        }
        note(name() + ": hung up during '" + request + "'; reopened, LAT? shows " +
             (latched ? "latch " + std::to_string(*latched) : std::string{"no latch"}) +
             ": the TRG was not executed, sent again");
        r = transact(request, keyword, Retry::unsafe);
    }
    if (!r) {
        return r.error();
    }
    const auto w = words(r.value());
    if (w.size() != 3 || w[1] != "TRG" || w[2] != std::to_string(id)) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return malformed(r.value());
    }
    return {};
}

}  // namespace gyrocal::drivers::serial
