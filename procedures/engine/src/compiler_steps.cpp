// The procedure compiler's steps: move, zero, sample, run, set_pointing (the class is
// compiler_impl.hpp; files, includes and loops compiler.cpp).
#include "compiler_impl.hpp"

namespace gyrocal::engine::detail {

void Compiler::step(const FileInfo& f, const Scope& scope, const std::string& name,
                    const YAML::Node& key, const YAML::Node& body, const std::string& field) {
    const SourceLocation loc = where(f, key);
    if (name == "move_to" || name == "move_by") {
        move(f, scope, name == "move_to", loc, body, field);
    } else if (name == "zero") {
        zero(f, scope, loc, body, field);
    } else if (name == "settle" || name == "dwell") {
        const auto t = quantity(f, scope, body, field, kTime);
        if (t && t->value < 0.0) {
            error(f, body, field, "a time cannot be negative");
        } else if (t && step_time(f, body, field, t->value, name)) {
            since_zero_s_ += t->value;
            if (name == "settle") {
                push(Settle{t->value}, loc, field);
            } else {
                push(Dwell{t->value}, loc, field);
            }
        }
    } else if (name == "sample") {
        sample(f, scope, loc, body, field);
    } else if (name == "static_record") {
        static_record(f, scope, loc, body, field);
    } else if (name == "repeat" || name == "for_each") {
        loop(f, scope, name == "repeat", key, body, field);
    } else if (name == "run") {
        run(f, scope, loc, body, field);
    } else if (name == "include") {
        include(f, scope, key, body, field);
    } else if (name == "set_pointing") {
        if (const auto p = pointing(f, scope, body, field)) {
            set_pointing(f, key, field, *p, loc);
        }
    } else if (name == "prompt") {
        if (!body.IsScalar() || body.Scalar().empty()) {
            error(f, body, field, "expected the text to show the operator");
        } else {
            push(Prompt{body.Scalar()}, loc, field);
        }
    } else if (name == "check_environment") {
        check_environment(f, scope, loc, body, field);
    } else if (name == "earth_rate_compensation") {
        if (in_run_) {
            error(f, body, field,
                  "the Earth-rate compensation is set between runs (before 7.3 and after a "
                  "re-pointing), not inside one");
        } else if (!(body.IsNull() || (body.IsMap() && body.size() == 0))) {
            error(f, body, field, "expected {} (the pointing is the one in effect)");
        } else {
            push(EarthRateCompensation{pointing_, limits_.earth_rate_compensation ==
                                                      StationLimits::Compensation::operator_set},
                 loc, field);
        }
    }
}

void Compiler::set_pointing(const FileInfo& f, const YAML::Node& node, const std::string& field,
                            Pointing p, SourceLocation loc) {
    if (in_run_) {
        error(f, node, field,
              "the pointing cannot change inside a run: a resumed run restores the pointing "
              "it started with; put set_pointing before the run");
        return;
    }
    pointing_ = p;
    push(SetPointing{p, limits_.motorised_pointing}, std::move(loc), field);
}

void Compiler::move(const FileInfo& f, const Scope& scope, bool absolute, SourceLocation loc,
                    const YAML::Node& body, const std::string& field) {
    if (!check_map(f, body, field, {"angle", "rate", "max_time"})) {
        return;
    }
    std::optional<Quantity> angle;
    std::optional<double> r;
    std::optional<Quantity> max_time;
    if (require(f, body, field, "angle")) {
        angle = quantity(f, scope, body["angle"], field + ".angle", kAngle);
    }
    if (require(f, body, field, "rate")) {
        r = rate(f, scope, body["rate"], field + ".rate");
    }
    if (body["max_time"]) {
        max_time = quantity(f, scope, body["max_time"], field + ".max_time", kTime);
        if (max_time &&
            !step_time(f, body["max_time"], field + ".max_time", max_time->value, "max_time")) {
            max_time.reset();
        }
    }
    if (angle && std::abs(angle->value) > limits_.max_angle_deg + kEpsilon) {
        error(f, body["angle"], field + ".angle",
              format_quantity(*angle) + " is beyond the turntable's range of ±" +
                  format_number(limits_.max_angle_deg) + " deg" + (absolute ? "" : " in one move"));
        angle.reset();
    }
    if (!angle || !r) {
        return;
    }
    const double target = absolute ? angle->value : position_deg_ + angle->value;
    const double t = move_time_s(std::abs(target - position_deg_), *r, limits_.accel_deg_s2);
    if (!step_time(f, body, field, t, "the move takes")) {
        return;
    }
    if (max_time && t > max_time->value + kEpsilon) {
        error(f, body["max_time"], field + ".max_time",
              "the station cannot meet this bound: the move takes " + format_number(t) + " s at " +
                  format_number(*r) + " deg/s with " + format_number(limits_.accel_deg_s2) +
                  " deg/s^2, beyond " + format_number(max_time->value) + " s");
    }
    position_deg_ = target;
    since_zero_s_ += t;
    last_rate_ = *r;
    std::optional<double> bound;
    if (max_time) {
        bound = max_time->value;
    }
    if (absolute) {
        push(MoveTo{angle->value, *r, bound}, std::move(loc), field);
    } else {
        push(MoveBy{angle->value, *r, bound}, std::move(loc), field);
    }
}

void Compiler::zero(const FileInfo& f, const Scope& scope, SourceLocation loc,
                    const YAML::Node& body, const std::string& field) {
    Zero z;
    const auto one = [&](const YAML::Node& n) {
        const auto w = word(f, scope, n, field, {"turntable", "gyro"});
        if (w == "turntable") {
            z.turntable = true;
        } else if (w == "gyro") {
            z.gyro = true;
        }
    };
    if (body.IsSequence()) {
        if (!visit(f, body, field, body.size())) {
            return;
        }
        for (const auto& n : body) {
            one(n);
        }
    } else {
        one(body);
    }
    if (!z.turntable && !z.gyro) {
        return;
    }
    if (z.turntable) {
        position_deg_ = 0.0;
    }
    since_zero_s_ = 0.0;
    push(z, std::move(loc), field);
}

void Compiler::sample(const FileInfo& f, const Scope& scope, SourceLocation loc,
                      const YAML::Node& body, const std::string& field) {
    if (!check_map(f, body, field, {"item", "point", "average", "max_delay"})) {
        return;
    }
    std::optional<std::string> item;
    if (require(f, body, field, "item")) {
        item = word(f, scope, body["item"], field + ".item", {"K", "Bs", "E"});
    }
    std::optional<Quantity> point;
    if (body["point"]) {
        point = quantity(f, scope, body["point"], field + ".point", kAngle);
    }
    Sample s;
    if (body["average"]) {
        const auto a = quantity(f, scope, body["average"], field + ".average", kTime);
        if (a && a->value < 0.0) {
            error(f, body["average"], field + ".average", "a time cannot be negative");
        } else if (a && step_time(f, body["average"], field + ".average", a->value, "average")) {
            s.average_s = a->value;
        }
    }
    if (body["max_delay"]) {
        if (const auto d = quantity(f, scope, body["max_delay"], field + ".max_delay", kTime);
            d && step_time(f, body["max_delay"], field + ".max_delay", d->value, "max_delay")) {
            s.max_delay_s = d->value;
            // One bound for the runner's flags and the analysis's (docs/metrology.md "Read delay").
            if (limits_.max_read_delay_s &&
                std::abs(d->value - *limits_.max_read_delay_s) > kEpsilon &&
                warned_delay_.insert(d->value).second) {
                warning(f, body["max_delay"], field + ".max_delay",
                        "max_delay " + format_number(d->value) +
                            " s differs from the station's procedure.max_read_delay_s " +
                            format_number(*limits_.max_read_delay_s) +
                            " s, by which the analysis and results.json flag late "
                            "readings and the budget bounds the drift");
            }
        }
    }
    if (!in_run_) {
        error(loc, field,
              "a sample must be inside a run (the checkpoint unit every reading belongs to)");
    }
    if (!item) {
        return;
    }
    s.labels.item = *item == "K" ? Item::K : *item == "Bs" ? Item::Bs : Item::E;
    s.labels.pointing = pointing_;
    if (s.labels.item != Item::Bs) {
        if (!body["point"]) {
            error(f, body, field, "missing key 'point' (a " + *item + " reading needs it)");
            return;
        }
        if (!point) {
            return;
        }
        if (s.labels.item == Item::K && point->value == 0.0) {
            error(f, body["point"], field + ".point", "a K run needs θ ≠ 0 (K = C/θ)");
            return;
        }
        if (!last_rate_) {
            error(loc, field, "a " + *item + " reading needs a move before it in its run");
            return;
        }
        s.labels.point_deg = point->value;
        s.labels.rate_deg_s = *last_rate_;
        if (s.labels.item == Item::E) {
            s.labels.repeat = repeat_label();
        }
    }
    // One convention with the runner and the analysis (docs/metrology.md "Read delay"): a reading's
    // time is the mean of its latch times, estimated here as the window's middle (half a
    // trigger spacing later than the runner's mean, never earlier).
    const double reading_s = since_zero_s_ + s.average_s / 2.0;
    since_zero_s_ += s.average_s;
    if (s.max_delay_s && reading_s > *s.max_delay_s + kEpsilon) {
        warning(
            f, body["max_delay"], field + ".max_delay",
            "the " + std::string{to_string(s.labels.item)} + " reading" +
                (s.labels.point_deg ? " at " + format_number(*s.labels.point_deg) + " deg" : "") +
                (s.labels.rate_deg_s ? " (" + format_number(*s.labels.rate_deg_s) + " deg/s)"
                                     : "") +
                " comes about " + format_number(std::round(reading_s * 10.0) / 10.0) +
                " s after the run's zero, beyond max_delay " + format_number(*s.max_delay_s) +
                " s: the runner will flag it");
    }
    if (in_run_) {
        out_.plan.runs.back().readings += 1;
        if (!run_rate_ && s.labels.rate_deg_s) {
            run_rate_ = s.labels.rate_deg_s;
        }
    }
    push(s, std::move(loc), field);
}

// Issue 27 item 1: `static_record: { duration: 2 h, rate_hz: 100 }`, the gyro's stream at rest.
void Compiler::static_record(const FileInfo& f, const Scope& scope, SourceLocation loc,
                             const YAML::Node& body, const std::string& field) {
    if (!check_map(f, body, field, {"duration", "rate_hz"})) {
        return;
    }
    std::optional<double> duration;
    std::optional<double> rate_hz;
    if (require(f, body, field, "duration")) {
        if (const auto d = quantity(f, scope, body["duration"], field + ".duration", kTime)) {
            if (!(d->value > 0.0)) {
                error(f, body["duration"], field + ".duration",
                      "a static record needs a duration > 0");
            } else if (step_time(f, body["duration"], field + ".duration", d->value,
                                 "static_record")) {
                duration = d->value;
            }
        }
    }
    if (require(f, body, field, "rate_hz")) {
        // A number (a parameter or an expression of them); a whole rate: the serial DAQ
        // streams at 1 to 65535 Hz, the sim's ticks are n / rate.
        if (const auto v = quantity(f, scope, body["rate_hz"], field + ".rate_hz", kNumber)) {
            if (!(v->value >= 1.0) || v->value > 10000.0 || v->value != std::floor(v->value)) {
                error(f, body["rate_hz"], field + ".rate_hz",
                      "expected a whole rate in Hz from 1 to 10000");
            } else {
                rate_hz = v->value;
            }
        }
    }
    if (!in_run_) {
        error(loc, field,
              "a static_record must be inside a run (its run is the checkpoint; its chunks are "
              "journalled as they come)");
        return;
    }
    if (!duration || !rate_hz) {
        return;
    }
    since_zero_s_ += *duration;
    push(StaticRecord{*duration, *rate_hz, out_.plan.static_records++}, std::move(loc), field);
}

void Compiler::run(const FileInfo& f, const Scope& scope, SourceLocation loc,
                   const YAML::Node& body, const std::string& field) {
    if (in_run_) {
        error(loc, field, "a run cannot contain another run");
        steps(f, scope, body, field);
        return;
    }
    Run r;
    r.index = out_.plan.runs.size();
    r.where = loc;
    r.spec_clause = f.clause;
    r.first_op = out_.plan.ops.size();
    r.pointing = pointing_;
    out_.plan.runs.push_back(r);
    in_run_ = true;
    since_zero_s_ = 0.0;
    last_rate_.reset();
    run_rate_.reset();
    steps(f, scope, body, field);
    in_run_ = false;
    Run& done = out_.plan.runs.back();
    done.end_op = out_.plan.ops.size();
    std::string key = f.clause;
    if (run_rate_) {
        key += "/rate=" + format_number(*run_rate_);
    }
    key += "/pointing=" + std::string{to_string(done.pointing)};
    key += "/repeat=" + std::to_string(repeat_label());
    for (const auto& b : scope.bindings) {
        if (!b.is_repeat && b.name != "rate" && b.name != "pointing" && b.name != "repeat") {
            key += "/" + b.name + "=" + b.text;
        }
    }
    done.key = key;
    plan_memory(done.where, field, bytes_of(done));
}

}  // namespace gyrocal::engine::detail
