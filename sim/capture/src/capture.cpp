#include "gyrocal/sim/capture.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <system_error>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/hex.hpp"
#include "gyrocal/sim/links.hpp"

namespace gyrocal::sim {

namespace {

constexpr std::string_view kFirstLinePrefix = "# gyrocal capture ";
constexpr std::array<std::string_view, 9> kHeaderKeys = {"device",        "protocol", "link",
                                                         "endpoint",      "date",     "config",
                                                         "config_sha256", "gyrocal",  "clock"};

bool is_digit(char c) {
    return c >= '0' && c <= '9';
}

bool all_of(std::string_view s, bool (*pred)(char)) {
    return std::all_of(s.begin(), s.end(), pred);
}

std::optional<long long> whole_number(std::string_view s, long long max) {
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc{} || ptr != s.data() + s.size() || v < 0 || v > max) {
        return std::nullopt;
    }
    return v;
}

// "12", "12.5", "0.001210": seconds, at most 9 digits before the point (31 years: the
// nanoseconds fit an int64_t) and 9 after.
std::optional<std::int64_t> seconds_ns(std::string_view s) {
    const auto dot = s.find('.');
    const std::string_view whole = s.substr(0, dot);
    const std::string_view frac = dot == std::string_view::npos ? "" : s.substr(dot + 1);
    if (whole.empty() || whole.size() > 9 || !all_of(whole, is_digit) ||
        (dot != std::string_view::npos && (frac.empty() || frac.size() > 9)) ||
        !all_of(frac, is_digit)) {
        return std::nullopt;
    }
    std::int64_t ns = 0;
    for (const char c : whole) {
        ns = ns * 10 + (c - '0');
    }
    for (std::size_t i = 0; i < 9; ++i) {
        ns = ns * 10 + (i < frac.size() ? frac[i] - '0' : 0);
    }
    return ns;
}

bool valid_date(std::string_view d) {
    // YYYY-MM-DDTHH:MM:SSZ
    constexpr std::string_view shape = "dddd-dd-ddTdd:dd:ddZ";
    if (d.size() != shape.size()) {
        return false;
    }
    for (std::size_t i = 0; i < d.size(); ++i) {
        if (shape[i] == 'd' ? !is_digit(d[i]) : d[i] != shape[i]) {
            return false;
        }
    }
    return true;
}

bool valid_clock(std::string_view c) {
    if (c == "real" || c == "virtual") {
        return true;
    }
    if (!c.starts_with("scaled ")) {
        return false;
    }
    const std::string_view n = c.substr(7);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(n.data(), n.data() + n.size(), v);
    return !n.empty() && ec == std::errc{} && ptr == n.data() + n.size() && v > 0.0 && v < 1e9;
}

bool single_connection(std::string_view endpoint) {
    return endpoint == "pty" || endpoint == "socketpair";
}

class Parser {
  public:
    Parser(std::string_view text, const std::string& file) : text_(text) { capture_.file = file; }

    Capture run() {
        if (text_.size() > kMaxCaptureFileBytes) {
            error(0, 0, "",
                  "longer than the limit of " + std::to_string(kMaxCaptureFileBytes) + " bytes (" +
                      std::to_string(kMaxCaptureFileBytes >> 20) + " MiB)");
            throw InputError(sink_.diagnostics());
        }
        bool in_header = true;
        int number = 0;
        for (std::size_t at = 0; at < text_.size() && !full();) {
            const std::size_t end = std::min(text_.find('\n', at), text_.size());
            const std::string_view line = text_.substr(at, end - at);
            at = end + 1;
            ++number;
            if (!clean(line, number)) {
                if (number == 1) {
                    break;  // not even the first line: nothing else can be trusted
                }
                continue;
            }
            if (number == 1) {
                if (!first_line(line)) {
                    break;
                }
                continue;
            }
            if (in_header) {
                if (line == "#") {
                    in_header = false;
                    end_header(number);
                    continue;
                }
                if (line.starts_with("# ")) {
                    header_line(line, number);
                    continue;
                }
                error(number, 1, "", "the header ends with a line '#' alone, before any record");
                in_header = false;
                end_header(number);
            }
            if (line.empty() || line.front() == '#') {
                continue;
            }
            record_line(line, number);
        }
        if (number == 0) {
            error(1, 1, "", "empty: a capture starts with '# gyrocal capture 1'");
        } else if (in_header && sink_.empty()) {
            error(number, 1, "", "the header never ends (a line '#' alone closes it)");
        }
        if (!sink_.empty()) {
            throw InputError(sink_.diagnostics());
        }
        return std::move(capture_);
    }

  private:
    bool full() const { return sink_.size() >= kMaxCaptureDiagnostics; }

    void error(int line, int column, std::string field, std::string message) {
        if (!full()) {
            sink_.add({capture_.file, line, column}, std::move(field), std::move(message));
        }
    }

