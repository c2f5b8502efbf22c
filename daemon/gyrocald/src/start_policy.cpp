#include "gyrocal/daemon/start_policy.hpp"

#include <algorithm>

#include "gyrocal/api/sha256.hpp"
#include "gyrocal/session/record_outputs.hpp"

namespace gyrocal::daemon {

using control::ErrorCode;

std::optional<std::string> needs_operator(const engine::Plan& plan) {
    for (const auto& op : plan.ops) {
        const auto* compensation = std::get_if<engine::EarthRateCompensation>(&op.kind);
        if (std::holds_alternative<engine::Prompt>(op.kind) ||
            (compensation != nullptr && compensation->operator_set) ||
            (std::holds_alternative<engine::SetPointing>(op.kind) &&
             !std::get<engine::SetPointing>(op.kind).motorised)) {
            return op.where.describe() + ": " + engine::describe(op);
        }
    }
    return std::nullopt;
}

std::variant<StartPlan, StartRefusal> plan_start(
    const control::StartRequest& r, const StartCandidate& c,
    const std::optional<station::Laboratory>& laboratory, const std::string& today) {
    if (r.unattended) {
        if (const auto why = needs_operator(c.plan)) {
            return StartRefusal{ErrorCode::invalid_state,
                                "an unattended session cannot need an operator, but " + *why +
                                    (c.station.limits.motorised_pointing
                                         ? ""
                                         : " (the table cannot point its own axis)")};
        }
    }
    // Issue 27: a static record is analysed with the station's nominal K (x = counts / K); a
    // station without gyro.counts_per_deg would record two hours for an Allan deviation that
    // can never be stated, so it is refused before it starts, in plain words.
    if (c.plan.static_records > 0 && !c.station.inputs.counts_per_deg) {
        return StartRefusal{ErrorCode::invalid_state,
                            "station " + c.station_name +
                                ": the procedure records the gyro at "
                                "rest for an Allan deviation, which needs the gyro's nominal scale "
                                "factor: set gyro.counts_per_deg (counts per degree) in " +
                                c.station_file.string()};
    }
    // A standard past its due date stops the session before it starts, unless the operator
    // overrides it with a reason, which is journalled and printed on the certificate.
    StartPlan plan;
    std::string overdue;
    for (const auto& d : station::standards_due(c.station.standards, today)) {
        overdue += (overdue.empty() ? "" : "; ") + station::describe_due(d);
        if (r.override_reason) {
            plan.overrides.push_back(
                {station::describe_due(d), *r.override_reason, r.operator_name});
        }
    }
    if (!overdue.empty() && !r.override_reason) {
        return StartRefusal{ErrorCode::invalid_state,
                            "station " + c.station_name + ": " + overdue +
                                ": a standard past its due date is refused (the field override "
                                "gives the reason to run it anyway)"};
    }
    journal::SessionRecord& rec = plan.record;
    rec.instrument_manufacturer = r.manufacturer;
    rec.customer_name = r.customer;
    rec.customer_address = r.customer_address;
    rec.language = r.language;
    rec.overrides = session::overrides_text(plan.overrides);
    if (laboratory) {
        rec.laboratory_file = laboratory->file;
        rec.laboratory_snapshot = laboratory->text;
    }
    rec.state = journal::SessionState::running;
    rec.station_file = c.station_file.string();
    rec.station_snapshot = c.station.text;  // exactly the text checked
    rec.station_sha256 = c.station.sha256;
    rec.procedure_file = std::filesystem::absolute(c.procedure_file).lexically_normal().string();
    rec.procedure_snapshot = c.procedure_text;
    rec.procedure_sha256 = sha256_hex(rec.procedure_snapshot);
    rec.instrument_model = r.instrument_model;
    rec.instrument_serial = r.instrument_serial;
    rec.operator_name = r.operator_name;
    rec.unattended = r.unattended;
    plan.events.emplace_back(journal::EventKind::start,
                             "operator " + r.operator_name + ": " + r.procedure + " on " +
                                 c.station_name + " for " + r.instrument_model + " " +
                                 r.instrument_serial + (r.unattended ? " (unattended)" : ""));
    for (const auto& o : plan.overrides) {
        plan.events.emplace_back(journal::EventKind::override,
                                 o.what + ": overridden by " + o.by + ": " + o.reason);
    }
    return plan;
}

std::variant<std::filesystem::path, StartRefusal> resolve_procedure(
    const std::filesystem::path& dir, const std::string& procedure) {
    const std::filesystem::path rel{procedure};
    if (rel.is_absolute() ||
        std::any_of(rel.begin(), rel.end(), [](const auto& part) { return part == ".."; })) {
        return StartRefusal{ErrorCode::bad_request,
                            "procedure: '" + procedure +
                                "' must be a path inside the procedures folder " + dir.string()};
    }
    std::filesystem::path file = dir / rel;
    if (!std::filesystem::exists(file) && file.extension() != ".yaml") {
        file += ".yaml";
    }
    if (!std::filesystem::is_regular_file(file)) {
        return StartRefusal{ErrorCode::not_found,
                            "procedure: no file '" + procedure + "' in " + dir.string()};
    }
    return file;
}

}  // namespace gyrocal::daemon
