#pragma once
// A session's outputs made from its journal alone (DESIGN "Sessions, persistence, resume"): the
// record's snapshots of the station, the procedure and the laboratory, the readings, flags and
// conditions journalled, and the certificate's status. finish() makes the draft with it, and
// `issue` the issued certificate later: the same record gives the same documents, whatever
// the files say by then.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "gyrocal/metrology/allan.hpp"
#include "gyrocal/report/certificate_data.hpp"
#include "gyrocal/session/outputs.hpp"
#include "gyrocal/station/laboratory.hpp"

namespace gyrocal::session {

struct RecordContext {
    const journal::SessionRecord* record = nullptr;
    const engine::Plan* plan = nullptr;
    const station::Station* station = nullptr;  // parsed from the record's snapshot
    std::vector<journal::JournalReading> readings;
    std::vector<analysis::Flag> flags;
    // The static records' chunks (issue 27): the longest segment is analysed for the Allan
    // deviation, with the station's gyro.counts_per_deg.
    std::vector<journal::StaticChunkRecord> static_chunks;
    report::CertificateStatus status;  // a draft unless issued
    bool virtual_clock = false;
    double station_time_s = 0.0;
};

// The record's laboratory (its snapshot, parsed under the name it was read from); nullopt when
// the session was started without one. Throws InputError when the snapshot does not parse.
std::optional<station::Laboratory> laboratory_of(const journal::SessionRecord& record);

// The overrides as the record keeps them (a JSON array of {what, reason, by}), and back.
std::string overrides_text(const std::vector<report::OverrideRecord>& overrides);
std::vector<report::OverrideRecord> parse_overrides(const std::string& text);

// The longest segment of the session's first static record, as the Allan analysis takes it
// (issue 27; a resumed record is a new segment, docs/procedures.md), with the station's nominal
// gyro.counts_per_deg as K; null without a record of 3 samples or without that key (then no
// Allan result is stated). `gyrocal run` and the journal's sessions share it.
std::shared_ptr<const metrology::StaticRecord> static_record_of(
    const std::vector<journal::StaticChunkRecord>& chunks, const station::Station* station);

// make_outputs over the record. Throws InputError as make_outputs does.
Result<Outputs> outputs_from_record(const RecordContext& context);

}  // namespace gyrocal::session