    // Length and bytes: printable ASCII only, so a line reads the same in any terminal.
    bool clean(std::string_view line, int number) {
        if (line.size() > kMaxCaptureLineBytes) {
            error(number, static_cast<int>(kMaxCaptureLineBytes) + 1, "",
                  "line longer than the limit of " + std::to_string(kMaxCaptureLineBytes) +
                      " characters");
            return false;
        }
        for (std::size_t i = 0; i < line.size(); ++i) {
            const auto b = static_cast<unsigned char>(line[i]);
            if (b < 0x20 || b > 0x7E) {
                error(number, static_cast<int>(i) + 1, "",
                      "a control or non-ASCII byte (0x" + hex_byte(b) +
                          "): a capture is printable ASCII, lines end with \\n");
                return false;
            }
        }
        return true;
    }

    bool first_line(std::string_view line) {
        if (!line.starts_with(kFirstLinePrefix)) {
            error(1, 1, "", "not a gyrocal capture: the first line is '# gyrocal capture 1'");
            return false;
        }
        const std::string_view version = line.substr(kFirstLinePrefix.size());
        if (version != std::to_string(kCaptureFormatVersion)) {
            error(1, static_cast<int>(kFirstLinePrefix.size()) + 1, "",
                  "format version '" + std::string{version} + "'; this program reads " +
                      std::to_string(kCaptureFormatVersion));
            return false;
        }
        return true;
    }

    void header_line(std::string_view line, int number) {
        const std::size_t colon = line.find(": ", 2);
        const std::string_view key =
            line.substr(2, colon == std::string_view::npos ? std::string_view::npos : colon - 2);
        if (colon == std::string_view::npos || colon + 2 >= line.size()) {
            error(number, 3, std::string{key},
                  "expected '# key: value' (the header ends with a line '#' alone)");
            return;
        }
        if (std::find(kHeaderKeys.begin(), kHeaderKeys.end(), key) == kHeaderKeys.end()) {
            error(number, 3, std::string{key}, "unknown header key");
            return;
        }
        const std::string k{key};
        if (!seen_.emplace(k, number).second) {
            error(number, 3, k, "given twice (first at line " + std::to_string(seen_[k]) + ")");
            return;
        }
        value_column_[k] = static_cast<int>(colon) + 3;
        header_value(k) = std::string{line.substr(colon + 2)};
    }

    std::string& header_value(const std::string& key) {
        CaptureHeader& h = capture_.header;
        std::string* fields[] = {&h.device, &h.protocol,      &h.link,    &h.endpoint, &h.date,
                                 &h.config, &h.config_sha256, &h.gyrocal, &h.clock};
        const auto i = static_cast<std::size_t>(
            std::find(kHeaderKeys.begin(), kHeaderKeys.end(), key) - kHeaderKeys.begin());
        return *fields[i];
    }

    void end_header(int number) {
        for (const std::string_view key : kHeaderKeys) {
            if (!seen_.contains(std::string{key})) {
                error(number, 1, std::string{key}, "missing from the header");
            }
        }
        const CaptureHeader& h = capture_.header;
        const auto bad = [&](const char* key, const std::string& message) {
            if (seen_.contains(key)) {
                error(seen_[key], value_column_[key], key, message);
            }
        };
        const LinkInfo* row = find_link(h.link);
        if (row == nullptr) {
            bad("link", "'" + h.link + "' is not a link (" + link_names() + ")");
        } else {
            if (h.device != row->device) {
                bad("device",
                    "'" + h.device + "': link " + h.link + " is the " + std::string{row->device});
            }
            if (h.protocol != row->protocol) {
                bad("protocol", "'" + h.protocol + "': link " + h.link + " speaks " +
                                    std::string{row->protocol});
            }
            if (!endpoint_fits(row->endpoint, h.endpoint)) {
                bad("endpoint", "'" + h.endpoint + "' does not fit link " + h.link + " (expected " +
                                    std::string{expected_endpoint(row->endpoint)} + ")");
            } else {
                endpoint_known_ = true;
            }
        }
        if (!valid_date(h.date)) {
            bad("date", "expected YYYY-MM-DDTHH:MM:SSZ (UTC)");
        }
        if (h.config_sha256.size() != 64 || !all_of(h.config_sha256, is_lower_hex)) {
            bad("config_sha256", "expected 64 lowercase hex digits");
        }
        if (!valid_clock(h.clock)) {
            bad("clock", "expected real, virtual or scaled N (N > 0)");
        }
    }

    static std::string_view expected_endpoint(EndpointKind kind) {
        switch (kind) {
            case EndpointKind::tcp:
                return "tcp HOST:PORT";
            case EndpointKind::can:
                return "unix or socketpair";
            case EndpointKind::pty:
                return "pty";
        }
        return "";
    }

