#include "gyrocal/sim/line_turntable_server.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

namespace gyrocal::sim {

namespace {

std::vector<std::string> words(const std::string& s) {
    std::istringstream in(s);
    std::vector<std::string> out;
    for (std::string w; in >> w;) {
        out.push_back(w);
    }
    return out;
}

std::optional<double> number(const std::string& s) {
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || ptr != s.data() + s.size() || !std::isfinite(v)) {
        return std::nullopt;
    }
    return v;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, f, a, b, c, d);
    return buf;
}

// docs/protocols.md "Protocols": 1 invalid state, 2 fault, 3 not supported, 5 bad request (4,
// unknown command, is decided before the station is asked).
std::string result_text(const Result<void>& r, const std::string& ok) {
    if (r.ok()) {
        return "OK " + ok;
    }
    int code = 3;
    switch (r.error().code) {
        case Errc::invalid_state:
            code = 1;
            break;
        case Errc::fault:
            code = 2;
            break;
        case Errc::invalid_argument:
            code = 5;
            break;
        default:
            break;
    }
    return "ERR " + std::to_string(code) + " " + r.error().message;
}

// The number of arguments each request takes; absent: not a request of this table.
std::optional<std::size_t> arity(const std::string& cmd) {
    static const std::map<std::string, std::size_t, std::less<>> kArity = {
        {"IDN?", 0}, {"POS?", 0}, {"STA?", 0}, {"LAT?", 0}, {"TGT?", 0}, {"MOV", 2}, {"MVR", 2},
        {"SPN", 1},  {"STP", 0},  {"EST", 0},  {"CLR", 0},  {"ZER", 0},  {"PNT", 1}, {"TRG", 1}};
    const auto it = kArity.find(cmd);
    if (it == kArity.end()) {
        return std::nullopt;
    }
    return it->second;
}

}  // namespace

LineTurntableServer::LineTurntableServer(SimStation& station, LinkFaults& faults)
    : PtyServer(faults), station_(station) {}

LineTurntableServer::~LineTurntableServer() {
    stop();
}

std::string LineTurntableServer::answer(const std::string& request) {
    const auto w = words(request);
    if (w.empty()) {
        return "ERR 5 empty request";
    }
    const std::string& cmd = w[0];
    const auto n = arity(cmd);
    if (!n) {
        return "ERR 4 unknown command '" + cmd + "'";
    }
    if (w.size() != *n + 1) {
        return "ERR 5 " + cmd + " takes " + std::to_string(*n) +
               (*n == 1 ? " argument" : " arguments");
    }
    if (cmd == "IDN?") {
        return "IDN gyrocal-sim turntable";
    }
    if (cmd == "POS?") {
        const TableSnapshot s = station_.table();
        char buf[160];
        std::snprintf(buf, sizeof buf, "POS %.9f %.6f %04X %.6f", s.position_deg, s.rate_deg_s,
                      s.status.bits(), s.t);
        return buf;
    }
    if (cmd == "STA?") {
        const TableSnapshot s = station_.table();
        char buf[96];
        std::snprintf(buf, sizeof buf, "STA %04X %u %s", s.status.bits(), s.status.fault_code,
                      std::string{to_string(s.pointing)}.c_str());
        return buf;
    }
    if (cmd == "LAT?") {
        const auto latch = station_.table_latch();
        if (!latch) {
            return "ERR 1 no position latched yet";
        }
        return "LAT " + std::to_string(latch->trigger_id) +
               fmt(" %.9f %.6f", latch->position_deg, latch->t);
    }
    if (cmd == "TGT?") {
        // target_deg (docs/protocols.md: how a host tells whether an MVR cut off by a
        // hang-up was accepted).
        return fmt("TGT %.9f", station_.table().target_deg);
    }
    if (cmd == "MOV" || cmd == "MVR") {
        const auto a = number(w[1]);
        const auto r = number(w[2]);
        if (!a || !r) {
            return "ERR 5 expected two numbers";
        }
        return result_text(cmd == "MOV" ? station_.move_to(*a, *r) : station_.move_by(*a, *r), cmd);
    }
    if (cmd == "SPN") {
        const auto r = number(w[1]);
        if (!r) {
            return "ERR 5 expected a rate";
        }
        return result_text(station_.spin(*r), cmd);
    }
    if (cmd == "STP") {
        return result_text(station_.stop(), cmd);
    }
    if (cmd == "EST") {
        station_.emergency_stop();
        return "OK EST";
    }
    if (cmd == "CLR") {
        return result_text(station_.clear_fault(), cmd);
    }
    if (cmd == "ZER") {
        return result_text(station_.zero_table(), cmd);
    }
    if (cmd == "PNT") {
        const auto p = parse_pointing(w[1]);
        if (!p) {
            return "ERR 5 unknown pointing '" + w[1] + "'";
        }
        return result_text(station_.set_pointing(*p), cmd);
    }
    if (cmd == "TRG") {
        std::uint32_t id = 0;
        const auto [ptr, ec] = std::from_chars(w[1].data(), w[1].data() + w[1].size(), id);
        if (ec != std::errc{} || ptr != w[1].data() + w[1].size()) {
            return "ERR 5 expected a trigger id";
        }
        station_.latch_table(id);
        return "OK TRG " + w[1];
    }
    return "ERR 4 unknown command '" + cmd + "'";  // not reached: arity() knows every request
}

void LineTurntableServer::received(std::span<const std::uint8_t> bytes) {
    for (const std::string& line : framer_.push(bytes)) {
        const auto payload = protocol::parse_line(line);
        if (!payload) {
            // A bad checksum or a line that is no `<payload>*XX`: discarded unanswered, so a
            // reply always answers a request received whole (docs/protocols.md "Protocols").
            continue;
        }
        const std::string framed = protocol::frame_line(answer(payload.value()));
        const bool query = payload.value().find('?') != std::string::npos;
        if (!query && LinkFaults::take(faults().close_after_command)) {
            hang_up();  // executed, never answered
            continue;
        }
        if (!query && LinkFaults::take(faults().corrupt_command_replies)) {
            std::string damaged = framed;  // executed, its reply damaged on the wire
            corrupt(damaged);
            write_all({reinterpret_cast<const std::uint8_t*>(damaged.data()), damaged.size()});
            continue;
        }
        reply({reinterpret_cast<const std::uint8_t*>(framed.data()), framed.size()});
    }
}

void LineTurntableServer::corrupt(std::string& bytes) const {
    // Flip the checksum's last hex digit ("…*3A\r\n" → "…*3B\r\n").
    const auto star = bytes.rfind('*');
    if (star != std::string::npos && star + 2 < bytes.size()) {
        char& c = bytes[star + 2];
        c = c == '0' ? '1' : '0';
    }
}

}  // namespace gyrocal::sim
