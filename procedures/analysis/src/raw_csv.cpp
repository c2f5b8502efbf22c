#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <ostream>
#include <sstream>
#include <system_error>

#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/file_io.hpp"
#include "gyrocal/api/sha256.hpp"

namespace gyrocal::analysis {

namespace {

constexpr double kMaxAngleDeg = 1e6;
// A count, or the mean of counts: below 2⁵³ a double holds every whole count exactly.
constexpr double kMaxCounts = 1e15;
constexpr double kMaxTimeS = 1e9;

// Past this many diagnostics the rest of a file is most likely not this format at all.
constexpr std::size_t kMaxDiagnostics = 50;

std::optional<Item> parse_item(std::string_view s) {
    for (Item i : {Item::K, Item::Bs, Item::E}) {
        if (s == to_string(i)) {
            return i;
        }
    }
    return std::nullopt;
}

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t");
    if (first == std::string_view::npos) {
        return {};
    }
    const auto last = s.find_last_not_of(" \t");
    return s.substr(first, last - first + 1);
}

struct Cell {
    std::string_view text;  // trimmed
    int column = 0;         // 1-based character column of the cell's first character
};

std::vector<Cell> split_cells(std::string_view line) {
    std::vector<Cell> cells;
    std::size_t start = 0;
    while (true) {
        const auto comma = line.find(',', start);
        const auto raw =
            line.substr(start, comma == std::string_view::npos ? line.npos : comma - start);
        const auto lead = raw.find_first_not_of(" \t");
        const int column =
            static_cast<int>(start + (lead == std::string_view::npos ? 0 : lead)) + 1;
        cells.push_back({trim(raw), column});
        if (comma == std::string_view::npos) {
            break;
        }
        start = comma + 1;
    }
    return cells;
}

class RowParser {
  public:
    RowParser(DiagnosticSink& sink, const std::string& file, int line)
        : sink_(sink), file_(file), line_(line) {}

    void error(const Cell& cell, Column c, std::string message) {
        sink_.add({file_, line_, cell.column}, std::string{kColumnNames[index(c)]},
                  std::move(message));
    }

    std::optional<double> number(const Cell& cell, Column c) {
        if (cell.text.empty()) {
            return std::nullopt;
        }
        double v = 0.0;
        const auto* end = cell.text.data() + cell.text.size();
        const auto [ptr, ec] = std::from_chars(cell.text.data(), end, v);
        if (ec != std::errc{} || ptr != end) {
            error(cell, c, "expected a number, got '" + std::string{cell.text} + "'");
            return std::nullopt;
        }
        if (!std::isfinite(v)) {
            error(cell, c, "expected a finite number, got '" + std::string{cell.text} + "'");
            return std::nullopt;
        }
        return v;
    }

    // A number within ±limit: angles of a calibration stay within a few turns, and a value
    // like 1e308 would overflow every formula downstream into ±inf.
    std::optional<double> bounded(const Cell& cell, Column c, double limit) {
        const auto v = number(cell, c);
        if (v && std::abs(*v) > limit) {
            // The limits are powers of ten, written as docs/metrology.md writes them: "1e6".
            error(cell, c,
                  "value " + std::string{cell.text} + " beyond ±1e" +
                      std::to_string(std::lround(std::log10(limit))));
            return std::nullopt;
        }
        return v;
    }

    template <class Int>
    std::optional<Int> integer(const Cell& cell, Column c) {
        if (cell.text.empty()) {
            return std::nullopt;
        }
        Int v{};
        const auto* end = cell.text.data() + cell.text.size();
        const auto [ptr, ec] = std::from_chars(cell.text.data(), end, v);
        if (ec == std::errc::result_out_of_range) {
            error(cell, c, "integer out of range: '" + std::string{cell.text} + "'");
            return std::nullopt;
        }
        if (ec != std::errc{} || ptr != end) {
            error(cell, c, "expected an integer, got '" + std::string{cell.text} + "'");
            return std::nullopt;
        }
        return v;
    }

    static std::size_t index(Column c) { return static_cast<std::size_t>(c); }