    // The header's endpoint, by the link's kind (sim/links): "tcp HOST:PORT", "unix" or
    // "socketpair" for a CAN carrier, "pty".
    static bool endpoint_fits(EndpointKind kind, std::string_view endpoint) {
        switch (kind) {
            case EndpointKind::tcp: {
                if (!endpoint.starts_with("tcp ")) {
                    return false;
                }
                const std::string_view address = endpoint.substr(4);
                const std::size_t colon = address.rfind(':');
                return colon != std::string_view::npos && colon > 0 &&
                       address.substr(0, colon).find(' ') == std::string_view::npos &&
                       whole_number(address.substr(colon + 1), 65535).has_value();
            }
            case EndpointKind::can:
                return endpoint == "unix" || endpoint == "socketpair";
            case EndpointKind::pty:
                return endpoint == "pty";
        }
        return false;
    }

    // "> 12.345678 1 0a0b", "+ 12.345678 2", "- 12.345678 2 host"
    void record_line(std::string_view line, int number) {
        CaptureRecord r;
        r.line = number;
        const std::string_view dirs = "><+-";
        const std::size_t d = dirs.find(line.front());
        if (d == std::string_view::npos || line.size() < 2 || line[1] != ' ') {
            error(number, 1, "",
                  "expected a record: '>', '<', '+' or '-', a space, the time, the connection");
            return;
        }
        r.direction = static_cast<CaptureDirection>(d);
        std::size_t at = 2;
        const auto field = [&]() {
            const std::size_t end = std::min(line.find(' ', at), line.size());
            const std::string_view f = line.substr(at, end - at);
            return f;
        };
        const std::string_view time = field();
        const auto t = seconds_ns(time);
        if (!t) {
            error(number, static_cast<int>(at) + 1, "time",
                  "expected the station time in seconds, e.g. 12.345678 (at most 9 digits, "
                  "then at most 9 after the point)");
            return;
        }
        if (*t < last_t_ns_) {
            error(number, static_cast<int>(at) + 1, "time",
                  "goes back from the line before (" + std::to_string(last_line_) + ")");
            return;
        }
        r.t_ns = *t;
        at += time.size();
        if (at >= line.size()) {
            error(number, static_cast<int>(at) + 1, "connection", "expected ' ' and a connection");
            return;
        }
        ++at;
        const std::string_view conn = field();
        const auto c = whole_number(conn, kMaxCaptureConnections);
        if (!c || *c == 0 || conn.front() == '0') {
            error(number, static_cast<int>(at) + 1, "connection",
                  "expected a connection number, 1 to " + std::to_string(kMaxCaptureConnections));
            return;
        }
        r.connection = static_cast<int>(*c);
        const int conn_column = static_cast<int>(at) + 1;
        at += conn.size();
        const std::string_view rest = at < line.size() ? line.substr(at + 1) : std::string_view{};
        const int rest_column = static_cast<int>(at) + 2;
        if (at < line.size() && rest.empty()) {
            error(number, rest_column, "", "a trailing space");
            return;
        }
        switch (r.direction) {
            case CaptureDirection::opened:
                if (!rest.empty()) {
                    error(number, rest_column, "", "nothing follows the connection on a '+' line");
                    return;
                }
                break;
            case CaptureDirection::closed:
                if (rest != "host" && rest != "device") {
                    error(number, rest_column, "",
                          "expected who closed the connection: host or device");
                    return;
                }
                r.by_device = rest == "device";
                break;
            default:
                if (!hex(rest, number, rest_column, r.bytes)) {
                    return;
                }
                r.column = rest_column;
                break;
        }
        if (!connection(r, number, conn_column)) {
            return;
        }
        last_t_ns_ = r.t_ns;
        last_line_ = number;
        capture_.records.push_back(std::move(r));
    }

    bool hex(std::string_view digits, int number, int column, std::vector<std::uint8_t>& out) {
        if (digits.empty() || digits.size() % 2 != 0 || digits.size() > 2 * kMaxCaptureChunkBytes) {
            error(number, column, "bytes",
                  "expected the bytes in hex: an even number of digits, 2 to " +
                      std::to_string(2 * kMaxCaptureChunkBytes));
            return false;
        }
        out.reserve(digits.size() / 2);
        for (std::size_t i = 0; i < digits.size(); i += 2) {
            const auto hi = hex_digit_value(digits[i]);
            const auto lo = hex_digit_value(digits[i + 1]);
            if (!hi || !lo) {
                error(number, column + static_cast<int>(i + (hi ? 1 : 0)), "bytes",
                      "not a hex digit");
                return false;
            }
            out.push_back(static_cast<std::uint8_t>(*hi * 16 + *lo));
        }
        return true;
    }

