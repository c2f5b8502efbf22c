#pragma once
// What the journal's tests share: a session record, a K reading distinct per index (so a lost
// or duplicated one shows), a journal opened or the test stopped, and a Result checked.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "gyrocal/journal/journal.hpp"

namespace gyrocal::test {

using journal::Journal;
using journal::JournalReading;
using journal::SessionRecord;
using journal::SessionState;

inline SessionRecord make_session(const std::string& id, SessionState state = SessionState::running,
                                  const std::string& created_at = "") {
    SessionRecord r;
    r.id = id;
    r.state = state;
    r.station_file = "stations/sim.yaml";
    r.station_sha256 = std::string(64, 'a');
    r.station_snapshot = "station: sim\n";
    r.procedure_file = "procedures/full.yaml";
    r.procedure_sha256 = std::string(64, 'b');
    r.procedure_snapshot = "procedure: full\n";
    r.instrument_model = "GG-100";
    r.instrument_serial = "SN42";
    r.operator_name = "ada";
    r.unattended = true;
    r.created_at = created_at;
    return r;
}

inline JournalReading k_reading(const std::string& run_key, std::int64_t index) {
    JournalReading r;
    r.run_key = run_key;
    r.reading_index = index;
    r.trigger_id = static_cast<std::uint32_t>(100 + index);
    r.station_time_s = 10.0 * static_cast<double>(index);
    r.reading.item = analysis::Item::K;
    r.reading.point_deg = 360.0;
    r.reading.t_s = 1.5;
    r.reading.gyro_counts = 1000 + index;
    return r;
}

inline Journal open_ok(const std::filesystem::path& path) {
    auto j = Journal::open(path);
    if (!j) {
        throw std::runtime_error(j.error().describe());
    }
    return std::move(j).value();
}

inline void expect_ok(const Result<void>& r) {
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().describe());
}

}  // namespace gyrocal::test
