#include "gyrocal/session/record_outputs.hpp"

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>

namespace gyrocal::session {

std::optional<station::Laboratory> laboratory_of(const journal::SessionRecord& record) {
    if (record.laboratory_snapshot.empty()) {
        return std::nullopt;
    }
    return station::parse_laboratory(record.laboratory_snapshot, record.laboratory_file);
}

std::string overrides_text(const std::vector<report::OverrideRecord>& overrides) {
    if (overrides.empty()) {
        return {};
    }
    nlohmann::json a = nlohmann::json::array();
    for (const auto& o : overrides) {
        a.push_back({{"what", o.what}, {"reason", o.reason}, {"by", o.by}});
    }
    return a.dump();
}

std::vector<report::OverrideRecord> parse_overrides(const std::string& text) {
    std::vector<report::OverrideRecord> out;
    if (text.empty()) {
        return out;
    }
    // Our own text, written at start; anything else (a hand-edited journal) is shown as it is.
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (!j.is_array()) {
        out.push_back({"(unreadable override record)", text, ""});
        return out;
    }
    for (const auto& o : j) {
        if (o.is_object()) {
            out.push_back({o.value("what", ""), o.value("reason", ""), o.value("by", "")});
        }
    }
    return out;
}

std::shared_ptr<const metrology::StaticRecord> static_record_of(
    const std::vector<journal::StaticChunkRecord>& chunks, const station::Station* station) {
    if (chunks.empty() || station == nullptr || !station->inputs.counts_per_deg) {
        return nullptr;
    }
    const auto segments = journal::join_static_chunks(chunks);
    if (!segments) {
        return nullptr;
    }
    const auto longest = journal::longest_segment(segments.value());
    if (!longest || longest->counts.size() < 3 || !(longest->rate_hz > 0.0)) {
        return nullptr;
    }
    auto record = std::make_shared<metrology::StaticRecord>();
    record->tau0_s = 1.0 / longest->rate_hz;
    record->counts.assign(longest->counts.begin(), longest->counts.end());
    record->counts_per_deg = *station->inputs.counts_per_deg;
    return record;
}

Result<Outputs> outputs_from_record(const RecordContext& c) {
    const journal::SessionRecord& r = *c.record;
    OutputsInput in;
    in.plan = c.plan;
    in.station = c.station;
    in.procedure_text = r.procedure_snapshot;
    in.identity = {r.id, r.instrument_model, r.instrument_serial, r.operator_name,
                   c.status.issued ? c.status.issue_date : r.created_at.substr(0, 10)};
    std::string first;
    std::string last;
    for (const auto& x : c.readings) {
        in.readings.push_back(x.reading);
        if (x.temperature_c && x.humidity_pct) {
            in.conditions.add(*x.temperature_c, *x.humidity_pct);
        }
        // The calibration's dates: those of the first and the last reading (UTC).
        const std::string day = x.host_time.substr(0, 10);
        if (!day.empty()) {
            first = first.empty() ? day : std::min(first, day);
            last = std::max(last, day);
        }
    }
    in.flags = c.flags;
    in.static_record = static_record_of(c.static_chunks, c.station);
    in.virtual_clock = c.virtual_clock;
    in.station_time_s = c.station_time_s;
    const auto lab = laboratory_of(r);
    CertificateContext& cc = in.certificate;
    cc.language = report::parse_language(r.language).value_or(report::Language::zh_en);
    cc.laboratory = lab ? &*lab : nullptr;
    cc.customer = {r.customer_name, r.customer_address};
    cc.instrument_manufacturer = r.instrument_manufacturer;
    cc.overrides = parse_overrides(r.overrides);
    cc.status = c.status;
    cc.calibration_first = first;
    cc.calibration_last = last;
    // Issue 30 item 2: the key that signs this process's chain heads, the session's included.
    if (const auto key = journal::station_key()) {
        cc.station_key_fingerprint = key->fingerprint();
    }
    return make_outputs(in);
}

}  // namespace gyrocal::session
