#include "gyrocal/drivers/stream/stream_turntable.hpp"

#include <spdlog/logger.h>

#include <cmath>
#include <cstdio>

namespace gyrocal::drivers::stream {

namespace {

using SteadyClock = std::chrono::steady_clock;

// A target read back within this of the one sent is that one: controllers print their target
// with four decimals or more.
constexpr double kSameTargetDeg = 1e-4;

std::optional<double> number_of(const Values& v, std::string_view key) {
    const auto it = v.find(key);
    if (it == v.end()) {
        return std::nullopt;
    }
    if (const auto* d = std::get_if<double>(&it->second)) {
        return *d;
    }
    if (const auto* i = std::get_if<std::int64_t>(&it->second)) {
        return static_cast<double>(*i);
    }
    return std::nullopt;
}

std::optional<std::int64_t> integer_of(const Values& v, std::string_view key) {
    const auto it = v.find(key);
    if (it == v.end()) {
        return std::nullopt;
    }
    if (const auto* i = std::get_if<std::int64_t>(&it->second)) {
        return *i;
    }
    return std::nullopt;
}

std::string text_of(const Values& v, std::string_view key) {
    const auto it = v.find(key);
    return it == v.end() ? std::string{} : value_key(it->second);
}

bool same(const Value& a, const Value& b) {
    if (a.index() != b.index()) {
        return std::holds_alternative<double>(a) || std::holds_alternative<double>(b);
    }
    if (std::holds_alternative<double>(a)) {
        return true;  // a formatted real comes back rounded: not an echo to compare
    }
    return a == b;
}

std::string fields_text(const Values& v) {
    std::string out;
    for (const auto& [k, val] : v) {
        out += (out.empty() ? "" : " ") + k + "=" + value_key(val);
    }
    return out;
}

}  // namespace

StreamTurntable::StreamTurntable(std::string name, StreamParams params, ProtocolFile protocol,
                                 Clock& clock, std::shared_ptr<spdlog::logger> log)
    : Turntable(std::move(name)),
      params_(std::move(params)),
      protocol_(std::move(protocol)),
      clock_(clock),
      log_(std::move(log)) {
    set_limits(TableLimits{AngularRate::deg_per_s(params_.max_rate_deg_s), params_.accel_deg_s2});
    set_latch_mode(params_.latch);
    if (!params_.tcp_host.empty()) {
        link_ = make_tcp_link(params_.tcp_host, params_.tcp_port);
    } else {
        link_ = make_serial_link(params_.device, params_.baud);
    }
}

StreamTurntable::~StreamTurntable() {
    link_->close();
}

void StreamTurntable::note(const std::string& line) {
    if (log_) {
        log_->warn("{}", line);
    }
}

Error StreamTurntable::failed(Error error) {
    update_stats([](DeviceStats& s) { ++s.errors; });
    if (error.code == Errc::io) {
        link_->close();
        return fail(std::move(error));
    }
    return error;
}

int StreamTurntable::timeout_of(const Step& step) const {
    if (step.timeout_ms > 0) {
        return step.timeout_ms;
    }
    return params_.timeout_ms.value_or(protocol_.timeout_ms);
}

Result<void> StreamTurntable::reconnect(const std::string& cause) {
    if (auto r = link_->reopen(std::chrono::milliseconds(params_.reconnect_ms), cause); !r) {
        return failed(make_error(Errc::io, name() + ": " + r.error().message));
    }
    update_stats([](DeviceStats& s) { ++s.reconnects; });
    partial_.clear();
    if (identity_.empty() || verifying_identity_) {
        return {};  // connecting (identify follows), or a hang-up during this very check
    }
    // Whatever answers at the path is asked who it is before a state read back is trusted, as
    // the native line driver does (docs/protocols.md "A hang-up on a request that must not be
    // repeated blindly"): a target or latch read from another controller is not this one's.
    verifying_identity_ = true;
    auto idn = run("identify", {});
    verifying_identity_ = false;
    if (!idn) {
        return failed(make_error(Errc::io, name() + ": " + link_->endpoint() +
                                               " reopened after it " + cause +
                                               ", but identify failed: " + idn.error().message));
    }
    if (const std::string now = fields_text(idn.value()); now != identity_) {
        return failed(make_error(
            Errc::io, name() + ": " + link_->endpoint() + " reopened after it " + cause +
                          ", but another device answers: " + now + ", not " + identity_));
    }
    return {};
}

std::vector<std::string> StreamTurntable::split_lines(const std::vector<std::uint8_t>& bytes) {
    std::vector<std::string> lines;
    const std::string& term = protocol_.in_terminator;
    partial_.append(bytes.begin(), bytes.end());
    std::size_t start = 0;
    while (true) {
        const auto end = partial_.find(term, start);
        if (end == std::string::npos) {
            break;
        }
        std::string line = partial_.substr(start, end - start);
        start = end + term.size();
        // A LF terminator also ends a CR LF line (gyrocal-protocol(5) "TERMINATORS").
        if (term == "\n" && !line.empty() && line.back() == '\r') {
            line.pop_back();
        }
        if (line.empty()) {
            continue;
        }
        if (line.size() > kMaxLineBytes) {
            update_stats([](DeviceStats& s) { ++s.garbage; });
            continue;
        }
        lines.push_back(std::move(line));
    }
    partial_.erase(0, start);
    if (partial_.size() > kMaxLineBytes) {
        partial_.clear();  // an endless line: dropped, counted once its terminator comes
        update_stats([](DeviceStats& s) { ++s.garbage; });
    }
    return lines;
}

Error StreamTurntable::coded_error(const Value& code, const std::string& text,
                                   const std::string& request, const std::string& reply) {
    const std::string key = value_key(code);
    const auto it = protocol_.errors.find(key);
    const Errc errc = it != protocol_.errors.end() ? it->second.errc : protocol_.default_errc;
    const std::string meaning = it != protocol_.errors.end() ? it->second.text : std::string{};
    // The controller's own answer first, when it gave one: what an operator looks up.
    if (!reply.empty()) {
        return make_error(errc,
                          name() + ": controller refused '" + request + "': " + reply +
                              (meaning.empty() || meaning == text ? "" : " (" + meaning + ")"));
    }
    const std::string words = text.empty() ? meaning : text;
    return make_error(errc, name() + ": controller refused '" + request + "': error " + key +
                                (words.empty() ? "" : " (" + words + ")"));
}

Result<Values> StreamTurntable::exchange(std::string_view operation, const Step& step,
                                         const Values& args) {
    auto formatted = format_command(step.send, args);
    if (!formatted) {
        return make_error(Errc::invalid_argument, name() + ": " + formatted.error().message);
    }
    const std::string request = formatted.value();
    if (!link_->is_open()) {
        if (auto r = reconnect("was closed"); !r) {
            return r.error();
        }
    }
    update_stats([](DeviceStats& s) { ++s.requests; });
    hung_up_after_send_ = false;
    const std::string framed = append_checksum(protocol_.checksum, request) +
                               step.out_terminator.value_or(protocol_.out_terminator);
    const int timeout_ms = timeout_of(step);
    const int retries = params_.retries.value_or(protocol_.retries);
    Exchange trace{std::string{operation}, framed, {}, std::nullopt, "ok"};
    auto traced = [&](Result<Values> r) {
        if (tracer_) {
            if (r) {
                trace.fields = r.value();
            } else {
                trace.outcome = r.error().describe();
            }
            tracer_(trace);
        }
        return r;
    };
    Error last{Errc::timeout, {}};
    for (int attempt = 0; attempt <= retries; ++attempt) {
        if (attempt > 0) {
            update_stats([](DeviceStats& s) { ++s.retries; });
        }
        link_->discard_input();  // what is left of an earlier exchange is not this reply
        if (!partial_.empty()) {
            update_stats([](DeviceStats& s) { ++s.garbage; });
            partial_.clear();
        }
        auto sent = SteadyClock::now();
        if (auto w = link_->write(framed); !w) {
            // Nothing was sent: reopen and send it again, whatever the request (issue 16.4).
            if (auto r = reconnect("hung up (" + w.error().message + ")"); !r) {
                return traced(r.error());
            }
            if (auto again = link_->write(framed); !again) {
                return traced(failed(again.error()));
            }
            // The reply is awaited from this send: the reopen may have taken seconds, and a
            // deadline counted from the failed write would have passed, the reply discarded
            // and the request sent a second time (a MOV refused as the first one runs).
            sent = SteadyClock::now();
        }
        if (!step.reply) {
            return traced(Values{});  // the controller answers nothing (PI GCS, SMC100 moves)
        }
        const auto deadline = sent + std::chrono::milliseconds(timeout_ms);
        std::vector<std::string> unmatched;
        bool damaged = false;
        while (!damaged) {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                deadline - SteadyClock::now());
            if (left.count() <= 0) {
                break;
            }
            auto bytes = link_->read_some(left);
            if (!bytes) {
                const std::string cause = "hung up (" + bytes.error().message + ")";
                if (auto r = reconnect(cause); !r) {
                    return traced(r.error());
                }
                last = make_error(Errc::protocol, name() + ": " + link_->endpoint() + " " + cause +
                                                      " during '" + request + "'; reopened");
                hung_up_after_send_ = true;
                damaged = true;
                break;
            }
            for (const std::string& line : split_lines(bytes.value())) {
                trace.received.push_back(line + protocol_.in_terminator);
                std::string payload;
                const auto check = check_checksum(protocol_.checksum, line, payload);
                if (check == ChecksumCheck::bad) {
                    update_stats([](DeviceStats& s) { ++s.bad_checksums; });
                    damaged = true;  // this was the reply, broken on the wire
                    last = make_error(Errc::protocol, name() + ": reply to '" + request +
                                                          "' damaged: bad checksum in '" +
                                                          visible(line) + "'");
                    continue;
                }
                if (check == ChecksumCheck::unshaped) {
                    update_stats([](DeviceStats& s) { ++s.garbage; });
                    unmatched.push_back(line);
                    continue;
                }
                if (protocol_.error_reply) {
                    if (auto e = match_reply(*protocol_.error_reply, payload)) {
                        update_stats([](DeviceStats& s) { ++s.errors; });
                        const auto code = e->find("error");
                        return traced(
                            coded_error(code != e->end() ? code->second : Value{std::string{"?"}},
                                        text_of(*e, "text"), request, payload));
                    }
                }
                auto v = match_reply(*step.reply, payload);
                bool echo_ok = v.has_value();
                if (v) {
                    for (const auto& [k, val] : *v) {
                        const auto a = args.find(k);
                        if (a != args.end() && !same(a->second, val)) {
                            echo_ok = false;  // a late answer to an older request
                        }
                    }
                }
                if (!echo_ok) {
                    update_stats([](DeviceStats& s) { ++s.garbage; });
                    unmatched.push_back(line);
                    continue;
                }
                const double ms =
                    std::chrono::duration<double, std::milli>(SteadyClock::now() - sent).count();
                update_stats([&](DeviceStats& s) { s.record_latency(ms); });
                return traced(std::move(*v));
            }
        }
        if (!damaged) {
            update_stats([](DeviceStats& s) { ++s.timeouts; });
            std::string seen;
            for (const auto& u : unmatched) {
                seen += (seen.empty() ? "" : "', '") + visible(u);
            }
            last = make_error(Errc::timeout, name() + ": no reply to '" + request + "' matching '" +
                                                 step.reply->source + "' within " +
                                                 std::to_string(timeout_ms) + " ms" +
                                                 (seen.empty() ? "" : "; received '" + seen + "'"));
        }
        if (!step.repeatable) {
            last.message += " (not retried: the controller may have acted on it)";
            break;
        }
    }
    if (retries > 0 && step.repeatable) {
        last.message += " (after " + std::to_string(retries + 1) + " attempts)";
    }
    return traced(failed(std::move(last)));
}