  private:
    DiagnosticSink& sink_;
    const std::string& file_;
    int line_;
};

// Which cells each item needs (docs/metrology.md "Raw data CSV").
std::vector<Column> required_columns(Item item) {
    switch (item) {
        case Item::K:
            return {Column::point_deg, Column::gyro_counts};
        case Item::Bs:
            return {Column::t_s, Column::gyro_deg};
        case Item::E:
            return {Column::repeat,    Column::rate_deg_s, Column::pointing,
                    Column::point_deg, Column::table_deg,  Column::gyro_deg};
    }
    return {};
}

// A flags cell: codes of kReadingFlagCodes joined by ';', each at most once, or empty.
void parse_flags(const Cell& cell, DiagnosticSink& sink, const std::string& file, int line,
                 std::vector<std::string>& out) {
    std::string_view rest = cell.text;
    int column = cell.column;
    while (!rest.empty()) {
        const auto semi = rest.find(';');
        const std::string_view word = trim(rest.substr(0, semi));
        const auto known = std::find(kReadingFlagCodes.begin(), kReadingFlagCodes.end(), word);
        if (known == kReadingFlagCodes.end()) {
            sink.add({file, line, column}, "flags",
                     "unknown flag '" + std::string{word} +
                         "' (expected sample_retried, frames_lost, gyro_warmup, "
                         "table_unlatched or table_not_in_position, joined by ';')");
            return;
        }
        if (std::find(out.begin(), out.end(), word) != out.end()) {
            sink.add({file, line, column}, "flags", "flag '" + std::string{word} + "' twice");
            return;
        }
        out.emplace_back(word);
        if (semi == std::string_view::npos) {
            break;
        }
        column += static_cast<int>(semi) + 1;
        rest.remove_prefix(semi + 1);
    }
}

}  // namespace

RawDataSet parse_raw_csv(std::string_view text, std::string source_name) {
    RawDataSet data;
    data.source = std::move(source_name);
    data.sha256 = sha256_hex(text);  // what a certificate made from these readings records
    DiagnosticSink sink;
    // header_index[c] = position of column c in this file's rows
    std::array<std::size_t, kColumnCount> header_index{};
    std::optional<std::size_t> flags_index;  // the optional flags column's position
    std::size_t header_cells = 0;
    bool have_header = false;
    int line_no = 0;
    std::size_t pos = 0;
    while (pos <= text.size() && sink.size() < kMaxDiagnostics) {
        const auto nl = text.find('\n', pos);
        std::string_view line =
            text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
        pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
        ++line_no;
        if (!line.empty() && line.back() == '\r') {
            line.remove_suffix(1);
        }
        const auto content = trim(line);
        if (content.empty() || content.front() == '#') {
            continue;
        }
        if (line.find('"') != std::string_view::npos) {
            sink.add({data.source, line_no, static_cast<int>(line.find('"')) + 1}, "",
                     "quoted cells are not part of this format");
            continue;
        }
        const auto cells = split_cells(line);
        if (!have_header) {
            have_header = true;
            header_cells = cells.size();
            std::array<bool, kColumnCount> seen{};
            for (std::size_t i = 0; i < cells.size(); ++i) {
                std::size_t c = 0;
                while (c < kColumnCount && kColumnNames[c] != cells[i].text) {
                    ++c;
                }
                if (c == kColumnCount && cells[i].text == "flags") {
                    if (flags_index) {
                        sink.add({data.source, line_no, cells[i].column}, "",
                                 "column 'flags' appears twice");
                    }
                    flags_index = i;
                } else if (c == kColumnCount) {
                    sink.add({data.source, line_no, cells[i].column}, "",
                             "unknown column '" + std::string{cells[i].text} +
                                 "' in the header (expected: item,repeat,rate_deg_s,pointing,"
                                 "point_deg,t_s,table_deg,gyro_counts,gyro_deg and optionally "
                                 "flags)");
                } else if (seen[c]) {
                    sink.add({data.source, line_no, cells[i].column}, "",
                             "column '" + std::string{cells[i].text} + "' appears twice");
                } else {
                    seen[c] = true;
                    header_index[c] = i;
                }
            }
            for (std::size_t c = 0; c < kColumnCount; ++c) {
                if (!seen[c]) {
                    sink.add({data.source, line_no, 1}, "",
                             "header lacks column '" + std::string{kColumnNames[c]} + "'");
                }
            }
            if (!sink.empty()) {
                break;  // without a header the rows cannot be read
            }
            continue;
        }
        if (cells.size() != header_cells) {
            sink.add({data.source, line_no, 1}, "",
                     "expected " + std::to_string(header_cells) + " cells, found " +
                         std::to_string(cells.size()));
            continue;
        }
        RowParser p{sink, data.source, line_no};
        RawReading r;
        r.row = {data.source, line_no, 1};
        const auto cell = [&](Column c) -> const Cell& {
            return cells[header_index[RowParser::index(c)]];
        };
        for (std::size_t c = 0; c < kColumnCount; ++c) {
            r.cell_column[c] = cells[header_index[c]].column;
        }
        const std::size_t before = sink.size();
        const auto item = parse_item(cell(Column::item).text);
        if (!item) {
            p.error(cell(Column::item), Column::item,
                    cell(Column::item).text.empty()
                        ? std::string{"missing item (expected K, Bs or E)"}
                        : "unknown item '" + std::string{cell(Column::item).text} +
                              "' (expected K, Bs or E)");
            continue;
        }
        r.item = *item;
        if (const auto rep = p.integer<int>(cell(Column::repeat), Column::repeat)) {
            if (*rep < 1) {
                p.error(cell(Column::repeat), Column::repeat, "repeat numbers start at 1");
            }
            r.repeat = rep;
        }
        r.rate_deg_s = p.number(cell(Column::rate_deg_s), Column::rate_deg_s);
        if (r.rate_deg_s && !(*r.rate_deg_s > 0.0)) {
            p.error(cell(Column::rate_deg_s), Column::rate_deg_s, "rate must be positive");
        }
        if (const auto ptext = cell(Column::pointing).text; !ptext.empty()) {
            r.pointing = metrology::parse_pointing(ptext);
            if (!r.pointing) {
                p.error(cell(Column::pointing), Column::pointing,
                        "unknown pointing '" + std::string{ptext} +
                            "' (expected up, north, south, east or west)");
            }
        }
        r.point_deg = p.bounded(cell(Column::point_deg), Column::point_deg, kMaxAngleDeg);
        r.t_s = p.number(cell(Column::t_s), Column::t_s);
        if (r.t_s && !(*r.t_s >= 0.0 && *r.t_s <= kMaxTimeS)) {
            p.error(cell(Column::t_s), Column::t_s, "time must lie in [0, 1e9] s");
        }
        r.table_deg = p.bounded(cell(Column::table_deg), Column::table_deg, kMaxAngleDeg);
        r.gyro_counts = p.bounded(cell(Column::gyro_counts), Column::gyro_counts, kMaxCounts);
        r.gyro_deg = p.bounded(cell(Column::gyro_deg), Column::gyro_deg, kMaxAngleDeg);
        if (flags_index) {
            const Cell& f = cells[*flags_index];
            r.flags_column = f.column;
            parse_flags(f, sink, data.source, line_no, r.flags);
        }
        if (sink.size() != before) {
            continue;
        }
        for (Column c : required_columns(r.item)) {
            if (cell(c).text.empty()) {
                p.error(cell(c), c,
                        std::string{r.item == Item::E ? "an " : "a "} +
                            std::string{to_string(r.item)} + " reading needs this cell");
            }
        }
        if (r.item == Item::K && r.point_deg && *r.point_deg == 0.0) {
            p.error(cell(Column::point_deg), Column::point_deg,
                    "a K run with θ = 0 has no scale factor (7.1: Kᵢ = Cᵢ/θᵢ)");
        }
        if (sink.size() == before) {
            data.readings.push_back(std::move(r));
        }
    }
    if (have_header && sink.empty() && data.readings.empty()) {
        sink.add({data.source, 0, 0}, "", "no readings: the file has a header and nothing else");
    }
    if (!have_header && sink.empty()) {
        sink.add({data.source, 0, 0}, "",
                 "no header row (expected: item,repeat,rate_deg_s,pointing,point_deg,t_s,"
                 "table_deg,gyro_counts,gyro_deg)");
    }
    if (sink.size() >= kMaxDiagnostics) {
        sink.add({data.source, line_no, 0}, "", "too many errors; stopped reading");
    }
    sink.throw_if_any();
    return data;
}

