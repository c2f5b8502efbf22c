#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "gyrocal/analysis/raw_readings.hpp"
#include "temp_file.hpp"

namespace gyrocal::analysis {
namespace {

using ::testing::HasSubstr;

constexpr const char* kHeader =
    "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n";

// Parses and expects an InputError; returns its diagnostics as text, one per line.
std::string errors_of(const std::string& text) {
    try {
        parse_raw_csv(text, "run.csv");
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected an InputError for:\n" << text;
    return {};
}

TEST(RawCsv, ReadsEveryItemSkippingCommentsAndBlankLines) {
    const std::string text = std::string{"# a comment\n\n"} + kHeader +
                             "K,1,60,up,60,5,60,166200,\r\n"
                             "  # indented comment\n"
                             "Bs,,,,,3600,,,0.0005\n"
                             "E,2,60,north,30,4.5,30.00001,,30.00002\n";
    const RawDataSet data = parse_raw_csv(text, "run.csv");
    ASSERT_EQ(data.readings.size(), 3U);

    const RawReading& k = data.readings[0];
    EXPECT_EQ(k.item, Item::K);
    EXPECT_EQ(k.point_deg, 60.0);
    EXPECT_EQ(k.gyro_counts, 166200);
    EXPECT_FALSE(k.gyro_deg.has_value());
    EXPECT_EQ(k.row.line, 4);

    const RawReading& bs = data.readings[1];
    EXPECT_EQ(bs.item, Item::Bs);
    EXPECT_FALSE(bs.repeat.has_value());
    EXPECT_EQ(bs.t_s, 3600.0);
    EXPECT_EQ(bs.gyro_deg, 0.0005);
    EXPECT_EQ(bs.row.line, 6);

    const RawReading& e = data.readings[2];
    EXPECT_EQ(e.repeat, 2);
    EXPECT_EQ(e.pointing, metrology::Pointing::north);
    EXPECT_EQ(e.table_deg, 30.00001);
}

TEST(RawCsv, AcceptsColumnsInAnyOrder) {
    const RawDataSet data = parse_raw_csv(
        "gyro_deg,item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts\n"
        "30.5,E,1,60,up,30,4,30.25,\n",
        "x.csv");
    ASSERT_EQ(data.readings.size(), 1U);
    EXPECT_EQ(data.readings[0].gyro_deg, 30.5);
    EXPECT_EQ(data.readings[0].table_deg, 30.25);
    // gyro_deg is the first cell of the row: its column is 1.
    EXPECT_EQ(data.readings[0].at(Column::gyro_deg).column, 1);
}

TEST(RawCsv, UnknownItemNamesLineAndColumn) {
    // Line 1 is the header; the bad item starts the second line.
    EXPECT_THAT(errors_of(std::string{kHeader} + "Q,1,60,up,30,4,30,,30\n"),
                HasSubstr("run.csv:2:1: item: unknown item 'Q' (expected K, Bs or E)"));
}

TEST(RawCsv, UnknownPointingNamesItsCell) {
    // "E,1,60," is 7 characters, so the pointing cell starts at column 8.
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1,60,sideways,30,4,30,,30\n"),
                HasSubstr("run.csv:2:8: pointing: unknown pointing 'sideways'"));
}

TEST(RawCsv, NonNumericCellsAreErrors) {
    // "K,1,60,up,60,5,60," is 18 characters: gyro_counts starts at column 19.
    EXPECT_THAT(errors_of(std::string{kHeader} + "K,1,60,up,60,5,60,12x,\n"),
                HasSubstr("run.csv:2:19: gyro_counts: expected a number, got '12x'"));
    // "E,1,60,up," is 10 characters: point_deg starts at column 11.
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1,60,up,thirty,4,30,,30\n"),
                HasSubstr("run.csv:2:11: point_deg: expected a number, got 'thirty'"));
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1,60,up,30,4,nan,,30\n"),
                HasSubstr("run.csv:2:16: table_deg: expected a finite number, got 'nan'"));
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1,60,up,30,4,30,,-inf\n"),
                HasSubstr("gyro_deg: expected a finite number, got '-inf'"));
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1.5,60,up,30,4,30,,30\n"),
                HasSubstr("run.csv:2:3: repeat: expected an integer, got '1.5'"));
}

TEST(RawCsv, AKRunAtZeroAngleIsAnError) {
    // "K,1,60,up," is 10 characters: point_deg at column 11.
    EXPECT_THAT(errors_of(std::string{kHeader} + "K,1,60,up,0,5,0,10,\n"),
                HasSubstr("run.csv:2:11: point_deg: a K run with θ = 0"));
}

TEST(RawCsv, MissingCellsTheItemNeedsAreErrors) {
    EXPECT_THAT(errors_of(std::string{kHeader} + "K,1,60,up,60,5,60,,\n"),
                HasSubstr("gyro_counts: a K reading needs this cell"));
    EXPECT_THAT(errors_of(std::string{kHeader} + "Bs,,,,,,,,0.1\n"),
                HasSubstr("t_s: a Bs reading needs this cell"));
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1,,up,30,4,30,,30\n"),
                HasSubstr("rate_deg_s: an E reading needs this cell"));
}

TEST(RawCsv, AHeaderWithoutReadingsIsAnError) {
    EXPECT_THAT(errors_of(std::string{"# nothing measured\n"} + kHeader),
                HasSubstr("run.csv: no readings: the file has a header and nothing else"));
}

TEST(RawCsv, HugeOrNegativeValuesAreRefused) {
    // 1e308 − (−1e308) would overflow E to infinity: angles are bounded to ±1e6°.
    // "E,1,60,up,30,4," is 15 characters: table_deg at column 16.
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1,60,up,30,4,1e308,,-1e308\n"),
                HasSubstr("run.csv:2:16: table_deg: value 1e308 beyond ±1e6"));
    EXPECT_THAT(errors_of(std::string{kHeader} + "Bs,,,,,-5,,,0.1\n"),
                HasSubstr("t_s: time must lie in [0, 1e9] s"));
}