Result<void> StreamTurntable::check_error(std::string_view operation, const std::string& request) {
    if (!protocol_.error_query) {
        return {};
    }
    auto r = exchange(std::string{operation} + ".error_query", *protocol_.error_query, {});
    if (!r) {
        return r.error();
    }
    const auto it = r.value().find("error");
    if (it == r.value().end() || value_key(it->second) == value_key(protocol_.no_error)) {
        return {};
    }
    update_stats([](DeviceStats& s) { ++s.errors; });
    return coded_error(it->second, text_of(r.value(), "text"), request, {});
}

Result<Values> StreamTurntable::steps(std::string_view operation, const std::vector<Step>& list,
                                      const Values& args) {
    Values merged;
    for (const Step& step : list) {
        auto r = exchange(operation, step, args);
        if (!r) {
            return r.error();
        }
        if (step.check_error) {
            auto request = format_command(step.send, args);
            if (auto e = check_error(operation, request ? request.value() : step.send.source); !e) {
                return e.error();
            }
        }
        for (auto& [k, v] : r.value()) {
            merged[k] = std::move(v);
        }
        if (step.delay_ms > 0) {
            clock_.sleep_for(std::chrono::milliseconds(step.delay_ms));
        }
        if (step.until || step.until_at_rest) {
            if (auto w = wait_for_flag(operation, step); !w) {
                return w.error();
            }
        }
    }
    return merged;
}

