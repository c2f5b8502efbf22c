#pragma once
// The start policy (docs/control-api.md "Control API", `start`; issue 29): whether a start request may run
// on a station, and what the journal records of it. A pure function of the request, the
// station as checked and compiled, the laboratory and the date: no socket, no journal, no
// session, so each rule is unit-tested by itself (tests/unit/daemon/start_policy_test.cpp).
//
// The rules, in the order they are applied:
//   - an unattended session cannot need an operator (a prompt, an operator-set compensation,
//     a pointing the table cannot make itself);
//   - a standard past its due date (17025 6.4.7) refuses the start, unless the request gives
//     an override reason: then each overdue standard is an override, journalled and printed on
//     the certificate with the reason and the operator.
// The station's existence, its one-session rule and the procedure's path are the caller's
// (they need the live stations and the procedures folder).

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "gyrocal/control/request.hpp"
#include "gyrocal/control/wire.hpp"
#include "gyrocal/engine/plan.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/report/certificate_data.hpp"
#include "gyrocal/station/laboratory.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::daemon {

// Why a start is refused: the control API's error code and the message the operator reads.
struct StartRefusal {
    control::ErrorCode code;
    std::string message;
};

// What the start verb hands the policy: the station read and checked whole now, the plan
// compiled against its limits, and the procedure as resolved and snapshotted.
struct StartCandidate {
    std::string station_name;
    std::filesystem::path station_file;
    const station::Station& station;
    const engine::Plan& plan;
    std::filesystem::path procedure_file;
    std::string procedure_text;  // session::procedure_text(plan): what the journal snapshots
};

// An accepted start: the session's record (every field but `id`, which the caller draws),
// the overrides given, and the journal events of the start in order (the start, then one per
// override), each as (kind, reason).
struct StartPlan {
    journal::SessionRecord record;
    std::vector<report::OverrideRecord> overrides;
    std::vector<std::pair<journal::EventKind, std::string>> events;
};

// `today` is the UTC date, YYYY-MM-DD, against which the standards' due dates are checked.
std::variant<StartPlan, StartRefusal> plan_start(
    const control::StartRequest& request, const StartCandidate& candidate,
    const std::optional<station::Laboratory>& laboratory, const std::string& today);

// The first op that needs somebody at the station ("file:line: prompt …"), or nothing.
std::optional<std::string> needs_operator(const engine::Plan& plan);

// The request's procedure: a relative path inside `dir` with no "..", ".yaml" optional; the
// file must exist (a refusal names the folder).
std::variant<std::filesystem::path, StartRefusal> resolve_procedure(
    const std::filesystem::path& dir, const std::string& procedure);

}  // namespace gyrocal::daemon