TEST(RawCsv, WrongCellCountIsAnError) {
    EXPECT_THAT(errors_of(std::string{kHeader} + "E,1,60,up,30\n"),
                HasSubstr("run.csv:2:1: expected 9 cells, found 5"));
}

TEST(RawCsv, HeaderProblemsAreReported) {
    EXPECT_THAT(errors_of("item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts\n"),
                HasSubstr("run.csv:1:1: header lacks column 'gyro_deg'"));
    // The 77 characters "item,…,gyro_deg," come before it: "colour" starts at column 78.
    EXPECT_THAT(
        errors_of("item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg,"
                  "colour\n"),
        HasSubstr("run.csv:1:78: unknown column 'colour'"));
    EXPECT_THAT(errors_of("# only comments\n\n"), HasSubstr("run.csv: no header row"));
}

TEST(RawCsv, ReportsEveryBadRowAtOnce) {
    const std::string text =
        std::string{kHeader} +
        "Q,1,60,up,30,4,30,,30\nE,1,60,up,30,4,30,,30\nE,x,60,up,30,4,30,,30\n";
    const std::string errors = errors_of(text);
    EXPECT_THAT(errors, HasSubstr("run.csv:2:1: item"));
    EXPECT_THAT(errors, HasSubstr("run.csv:4:3: repeat"));
    EXPECT_EQ(std::count(errors.begin(), errors.end(), '\n'), 1);  // two lines
}

TEST(RawCsv, UnreadableFileNamesIt) {
    try {
        read_raw_csv("/nonexistent/dir/run.csv");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/run.csv: cannot open"));
    }
}

TEST(RawCsv, WriteThenReadGivesTheSameReadings) {
    const std::string text = std::string{kHeader} +
                             "K,1,60,up,60,5.25,60,166200,\n"
                             "Bs,,,,,3600,,,0.000123456789\n"
                             "E,3,150,east,330,4.2,329.99999812,,330.000001234\n";
    const RawDataSet first = parse_raw_csv(text, "a.csv");
    std::ostringstream written;
    write_raw_csv(written, first.readings);
    const RawDataSet second = parse_raw_csv(written.str(), "b.csv");
    ASSERT_EQ(second.readings.size(), first.readings.size());
    for (std::size_t i = 0; i < first.readings.size(); ++i) {
        const auto& a = first.readings[i];
        const auto& b = second.readings[i];
        EXPECT_EQ(a.item, b.item);
        EXPECT_EQ(a.repeat, b.repeat);
        EXPECT_EQ(a.rate_deg_s, b.rate_deg_s);
        EXPECT_EQ(a.pointing, b.pointing);
        EXPECT_EQ(a.point_deg, b.point_deg);
        EXPECT_EQ(a.t_s, b.t_s);
        EXPECT_EQ(a.table_deg, b.table_deg);
        EXPECT_EQ(a.gyro_counts, b.gyro_counts);
        EXPECT_EQ(a.gyro_deg, b.gyro_deg);  // shortest round-trip form loses nothing
    }
}

// The optional flags column (docs/metrology.md "Raw data CSV"): what the station flagged each
// reading with, codes joined by ';', read back as written; anything else is refused at its cell.
TEST(RawCsv, TheFlagsColumnCarriesTheStationsReadingFlags) {
    const std::string header =
        "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg,flags\n";
    const RawDataSet data =
        parse_raw_csv(header +
                          "E,1,60,up,30,4.5,30,,30.00002,frames_lost;gyro_warmup\n"
                          "E,1,60,up,60,4.5,60,,60.00001,\n",
                      "run.csv");
    ASSERT_EQ(data.readings.size(), 2U);
    EXPECT_EQ(data.readings[0].flags, (std::vector<std::string>{"frames_lost", "gyro_warmup"}));
    EXPECT_TRUE(data.readings[1].flags.empty());
    // "E,1,60,up,30,4.5,30,,30.00002," is 30 characters: the cell starts at column 31.
    EXPECT_EQ(data.readings[0].flags_column, 31);

    std::ostringstream out;
    write_raw_csv(out, data.readings);
    EXPECT_THAT(out.str(), HasSubstr(",gyro_deg,flags\n"));
    EXPECT_THAT(out.str(), HasSubstr(",30.00002,frames_lost;gyro_warmup\n"));
    const RawDataSet again = parse_raw_csv(out.str(), "again.csv");
    EXPECT_EQ(again.readings[0].flags, data.readings[0].flags);

    // Without a flag anywhere the column is not written: the nine columns as before.
    std::ostringstream plain;
    write_raw_csv(plain, {data.readings[1]});
    EXPECT_EQ(plain.str().substr(0, plain.str().find('\n') + 1), kHeader);

    // Column 31 again; the second word starts at 31 + len("frames_lost;") = 43.
    EXPECT_THAT(errors_of(header + "E,1,60,up,30,4.5,30,,30.00002,frames_lost;sunny\n"),
                HasSubstr("run.csv:2:43: flags: unknown flag 'sunny'"));
    EXPECT_THAT(errors_of(header + "E,1,60,up,30,4.5,30,,30.00002,gyro_warmup;gyro_warmup\n"),
                HasSubstr("flag 'gyro_warmup' twice"));
    EXPECT_THAT(errors_of("item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,"
                          "gyro_deg,flags,flags\nE,1,60,up,30,4.5,30,,30,,\n"),
                HasSubstr("column 'flags' appears twice"));
}

}  // namespace
}  // namespace gyrocal::analysis