Result<void> StreamTurntable::wait_for_flag(std::string_view operation, const Step& step) {
    const auto deadline = clock_.now() + std::chrono::milliseconds(timeout_of(step));
    while (true) {
        auto s = do_status();
        if (!s) {
            return s.error();
        }
        const TableStatus& t = s.value();
        const bool set = [&] {
            if (step.until_at_rest) {
                return !t.moving && !t.pointing_busy;
            }
            switch (*step.until) {
                case Flag::ready:
                    return t.ready;
                case Flag::moving:
                    return t.moving;
                case Flag::in_position:
                    return t.in_position;
                case Flag::fault:
                    return t.fault;
                case Flag::estop:
                    return t.estop;
                case Flag::remote:
                    return t.remote;
                case Flag::pointing_busy:
                    return t.pointing_busy;
            }
            return false;
        }();
        if (set) {
            return {};
        }
        if (clock_.now() >= deadline) {
            return make_error(Errc::timeout, name() + ": " + std::string{operation} + ": '" +
                                                 step.send.source +
                                                 "' did not bring the table to " +
                                                 "the state it waits for within " +
                                                 std::to_string(timeout_of(step)) + " ms");
        }
        clock_.sleep_for(std::chrono::milliseconds(params_.poll_interval_ms));
    }
}

