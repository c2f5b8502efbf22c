#pragma once
// The daemon's /metrics page (docs/console.md "Metrics"; issue 13), made from values the daemon
// already has: the bodies of its `status` and `list` replies and the journal's commit histogram. A
// pure function of its input, so a test renders any state without a daemon.
//
// Any JSON is taken: a field missing or of another type leaves out the samples it would make
// (a session without an id, a device without a role), never an exception; only running out of
// memory throws (std::bad_alloc). Any thread; the daemon calls it on its loop.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "gyrocal/journal/latency_histogram.hpp"

namespace gyrocal::metrics {

// nlohmann::ordered_json is the daemon's Json (control/wire.hpp); an nlohmann::json converts.
using Json = nlohmann::ordered_json;

struct MetricsInput {
    std::string version;                 // the daemon's release, "0.3.0"
    std::optional<double> start_time_s;  // when the daemon started, Unix seconds (UTC)
    Json live_sessions = Json::array();  // `status` without a session: its `sessions`, [STATUS]
    Json sessions = Json::array();       // `list`: its `sessions`, every session in the journal
    Json stations = Json::array();       // `list`: its `stations`
    journal::LatencyHistogram::Snapshot commit_latency;  // Journal::commit_latency()
};

// The page, Prometheus text format 0.0.4 (Content-Type: text/plain; version=0.0.4;
// charset=utf-8).
std::string render_metrics(const MetricsInput& input);

}  // namespace gyrocal::metrics