RawDataSet read_raw_csv(const std::filesystem::path& path) {
    return parse_raw_csv(read_text_file(path.string(), kMaxRawCsvBytes, "raw.csv"), path.string());
}

namespace {
template <class T>
void put(std::ostream& out, const std::optional<T>& v) {
    if (v) {
        std::array<char, 32> buf{};
        const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), *v);
        out.write(buf.data(), ptr - buf.data());
    }
}
}  // namespace

void write_raw_csv(std::ostream& out, const std::vector<RawReading>& readings) {
    const bool flags = std::any_of(readings.begin(), readings.end(),
                                   [](const RawReading& r) { return !r.flags.empty(); });
    for (std::size_t c = 0; c < kColumnCount; ++c) {
        out << (c ? "," : "") << kColumnNames[c];
    }
    out << (flags ? ",flags\n" : "\n");
    for (const auto& r : readings) {
        out << to_string(r.item) << ',';
        put(out, r.repeat);
        out << ',';
        put(out, r.rate_deg_s);
        out << ',';
        if (r.pointing) {
            out << metrology::to_string(*r.pointing);
        }
        out << ',';
        put(out, r.point_deg);
        out << ',';
        put(out, r.t_s);
        out << ',';
        put(out, r.table_deg);
        out << ',';
        put(out, r.gyro_counts);
        out << ',';
        put(out, r.gyro_deg);
        if (flags) {
            out << ',';
            for (std::size_t i = 0; i < r.flags.size(); ++i) {
                out << (i ? ";" : "") << r.flags[i];
            }
        }
        out << '\n';
    }
}

}  // namespace gyrocal::analysis