Result<Values> StreamTurntable::run(std::string_view operation, const Values& args) {
    const Operation* op = protocol_.find(operation);
    if (op == nullptr) {
        return make_error(Errc::not_supported, name() + ": the protocol file " + protocol_.file +
                                                   " has no operation '" + std::string{operation} +
                                                   "'");
    }
    return steps(operation, op->steps, args);
}

Result<void> StreamTurntable::simple(std::string_view operation, const Values& args) {
    auto r = run(operation, args);
    if (!r) {
        return r.error();
    }
    return {};
}

Result<std::vector<std::string>> StreamTurntable::raw(const std::string& line,
                                                      std::chrono::milliseconds wait) {
    if (!link_->is_open()) {
        if (auto r = link_->open(); !r) {
            return r.error();
        }
    }
    link_->discard_input();
    partial_.clear();
    if (auto w = link_->write(append_checksum(protocol_.checksum, line) + protocol_.out_terminator);
        !w) {
        return w.error();
    }
    std::vector<std::string> lines;
    const auto deadline = SteadyClock::now() + wait;
    while (true) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - SteadyClock::now());
        if (left.count() <= 0) {
            break;
        }
        auto bytes = link_->read_some(left);
        if (!bytes) {
            return bytes.error();
        }
        for (auto& l : split_lines(bytes.value())) {
            lines.push_back(std::move(l));
        }
    }
    return lines;
}

Result<void> StreamTurntable::do_connect() {
    if (link_->is_open()) {
        link_->close();
        update_stats([](DeviceStats& s) { ++s.reconnects; });
    }
    partial_.clear();
    if (auto r = link_->open(); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return r;
    }
    identity_.clear();
    auto idn = run("identify", {});
    if (!idn) {
        link_->close();
        return idn.error();
    }
    identity_ = fields_text(idn.value());
    return {};
}

void StreamTurntable::do_disconnect() {
    link_->close();
}

Result<void> StreamTurntable::do_activate() {
    // The init sequence (servo on, a reference move): what the table needs to be energised.
    if (auto r = steps("init", protocol_.init, {}); !r) {
        return r.error();
    }
    return {};
}

Result<void> StreamTurntable::do_zero() {
    if (protocol_.find("zero") != nullptr) {
        return simple("zero", {});
    }
    // No zero command (PI GCS, SMC100): the table's zero is kept here, as an offset from the
    // controller's own (gyrocal-protocol(5) "OPERATIONS"): positions read and targets sent
    // are shifted by it.
    auto p = raw_position();
    if (!p) {
        return p.error();
    }
    offset_deg_ = p.value();
    return {};
}

