// static.csv (issue 27): `t_s,gyro_counts`, one row per sample at a constant interval, read into
// the StaticRecord the Allan analysis takes. Every problem is reported at FILE:LINE:COL.

#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/metrology/allan.hpp"

namespace gyrocal::metrology {

namespace {

// Past this many diagnostics the rest of a file is most likely not this format at all.
constexpr std::size_t kMaxDiagnostics = 50;
// An interval within 0.1 % of the first one is the same interval: timestamps written with a
// few significant digits differ by their rounding, a DAQ's sample clock does not.
constexpr double kIntervalTolerance = 1e-3;
// Beyond this the cumulative counts leave the range a double holds every whole count in (2⁵³).
constexpr double kMaxCounts = 9e15;
// 31 years: a time beyond it is not a static record's (and would overflow the gap's count).
constexpr double kMaxTimeS = 1e9;
// 1 ns: no DAQ samples faster, and τ² of a smaller interval underflows the variance's divisor.
constexpr double kMinIntervalS = 1e-9;

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) {
        return {};
    }
    const auto last = s.find_last_not_of(" \t\r");
    return s.substr(first, last - first + 1);
}

struct Cell {
    std::string_view text;
    int column = 0;  // 1-based
};

// The two cells of a row, or nothing when the row does not have exactly two.
std::optional<std::pair<Cell, Cell>> split_row(std::string_view line) {
    const auto comma = line.find(',');
    if (comma == std::string_view::npos || line.find(',', comma + 1) != std::string_view::npos) {
        return std::nullopt;
    }
    auto cell = [&](std::size_t start, std::string_view raw) {
        const auto lead = raw.find_first_not_of(" \t");
        return Cell{trim(raw),
                    static_cast<int>(start + (lead == std::string_view::npos ? 0 : lead)) + 1};
    };
    return std::pair{cell(0, line.substr(0, comma)), cell(comma + 1, line.substr(comma + 1))};
}

std::optional<double> parse_number(const Cell& cell) {
    double v = 0.0;
    const auto* end = cell.text.data() + cell.text.size();
    const auto [ptr, ec] = std::from_chars(cell.text.data(), end, v);
    if (cell.text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(v)) {
        return std::nullopt;
    }
    return v;
}

}  // namespace

StaticRecord parse_static_csv(std::string_view text, const std::string& file,
                              double counts_per_deg) {
    DiagnosticSink sink;
    auto add = [&](int line, int column, const char* field, std::string message) {
        if (sink.size() < kMaxDiagnostics) {
            sink.add({file, line, column}, field, std::move(message));
        }
    };
    StaticRecord record;
    record.counts_per_deg = counts_per_deg;
    if (!std::isfinite(counts_per_deg) || counts_per_deg <= 0.0) {
        add(0, 0, "counts_per_deg", "must be a finite number > 0");
    }
    double t_first = 0.0, t_prev = 0.0, interval = 0.0;
    std::size_t rows = 0;
    int line_no = 0;
    bool header_seen = false;
    std::size_t pos = 0;
    while (pos < text.size() && sink.size() < kMaxDiagnostics) {
        const auto nl = text.find('\n', pos);
        const auto line = text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
        pos = nl == std::string_view::npos ? text.size() : nl + 1;
        ++line_no;
        if (!header_seen) {
            header_seen = true;
            const auto cells = split_row(line);
            if (!cells || cells->first.text != "t_s" || cells->second.text != "gyro_counts") {
                add(line_no, 1, "header",
                    "expected the header 't_s,gyro_counts', got '" + std::string{trim(line)} + "'");
                break;  // not this format: every row would be a diagnostic
            }
            continue;
        }
        if (trim(line).empty()) {
            if (pos >= text.size()) {
                break;  // the file's final newline
            }
            add(line_no, 1, "", "empty row");
            continue;
        }
        if (rows == kMaxStaticRows) {
            add(line_no, 1, "",
                "more than " + std::to_string(kMaxStaticRows) + " samples (the limit of a record)");
            break;
        }
        const auto cells = split_row(line);
        if (!cells) {
            add(line_no, 1, "", "expected 2 cells (t_s,gyro_counts)");
            continue;
        }
        // t as a value and a flag, not an optional: GCC 12 at -O2 takes the optional's reads
        // below for uninitialised ones.
        const auto t_parsed = parse_number(cells->first);
        const bool t_ok = t_parsed && std::abs(*t_parsed) <= kMaxTimeS;
        const double t_now = t_ok ? *t_parsed : 0.0;
        const auto c = parse_number(cells->second);
        if (!t_parsed) {
            add(line_no, cells->first.column, "t_s",
                "expected a finite number, got '" + std::string{cells->first.text} + "'");
        } else if (!t_ok) {
            add(line_no, cells->first.column, "t_s",
                "value " + std::string{cells->first.text} + " beyond ±1e9");
        }
        if (!c) {
            add(line_no, cells->second.column, "gyro_counts",
                "expected a finite number, got '" + std::string{cells->second.text} + "'");
        } else if (std::abs(*c) > kMaxCounts) {
            add(line_no, cells->second.column, "gyro_counts",
                "value " + std::string{cells->second.text} + " beyond ±9e15");
        }
        if (t_ok && rows > 0) {
            const double dt = t_now - t_prev;
            if (rows == 1) {
                if (!(dt > 0.0)) {
                    add(line_no, cells->first.column, "t_s",
                        "t does not increase (" + std::string{cells->first.text} + ")");
                } else if (dt < kMinIntervalS) {
                    add(line_no, cells->first.column, "t_s",
                        "an interval below 1 ns (" + std::string{cells->first.text} + ")");
                }
                interval = dt;
            } else if (interval > 0.0 && std::abs(dt - interval) > kIntervalTolerance * interval) {
                // A whole number of intervals is a gap (samples lost); anything else is a
                // different interval.
                const double whole = std::round(dt / interval);
                if (whole >= 2.0 && whole <= 1e15 &&
                    std::abs(dt - whole * interval) <= kIntervalTolerance * dt) {
                    add(line_no, cells->first.column, "t_s",
                        "a gap in t: " + std::to_string(dt) + " s after the previous sample, " +
                            std::to_string(static_cast<long long>(whole) - 1) +
                            " sample(s) missing");
                } else {
                    add(line_no, cells->first.column, "t_s",
                        "the interval is not constant: " + std::to_string(dt) +
                            " s where the record's is " + std::to_string(interval) + " s");
                }
            }
        }
        if (t_ok) {
            if (rows == 0) {
                t_first = t_now;
            }
            t_prev = t_now;
        }
        record.counts.push_back(c.value_or(0.0));
        ++rows;
    }
    if (!header_seen) {
        add(1, 1, "header", "empty file: expected the header 't_s,gyro_counts'");
    } else if (sink.empty() && rows < 3) {
        add(line_no, 1, "",
            "fewer than 3 samples (" + std::to_string(rows) + "): no Allan deviation");
    }
    sink.throw_if_any();
    // The mean interval: the least affected by the rounding of the timestamps.
    record.tau0_s = (t_prev - t_first) / static_cast<double>(rows - 1);
    return record;
}

}  // namespace gyrocal::metrology
