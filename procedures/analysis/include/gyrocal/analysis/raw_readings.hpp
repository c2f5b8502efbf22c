#pragma once
// Raw readings of a calibration session, one row per reading, in the format `gyrocal analyze`
// reads and `gyrocal run` writes (docs/metrology.md "Raw data CSV"):
//
//   item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg[,flags]
//
// flags (optional): what the station flagged the reading with, kReadingFlagCodes joined by ';'.
//
// item K  (7.1): point_deg = θᵢ, gyro_counts = Cᵢ counted from the run's zero (the mean of the
//                reading's latched counts, so it may have decimals), t_s = time from the zero
//                to the count (needed for the Earth-rate correction).
// item Bs (7.3): t_s = time of the reading, gyro_deg = Mᵤ.
// item E  (7.4–7.7): point_deg = nominal stop, table_deg = Sᵢ, gyro_deg = Mᵢ, t_s = time from
//                the run's start to the reading; repeat, rate_deg_s and pointing say which
//                sequence the reading belongs to.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/metrology/earth_rate.hpp"
#include "gyrocal/results/catalogue.hpp"

namespace gyrocal::analysis {

// What a reading reads (the `item` column): the catalogue's one reading type.
using Item = results::ReadingKind;
using results::to_string;

enum class Column {
    item,
    repeat,
    rate_deg_s,
    pointing,
    point_deg,
    t_s,
    table_deg,
    gyro_counts,
    gyro_deg,
};
inline constexpr std::size_t kColumnCount = 9;
inline constexpr std::array<std::string_view, kColumnCount> kColumnNames = {
    "item", "repeat",    "rate_deg_s",  "pointing", "point_deg",
    "t_s",  "table_deg", "gyro_counts", "gyro_deg"};

// The flags a station raises for one reading (docs/devices.md "Trigger contract"), the only words a
// raw.csv `flags` cell may hold.
inline constexpr std::array<std::string_view, 5> kReadingFlagCodes = {
    "sample_retried", "frames_lost", "gyro_warmup", "table_unlatched", "table_not_in_position"};
// The most codes one cell may hold (each once).
inline constexpr std::size_t kMaxReadingFlags = kReadingFlagCodes.size();

struct RawReading {
    Item item = Item::E;
    std::optional<int> repeat;
    std::optional<double> rate_deg_s;
    std::optional<metrology::Pointing> pointing;
    std::optional<double> point_deg;
    std::optional<double> t_s;
    std::optional<double> table_deg;
    // The mean of the reading's latched counts: ten counts resolve a tenth of a count, which
    // is kept (at 60° a whole count is 3 ppm of Kᵢ, the size of a good instrument's Kl).
    std::optional<double> gyro_counts;
    std::optional<double> gyro_deg;
    // Codes of kReadingFlagCodes the station raised for this reading, in the order raised.
    std::vector<std::string> flags;

    // Where the row came from, and each cell's column, so that the analysis can point at the
    // cell that makes a set of readings unusable.
    SourceLocation row;
    std::array<int, kColumnCount> cell_column{};
    int flags_column = 0;  // the flags cell's, 0 without the column

    SourceLocation at(Column c) const {
        return {row.file, row.line, cell_column[static_cast<std::size_t>(c)]};
    }
};

struct RawDataSet {
    std::string source;  // file name, for diagnostics
    std::vector<RawReading> readings;
    std::string sha256;  // of the text parsed (parse_raw_csv); empty for readings made in memory
};

// Parses CSV text. Throws InputError listing every malformed row and cell (file:line:column):
// a missing or unknown header, a wrong cell count, an unknown item or pointing, a non-numeric
// or non-finite number, a missing cell the item needs, a K run with θ = 0.
RawDataSet parse_raw_csv(std::string_view text, std::string source_name);

// The longest raw.csv read: the full clause 7 campaign's is 12 kB, so 64 MiB leaves room for
// any campaign while bounding what a hostile file can make the reader hold.
inline constexpr std::size_t kMaxRawCsvBytes = std::size_t{64} << 20;

// Reads (read_text_file: a missing file, anything but a regular file, or one beyond
// kMaxRawCsvBytes is an InputError naming it) and parses a file.
RawDataSet read_raw_csv(const std::filesystem::path& path);

// Writes readings in the same format (header first), numbers in shortest round-trip form; the
// flags column only when some reading has a flag.
void write_raw_csv(std::ostream& out, const std::vector<RawReading>& readings);

}  // namespace gyrocal::analysis
