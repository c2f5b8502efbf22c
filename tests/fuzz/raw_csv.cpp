// Fuzz target: the raw readings CSV reader (analysis::parse_raw_csv). InputError is its
// documented error channel and is caught; anything else is a finding. Readings that parse must
// survive write_raw_csv and a second parse unchanged (the writer's shortest round-trip
// numbers are what `gyrocal analyze` reads back).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/analysis/raw_readings.hpp"

namespace {

bool same_values(const gyrocal::analysis::RawReading& a, const gyrocal::analysis::RawReading& b) {
    return a.item == b.item && a.repeat == b.repeat && a.rate_deg_s == b.rate_deg_s &&
           a.pointing == b.pointing && a.point_deg == b.point_deg && a.t_s == b.t_s &&
           a.table_deg == b.table_deg && a.gyro_counts == b.gyro_counts && a.gyro_deg == b.gyro_deg;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace gyrocal::analysis;
    RawDataSet parsed;
    try {
        parsed = parse_raw_csv(gyrocal::fuzz::as_text(data, size), "fuzz.csv");
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
        return 0;
    }
    GYROCAL_FUZZ_CHECK(!parsed.readings.empty());

    std::ostringstream written;
    write_raw_csv(written, parsed.readings);
    RawDataSet again;
    try {
        again = parse_raw_csv(written.str(), "written.csv");
    } catch (const gyrocal::InputError& error) {
        std::fprintf(stderr, "the written CSV does not read back: %s\n", error.what());
        GYROCAL_FUZZ_CHECK(false);
    }
    GYROCAL_FUZZ_CHECK(again.readings.size() == parsed.readings.size());
    for (std::size_t i = 0; i < parsed.readings.size(); ++i) {
        GYROCAL_FUZZ_CHECK(same_values(parsed.readings[i], again.readings[i]));
    }
    return 0;
}
