#include "gyrocal/engine/plan.hpp"

#include "gyrocal/engine/quantity.hpp"

namespace gyrocal::engine {

namespace {

std::string bound(const std::optional<double>& max_time_s) {
    return max_time_s ? " (max " + format_number(*max_time_s) + " s)" : "";
}

struct Describe {
    std::string operator()(const MoveTo& m) const {
        return "move_to " + format_number(m.angle_deg) + " deg at " + format_number(m.rate_deg_s) +
               " deg/s" + bound(m.max_time_s);
    }
    std::string operator()(const MoveBy& m) const {
        return "move_by " + format_number(m.delta_deg) + " deg at " + format_number(m.rate_deg_s) +
               " deg/s" + bound(m.max_time_s);
    }
    std::string operator()(const Zero& z) const {
        return std::string{"zero"} + (z.turntable ? " turntable" : "") + (z.gyro ? " gyro" : "");
    }
    std::string operator()(const Settle& s) const {
        return "settle " + format_number(s.duration_s) + " s";
    }
    std::string operator()(const Dwell& d) const {
        return "dwell " + format_number(d.duration_s) + " s";
    }
    std::string operator()(const Sample& s) const {
        std::string out = "sample " + std::string{to_string(s.labels.item)};
        if (s.labels.point_deg) {
            out += " at " + format_number(*s.labels.point_deg) + " deg";
        }
        if (s.labels.rate_deg_s) {
            out += ", rate " + format_number(*s.labels.rate_deg_s) + " deg/s";
        }
        out += ", pointing " + std::string{to_string(s.labels.pointing)};
        if (s.labels.repeat) {
            out += ", repeat " + std::to_string(*s.labels.repeat);
        }
        out += ", average " + format_number(s.average_s) + " s";
        if (s.max_delay_s) {
            out += ", within " + format_number(*s.max_delay_s) + " s of the zero";
        }
        return out;
    }
    std::string operator()(const SetPointing& p) const {
        return "set_pointing " + std::string{to_string(p.pointing)} +
               (p.motorised ? "" : " (operator)");
    }
    std::string operator()(const Prompt& p) const { return "prompt \"" + p.text + "\""; }
    std::string operator()(const EarthRateCompensation& c) const {
        return "earth_rate_compensation for pointing " + std::string{to_string(c.pointing)} +
               (c.operator_set ? " (operator)" : "");
    }
    std::string operator()(const StaticRecord& r) const {
        return "static_record " + format_number(r.duration_s) + " s at " +
               format_number(r.rate_hz) + " Hz";
    }
    std::string operator()(const CheckEnvironment& c) const {
        std::string out = "check_environment";
        if (c.temperature_c) {
            out += " temperature " + format_number(c.temperature_c->low) + ".." +
                   format_number(c.temperature_c->high) + " degC";
        }
        if (c.max_temperature_drift_c_h) {
            out += " drift <= " + format_number(*c.max_temperature_drift_c_h) + " degC/h";
        }
        if (c.humidity_pct) {
            out += " humidity " + format_number(c.humidity_pct->low) + ".." +
                   format_number(c.humidity_pct->high) + " %";
        }
        return out;
    }
};

}  // namespace

std::string describe(const Op& op) {
    return std::visit(Describe{}, op.kind);
}

}  // namespace gyrocal::engine