Result<void> StreamTurntable::do_move_to(Angle target, AngularRate rate) {
    const double sent = target.deg() + offset_deg_;
    auto r = simple("move_to", {{"target", sent}, {"rate", rate.deg_s()}});
    if (r || !hung_up_after_send_ || r.error().code != Errc::invalid_state ||
        protocol_.find("target") == nullptr || !target_supported_) {
        return r;
    }
    // A hang-up after the move went out, and the move sent again refused as the controller
    // moves (the line protocol's ERR 1): the first was executed if the controller's target is
    // this one. An absolute move is safe to repeat at rest, not while it runs.
    auto t = run("target", {});
    const auto now = t ? number_of(t.value(), "target") : std::nullopt;
    if (now && std::abs(*now - sent) <= kSameTargetDeg) {
        note(name() + ": hung up during move_to " + std::to_string(target.deg()) +
             "; reopened, the target is " + std::to_string(*now - offset_deg_) +
             " and the repeated move was refused while it runs: the move was accepted");
        return {};
    }
    return r;
}

Result<void> StreamTurntable::do_move_by(Angle delta, AngularRate rate) {
    const Operation* op = protocol_.find("move_by");
    if (op == nullptr) {
        return make_error(Errc::not_supported, name() + ": the protocol file has no move_by");
    }
    const Values args{{"delta", delta.deg()}, {"rate", rate.deg_s()}};
    bool blind = false;
    for (const Step& s : op->steps) {
        blind = blind || !s.repeatable;
    }
    const bool can_resolve = blind && protocol_.find("target") != nullptr && target_supported_;
    std::optional<double> before;
    if (can_resolve) {
        // The target before, so that a hang-up before the reply can be told apart (issue 24.4).
        auto t = run("target", {});
        if (!t) {
            if (t.error().code != Errc::not_supported) {
                return t.error();
            }
            target_supported_ = false;
            note(name() + ": the controller has no target query (" + t.error().message +
                 "): a hang-up during a move_by cannot be resolved and fails the move");
        } else {
            before = number_of(t.value(), "target");
        }
    }
    const std::string what = "move_by " + std::to_string(delta.deg());
    for (int attempt = 0;; ++attempt) {
        auto r = run("move_by", args);
        if (r || !hung_up_after_send_) {
            return r ? Result<void>{} : Result<void>{r.error()};
        }
        if (!before) {
            return make_error(Errc::protocol,
                              r.error().message +
                                  "; the controller has no target query to tell whether it moved");
        }
        auto after = run("target", {});
        if (!after) {
            return after.error();
        }
        const auto now = number_of(after.value(), "target");
        if (now && *now != *before) {
            note(name() + ": hung up during " + what + "; reopened, the target is " +
                 std::to_string(*now) + " (was " + std::to_string(*before) +
                 "): the move was accepted, not sent again");
            return {};
        }
        if (attempt >= 1) {
            return make_error(Errc::protocol, r.error().message +
                                                  "; the target is unchanged after a second "
                                                  "hang-up: the move was not accepted");
        }
        note(name() + ": hung up during " + what + "; reopened, the target is unchanged (" +
             std::to_string(*before) + "): the move was not accepted, sent again");
    }
}

Result<void> StreamTurntable::do_spin(AngularRate rate) {
    return simple("spin", {{"rate", rate.deg_s()}});
}

Result<void> StreamTurntable::do_stop() {
    return simple("stop", {});
}

Result<void> StreamTurntable::do_emergency_stop() {
    // A controller without an e-stop command stops as fast as it can (its stop).
    return simple(protocol_.find("emergency_stop") != nullptr ? "emergency_stop" : "stop", {});
}

Result<void> StreamTurntable::do_clear_fault() {
    return simple("clear_fault", {});
}

