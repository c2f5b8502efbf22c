// The full clause 7 campaign (procedures/clause7/full.yaml) on the simulated station in
// virtual time, by runner::Runner, measured in one run (issue 5, "A benchmark"):
//   (a) station time ÷ wall time, in-process (the sim-* devices) and over the drivers' real
//       protocols (Modbus TCP turntable, CAN socketpair gyro, host trigger: see
//       tests/support/campaign.hpp); target ≥ 5,000× over real protocols;
//   (b) the campaign's station time ÷ the spec's minimum; target ≤ 1.10. The minimum is
//       summed here from the compiled plan, independently of the runner: every mandated move
//       as a trapezoid at the station's acceleration and the commanded rate (capped at the
//       table's maximum; the returns to 0° at the maximum rate included), every re-pointing
//       of the axis at the station's pointing time, the rests and the warm-up (dwell), the
//       settles and the readings' averaging windows. Prompts and checks take no time.
//
//   bench_campaign [PROCEDURE]   (default procedures/clause7/full.yaml)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>

#include "campaign.hpp"

namespace {

using namespace gyrocal;

struct Minimum {
    double motion_s = 0.0;    // moves, returns to 0° included
    double pointing_s = 0.0;  // re-pointing the axis
    double rest_s = 0.0;      // dwell: rests and warm-up
    double settle_s = 0.0;
    double reading_s = 0.0;  // averaging windows
    double total() const { return motion_s + pointing_s + rest_s + settle_s + reading_s; }
};

// Accelerate at a, cruise at v, brake at a; a triangle when v is never reached.
double trapezoid_s(double distance_deg, double v, double a) {
    const double d = std::abs(distance_deg);
    if (d == 0.0) {
        return 0.0;
    }
    const double ramp_deg = v * v / a;  // accelerating plus braking
    return d >= ramp_deg ? 2.0 * v / a + (d - ramp_deg) / v : 2.0 * std::sqrt(d / a);
}

Minimum spec_minimum(const engine::Plan& plan, const engine::StationLimits& limits) {
    Minimum m;
    double position = 0.0;
    Pointing pointing = limits.initial_pointing;
    for (const engine::Op& op : plan.ops) {
        if (const auto* to = std::get_if<engine::MoveTo>(&op.kind)) {
            m.motion_s +=
                trapezoid_s(to->angle_deg - position,
                            std::min(to->rate_deg_s, limits.max_rate_deg_s), limits.accel_deg_s2);
            position = to->angle_deg;
        } else if (const auto* by = std::get_if<engine::MoveBy>(&op.kind)) {
            m.motion_s +=
                trapezoid_s(by->delta_deg, std::min(by->rate_deg_s, limits.max_rate_deg_s),
                            limits.accel_deg_s2);
            position += by->delta_deg;
        } else if (const auto* z = std::get_if<engine::Zero>(&op.kind)) {
            if (z->turntable) {
                position = 0.0;  // angles count from the zero
            }
        } else if (const auto* p = std::get_if<engine::SetPointing>(&op.kind)) {
            if (p->pointing != pointing) {
                m.pointing_s += limits.pointing_time_s;
                pointing = p->pointing;
            }
        } else if (const auto* d = std::get_if<engine::Dwell>(&op.kind)) {
            m.rest_s += d->duration_s;
        } else if (const auto* s = std::get_if<engine::Settle>(&op.kind)) {
            m.settle_s += s->duration_s;
        } else if (const auto* r = std::get_if<engine::Sample>(&op.kind)) {
            m.reading_s += r->average_s;
        }
    }
    return m;
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path procedure =
        argc > 1 ? std::filesystem::path{argv[1]}
                 : test::source_dir() / "procedures/clause7/full.yaml";
    try {
        const auto station_file = test::source_dir() / "config/sim.yaml";
        const engine::StationLimits limits = station::load_station(station_file).limits;
        const engine::Plan plan = test::compile_or_throw(procedure, limits);
        const Minimum minimum = spec_minimum(plan, limits);
        const std::vector<double> durations = engine::op_durations_s(plan, limits);
        const double dry_run = std::accumulate(durations.begin(), durations.end(), 0.0);

        std::printf("campaign %s: %zu runs, %zu readings, %zu operations\n", plan.procedure.c_str(),
                    plan.runs.size(), plan.readings, plan.ops.size());
        std::printf(
            "spec minimum %.1f s (%.2f h): motion %.1f s, re-pointing %.1f s, rests and "
            "warm-up %.1f s, settle %.1f s, readings %.1f s (the dry run's estimate: "
            "%.1f s)\n",
            minimum.total(), minimum.total() / 3600.0, minimum.motion_s, minimum.pointing_s,
            minimum.rest_s, minimum.settle_s, minimum.reading_s, dry_run);

        bool ok = true;
        for (const auto path : {test::CampaignPath::in_process, test::CampaignPath::protocols}) {
            const test::CampaignOutcome o = test::run_campaign(procedure, path);
            if (o.error) {
                std::fprintf(stderr, "%s: %s\n", test::to_string(path),
                             o.error->describe().c_str());
                ok = false;
                continue;
            }
            std::printf(
                "%-10s station %.1f s in %.3f s wall: %.0fx real time; station / spec "
                "minimum %.4f; %zu readings\n",
                test::to_string(path), o.station_s, o.wall_s, o.station_s / o.wall_s,
                o.station_s / minimum.total(), o.readings.size());
            // Where the difference goes: a reading's window is waited out whole (its last
            // slot too, so readings come at the procedure's interval), and each wait for the
            // table ends at most one status poll after it is in position: the rest is polls
            // and rounding.
            std::printf("%-10s station - minimum = %+.3f s (polls, rounding)\n", "",
                        o.station_s - minimum.total());
        }
        std::printf("targets: >= 5000x over real protocols, station / minimum <= 1.10\n");
        return ok ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_campaign: %s\n", e.what());
        return 1;
    }
}
