#include "gyrocal/engine/estimate.hpp"

#include <cmath>
#include <ostream>

#include "gyrocal/engine/quantity.hpp"

namespace gyrocal::engine {

double move_time_s(double distance_deg, double rate_deg_s, double accel_deg_s2) {
    const double d = std::abs(distance_deg);
    if (d == 0.0 || rate_deg_s <= 0.0 || accel_deg_s2 <= 0.0) {
        return 0.0;
    }
    if (d >= rate_deg_s * rate_deg_s / accel_deg_s2) {
        return d / rate_deg_s + rate_deg_s / accel_deg_s2;  // accelerate, cruise, decelerate
    }
    return 2.0 * std::sqrt(d / accel_deg_s2);  // triangle: the rate is never reached
}

double DryRun::advance(const Op& op) {
    const StationLimits& limits = *limits_;
    double t = 0.0;
    if (const auto* m = std::get_if<MoveTo>(&op.kind)) {
        t = move_time_s(m->angle_deg - position_deg_,
                        std::min(m->rate_deg_s, limits.max_rate_deg_s), limits.accel_deg_s2);
        position_deg_ = m->angle_deg;
    } else if (const auto* b = std::get_if<MoveBy>(&op.kind)) {
        t = move_time_s(b->delta_deg, std::min(b->rate_deg_s, limits.max_rate_deg_s),
                        limits.accel_deg_s2);
        position_deg_ += b->delta_deg;
    } else if (const auto* z = std::get_if<Zero>(&op.kind)) {
        if (z->turntable) {
            position_deg_ = 0.0;
        }
    } else if (const auto* s = std::get_if<Settle>(&op.kind)) {
        t = s->duration_s;
    } else if (const auto* d = std::get_if<Dwell>(&op.kind)) {
        t = d->duration_s;
    } else if (const auto* r = std::get_if<Sample>(&op.kind)) {
        t = r->average_s;
    } else if (const auto* rec = std::get_if<StaticRecord>(&op.kind)) {
        t = rec->duration_s;
    } else if (const auto* p = std::get_if<SetPointing>(&op.kind)) {
        if (p->pointing != pointing_) {
            t = limits.pointing_time_s;
            pointing_ = p->pointing;
        }
    }
    return t;
}

std::vector<double> op_durations_s(const Plan& plan, const StationLimits& limits) {
    std::vector<double> out;
    out.reserve(plan.ops.size());
    DryRun dry(limits);
    for (const auto& op : plan.ops) {
        out.push_back(dry.advance(op));
    }
    return out;
}

double estimate_duration(const Plan& plan, const StationLimits& limits) {
    double total = 0.0;
    for (const double t : op_durations_s(plan, limits)) {
        total += t;
    }
    return total;
}

void write_plan_summary(std::ostream& out, const Plan& plan, const StationLimits& limits) {
    const auto durations = op_durations_s(plan, limits);
    out << "procedure " << plan.procedure;
    if (!plan.spec_clause.empty()) {
        out << " (clause " << plan.spec_clause << ")";
    }
    if (!plan.title.empty()) {
        out << ": " << plan.title;
    }
    out << "\n  " << plan.runs.size() << " runs, " << plan.readings << " readings, "
        << plan.ops.size() << " operations";
    if (!plan.reused.empty()) {
        out << ", " << plan.reused.size() << " runs reused from earlier in the session";
    }
    out << "\n  station: max rate " << format_number(limits.max_rate_deg_s) << " deg/s, accel "
        << format_number(limits.accel_deg_s2) << " deg/s^2, pointing "
        << (limits.motorised_pointing ? "motorised" : "by the operator") << " ("
        << format_number(limits.pointing_time_s) << " s)\n\n";
    double elapsed = 0.0;
    std::size_t i = 0;
    while (i < plan.ops.size()) {
        const Op& op = plan.ops[i];
        if (op.run == kNoRun) {
            out << "  " << format_number(std::round(elapsed)) << " s  " << describe(op) << "  ["
                << op.where.describe() << "]\n";
            elapsed += durations[i];
            ++i;
            continue;
        }
        const Run& run = plan.runs[op.run];
        double t = 0.0;
        for (std::size_t j = run.first_op; j < run.end_op; ++j) {
            t += durations[j];
        }
        out << "  " << format_number(std::round(elapsed)) << " s  run " << run.index + 1 << "  "
            << run.key << "  " << run.readings << " reading" << (run.readings == 1 ? "" : "s")
            << ", " << format_number(std::round(t * 10.0) / 10.0) << " s\n";
        elapsed += t;
        i = std::max(run.end_op, i + 1);
    }
    for (const auto& r : plan.reused) {
        out << "  reused: " << r.key << "  [" << r.where.describe() << "]\n";
    }
    out << "\nanalysis:";
    for (const auto item : plan.analysis) {
        out << " " << to_string(item);
    }
    out << (plan.analysis.empty() ? " none" : "") << "\nestimated_duration_s "
        << format_number(std::round(estimate_duration(plan, limits) * 10.0) / 10.0) << "\n";
}

}  // namespace gyrocal::engine