std::optional<Error> StreamTurntable::fault_in(const Values& v, std::string_view operation) {
    if (const auto it = v.find("error"); it != v.end()) {
        if (value_key(it->second) != value_key(protocol_.no_error)) {
            const std::string key = value_key(it->second);
            const auto known = protocol_.errors.find(key);
            std::string words = text_of(v, "text");
            if (words.empty() && known != protocol_.errors.end()) {
                words = known->second.text;
            }
            return make_error(Errc::fault, name() + ": " + std::string{operation} +
                                               ": the controller reports error " + key +
                                               (words.empty() ? "" : " (" + words + ")"));
        }
    }
    if (const auto f = integer_of(v, "faults"); f && *f != 0) {
        std::string words;
        for (const auto& [bit, text] : protocol_.fault_bits) {
            if ((static_cast<std::uint64_t>(*f) & bit) != 0) {
                words += (words.empty() ? "" : ", ") + text;
            }
        }
        char hex[32];
        std::snprintf(hex, sizeof hex, "%llX", static_cast<unsigned long long>(*f));
        return make_error(Errc::fault,
                          name() + ": " + std::string{operation} + ": the controller reports " +
                              (words.empty() ? "a fault" : words) + " (faults " + hex + ")");
    }
    if (const auto it = v.find("state"); it != v.end()) {
        const auto s = protocol_.states.find(value_key(it->second));
        if (s != protocol_.states.end()) {
            for (Flag f : s->second.flags) {
                if (f == Flag::fault) {
                    const std::string& text = s->second.text;
                    return make_error(Errc::fault, name() + ": " + std::string{operation} +
                                                       ": the controller is in state " +
                                                       value_key(it->second) +
                                                       (text.empty() ? "" : " (" + text + ")"));
                }
            }
        }
    }
    return std::nullopt;
}

Result<TablePosition> StreamTurntable::do_position() {
    auto p = raw_position();
    if (!p) {
        return p.error();
    }
    return TablePosition{Angle::degrees(p.value() - offset_deg_), clock_.now(), std::nullopt};
}

Result<double> StreamTurntable::raw_position() {
    auto r = run("position", {});
    if (!r) {
        return r.error();
    }
    const auto deg = number_of(r.value(), "position");
    if (!deg) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return make_error(Errc::protocol, name() + ": the position reply has no position field (" +
                                              fields_text(r.value()) + ")");
    }
    if (auto e = fault_in(r.value(), "position")) {
        return *e;
    }
    if (const auto bits = integer_of(r.value(), "status")) {
        const auto word = static_cast<std::uint64_t>(*bits);
        const auto mask = [&](Flag f) {
            const auto it = protocol_.status_bits.find(f);
            return it == protocol_.status_bits.end() ? std::uint64_t{0} : it->second;
        };
        // A position read from a faulted table is no reading (issue 16.3).
        if ((word & (mask(Flag::fault) | mask(Flag::estop))) != 0) {
            return make_error(Errc::fault,
                              name() + ": position: the table reports " +
                                  ((word & mask(Flag::estop)) != 0 ? "an e-stop" : "a fault") +
                                  " (status " + text_of(r.value(), "status") + ")");
        }
    }
    return *deg;
}

Result<TableStatus> StreamTurntable::do_status() {
    auto r = run("status", {});
    if (!r) {
        return r.error();
    }
    const Values& v = r.value();
    if (auto e = fault_in(v, "status")) {
        return *e;
    }
    TableStatus s;
    const auto set = [&s](Flag f) {
        switch (f) {
            case Flag::ready:
                s.ready = true;
                break;
            case Flag::moving:
                s.moving = true;
                break;
            case Flag::in_position:
                s.in_position = true;
                break;
            case Flag::fault:
                s.fault = true;
                break;
            case Flag::estop:
                s.estop = true;
                break;
            case Flag::remote:
                s.remote = true;
                break;
            case Flag::pointing_busy:
                s.pointing_busy = true;
                break;
        }
    };
    if (const auto bits = integer_of(v, "status")) {
        for (const auto& [flag, mask] : protocol_.status_bits) {
            if ((static_cast<std::uint64_t>(*bits) & mask) != 0) {
                set(flag);
            }
        }
    }
    if (const auto it = v.find("state"); it != v.end()) {
        const auto st = protocol_.states.find(value_key(it->second));
        if (st == protocol_.states.end()) {
            update_stats([](DeviceStats& x) { ++x.errors; });
            return make_error(Errc::protocol, name() + ": status: state '" + value_key(it->second) +
                                                  "' is not in the protocol file's states");
        }
        for (Flag f : st->second.flags) {
            set(f);
        }
    }
    // A field named after a flag (ONT?'s on-target, #5's moving mask) sets it when non-zero.
    for (const auto& [word, flag] : std::initializer_list<std::pair<const char*, Flag>>{
             {"ready", Flag::ready},
             {"moving", Flag::moving},
             {"in_position", Flag::in_position},
             {"fault", Flag::fault},
             {"estop", Flag::estop},
             {"remote", Flag::remote},
             {"pointing_busy", Flag::pointing_busy}}) {
        if (const auto f = integer_of(v, word); f && *f != 0) {
            set(flag);
        }
    }
    if (const auto code = integer_of(v, "fault_code")) {
        s.fault_code = static_cast<int>(*code);
    }
    return s;
}