    // Connections open in order, once each, and carry bytes only while open.
    bool connection(const CaptureRecord& r, int number, int column) {
        const int c = r.connection;
        if (r.direction == CaptureDirection::opened) {
            if (c != opened_ + 1) {
                error(number, column, "connection",
                      "connection " + std::to_string(c) + " opened out of order (the next is " +
                          std::to_string(opened_ + 1) + ")");
                return false;
            }
            if (endpoint_known_ && single_connection(capture_.header.endpoint) && c > 1) {
                error(number, column, "connection",
                      "a " + capture_.header.endpoint + " endpoint has one connection");
                return false;
            }
            ++opened_;
            return true;
        }
        if (c > opened_ || closed_.contains(c)) {
            error(number, column, "connection",
                  "connection " + std::to_string(c) +
                      (c > opened_ ? " is not open yet" : " is closed already"));
            return false;
        }
        if (r.direction == CaptureDirection::closed) {
            closed_.emplace(c, number);
        }
        return true;
    }

    std::string_view text_;
    Capture capture_;
    DiagnosticSink sink_;
    std::map<std::string, int> seen_;  // header key → line
    std::map<std::string, int> value_column_;
    bool endpoint_known_ = false;
    int opened_ = 0;
    std::map<int, int> closed_;  // connection → line
    std::int64_t last_t_ns_ = 0;
    int last_line_ = 0;
};

std::string printable(std::string_view s) {
    std::string out{s};
    for (char& c : out) {
        const auto b = static_cast<unsigned char>(c);
        if (b < 0x20 || b > 0x7E) {
            c = '?';
        }
    }
    return out;
}

std::string seconds_text(std::int64_t t_ns) {
    char buf[48];
    const long long whole = t_ns / 1'000'000'000;
    const long long frac = t_ns % 1'000'000'000;
    if (frac % 1000 == 0) {
        std::snprintf(buf, sizeof buf, "%lld.%06lld", whole, frac / 1000);
    } else {
        std::snprintf(buf, sizeof buf, "%lld.%09lld", whole, frac);
    }
    return buf;
}

}  // namespace

bool capture_link(std::string_view link, std::string* device, std::string* protocol) {
    const LinkInfo* l = find_link(link);
    if (l == nullptr) {
        return false;
    }
    *device = l->device;
    *protocol = l->protocol;
    return true;
}

Capture parse_capture(std::string_view text, const std::string& file) {
    return Parser(text, file).run();
}

Capture read_capture(const std::filesystem::path& path) {
    const std::string file = path.string();
    const auto fail = [&file](const std::string& message) {
        throw InputError(Diagnostic{{file, 0, 0}, "", message});
    };
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec) {
        fail("cannot open: " + ec.message());
    }
    if (!std::filesystem::is_regular_file(status)) {
        fail("not a regular file");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        fail("cannot open");
    }
    // One byte beyond the limit tells a file that is too long; nothing past it is read.
    std::string text(kMaxCaptureFileBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (in.bad()) {
        fail("cannot read");
    }
    return parse_capture(text, file);
}

std::string capture_hex(const std::uint8_t* bytes, std::size_t size) {
    return to_hex(std::span<const std::uint8_t>{bytes, size});
}

std::string format_capture_header(const CaptureHeader& h) {
    std::string out = std::string{kFirstLinePrefix} + std::to_string(kCaptureFormatVersion) + "\n";
    const std::string* values[] = {&h.device, &h.protocol,      &h.link,    &h.endpoint, &h.date,
                                   &h.config, &h.config_sha256, &h.gyrocal, &h.clock};
    for (std::size_t i = 0; i < kHeaderKeys.size(); ++i) {
        out += "# " + std::string{kHeaderKeys[i]} + ": " + printable(*values[i]) + "\n";
    }
    out +=
        "#\n"
        "# > host to device, < device to host (hex), + connection opened, - closed (by host or "
        "device)\n"
        "# direction, station time (s), connection, bytes\n";
    return out;
}

std::string format_capture_record(const CaptureRecord& r) {
    static constexpr char kDirs[] = {'>', '<', '+', '-'};
    const std::string prefix = std::string{kDirs[static_cast<int>(r.direction)]} + " " +
                               seconds_text(r.t_ns) + " " + std::to_string(r.connection);
    switch (r.direction) {
        case CaptureDirection::opened:
            return prefix + "\n";
        case CaptureDirection::closed:
            return prefix + (r.by_device ? " device\n" : " host\n");
        default:
            break;
    }
    std::string out;
    for (std::size_t at = 0; at < r.bytes.size(); at += kMaxCaptureChunkBytes) {
        const std::size_t n = std::min(kMaxCaptureChunkBytes, r.bytes.size() - at);
        out += prefix + " " + capture_hex(r.bytes.data() + at, n) + "\n";
    }
    return out;
}

}  // namespace gyrocal::sim