Result<Pointing> StreamTurntable::do_pointing() {
    auto r = run("pointing", {});
    if (!r) {
        return r.error();
    }
    const auto p = parse_pointing(text_of(r.value(), "pointing"));
    if (!p) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return make_error(
            Errc::protocol,
            name() + ": pointing: '" + text_of(r.value(), "pointing") + "' is not a pointing");
    }
    return *p;
}

Result<void> StreamTurntable::set_pointing(Pointing pointing) {
    if (auto r = require_active("set_pointing"); !r) {
        return r;
    }
    return simple("set_pointing", {{"pointing", std::string{to_string(pointing)}}});
}

Result<TablePosition> StreamTurntable::latched_position(std::uint32_t trigger) {
    if (auto r = require_active("latched_position", true); !r) {
        return r.error();
    }
    const Operation* op = protocol_.find("latched");
    if (op == nullptr || op->steps.empty()) {
        return make_error(Errc::not_supported, name() + ": the protocol file has no latched");
    }
    const int timeout_ms = timeout_of(op->steps.front());
    const auto deadline = clock_.now() + std::chrono::milliseconds(timeout_ms);
    while (true) {
        auto r = run("latched", {});
        if (r) {
            const auto id = integer_of(r.value(), "trigger");
            const auto deg = number_of(r.value(), "position");
            if (!id || !deg) {
                update_stats([](DeviceStats& s) { ++s.errors; });
                return make_error(Errc::protocol, name() +
                                                      ": the latched reply needs trigger "
                                                      "and position fields");
            }
            if (*id == static_cast<std::int64_t>(trigger)) {
                return TablePosition{Angle::degrees(*deg - offset_deg_), clock_.now(), trigger};
            }
        } else if (r.error().code != Errc::invalid_state) {
            return r.error();  // invalid_state is "no position latched yet": keep asking
        }
        if (clock_.now() >= deadline) {
            update_stats([](DeviceStats& s) { ++s.timeouts; });
            return make_error(Errc::timeout, name() + ": no position latched at trigger " +
                                                 std::to_string(trigger) + " within " +
                                                 std::to_string(timeout_ms) + " ms");
        }
        clock_.sleep_for(std::chrono::milliseconds(params_.poll_interval_ms));
    }
}

Result<void> StreamTurntable::request_latch(std::uint32_t id) {
    if (auto r = require_active("request_latch", true); !r) {
        return r;
    }
    if (latch_mode() != LatchMode::command) {
        return make_error(Errc::not_supported, name() + ": latch is " +
                                                   std::string{to_string(latch_mode())} +
                                                   ", not command: the host does not request it");
    }
    const Values args{{"trigger", std::int64_t{id}}};
    auto r = run("latch", args);
    for (int attempt = 0; !r && hung_up_after_send_; ++attempt) {
        // The link hung up between the latch and its reply: the latched query tells whether
        // it latched (docs/protocols.md "A hang-up on a request that must not be repeated
        // blindly").
        auto lat = run("latched", {});
        if (!lat && lat.error().code != Errc::invalid_state) {
            return lat.error();
        }
        const auto latched = lat ? integer_of(lat.value(), "trigger") : std::nullopt;
        if (latched && *latched == static_cast<std::int64_t>(id)) {
            note(name() + ": hung up during latch " + std::to_string(id) +
                 "; reopened, the controller shows it: executed, not sent again");
            return {};
        }
        if (attempt >= 1) {
            return make_error(Errc::timeout, r.error().message + "; no latch " +
                                                 std::to_string(id) + " after a second hang-up");
        }
        note(name() + ": hung up during latch " + std::to_string(id) + "; reopened, it shows " +
             (latched ? "latch " + std::to_string(*latched) : std::string{"no latch"}) +
             ": not executed, sent again");
        r = run("latch", args);
    }
    if (!r) {
        return r.error();
    }
    return {};
}

}  // namespace gyrocal::drivers::stream
