#include "gyrocal/engine/compiler.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/engine/expression.hpp"
#include "gyrocal/engine/limits.hpp"

namespace gyrocal::engine {

namespace {

constexpr double kReferenceRateDegS = 60.0;  // SPEC 7.6 Decision: the reference rate
constexpr double kEpsilon = 1e-9;

const std::vector<std::string> kStepNames = {"move_to",
                                             "move_by",
                                             "zero",
                                             "settle",
                                             "dwell",
                                             "sample",
                                             "repeat",
                                             "for_each",
                                             "run",
                                             "include",
                                             "set_pointing",
                                             "prompt",
                                             "check_environment",
                                             "earth_rate_compensation"};

const std::vector<std::string> kPointingWords = {"up", "north", "south", "east", "west"};

std::string join(const std::vector<std::string>& words) {
    std::string out;
    for (const auto& w : words) {
        out += (out.empty() ? "" : ", ") + w;
    }
    return out;
}

// How to write a value of a dimension, for "a bare number needs its unit" messages.
std::string example_unit(Dimension d) {
    if (d == kRate) {
        return "deg/s";
    }
    if (d == kTime) {
        return "s";
    }
    if (d == kAngle) {
        return "deg";
    }
    if (d == kTemperature) {
        return "degC";
    }
    if (d == kTemperatureRate) {
        return "degC/h";
    }
    if (d == kPercent) {
        return "%";
    }
    return "";
}

struct Binding {
    std::string name;
    std::string text;
    bool is_repeat = false;  // the counter of a repeat: its value is the reading's repeat label
};

const std::vector<std::string> kNoLines;

struct FileInfo {
    std::string path;
    // The file's text by line, shared (Compiler::lines_), not copied for every message.
    const std::vector<std::string>* lines = &kNoLines;
    std::string clause;
};

struct Scope {
    std::map<std::string, Value, std::less<>> vars;
    std::vector<Binding> bindings;  // loop variables, outer first, for run keys
    // Parameters already reported as missing or bad: their uses are not reported again.
    std::set<std::string, std::less<>> poisoned;
};

struct Override {
    Value value;
    YAML::Node node;  // the override's value, for messages
    std::string file;
    bool used = false;
};

class Compiler {
  public:
    Compiler(const StationLimits& limits, CompileResult& out, const SourceReader* read)
        : limits_(limits),
          out_(out),
          read_(read),
          pointing_(limits.initial_pointing),
          dry_run_(limits) {}

    void compile_top(const std::filesystem::path& file) {
        out_.plan.source = file.string();
        std::map<std::string, Override> none;
        compile_file(file, none, true, SourceLocation{file.string(), 0, 0});
        if (!exhausted_) {  // a plan cut short would lack readings it was going to take
            check_analysis();
        }
        finalize();
    }

  private:
    // --- diagnostics -------------------------------------------------------------------

    SourceLocation where(const FileInfo& f, const YAML::Node& node,
                         std::size_t offset = std::string::npos) const {
        SourceLocation loc = yaml_location(f.path, node.Mark());
        if (offset != std::string::npos && loc.line > 0 && loc.column > 0) {
            // A quoted scalar's mark is at its opening quote.
            const auto line = static_cast<std::size_t>(loc.line - 1);
            const auto col = static_cast<std::size_t>(loc.column - 1);
            const std::vector<std::string>& lines = *f.lines;
            if (line < lines.size() && col < lines[line].size() &&
                (lines[line][col] == '"' || lines[line][col] == '\'')) {
                offset += 1;
            }
            loc.column += static_cast<int>(offset);
        }
        return loc;
    }

    void add(std::vector<Diagnostic>& list, SourceLocation loc, const std::string& field,
             const std::string& message) {
        Diagnostic d{std::move(loc), field, message};
        // A step inside a loop is compiled once per iteration: report each mistake once.
        if (seen_.insert(d.describe()).second) {
            list.push_back(std::move(d));
        }
    }
    void error(SourceLocation loc, const std::string& field, const std::string& message) {
        add(out_.errors, std::move(loc), field, message);
    }
    void error(const FileInfo& f, const YAML::Node& node, const std::string& field,
               const std::string& message, std::size_t offset = std::string::npos) {
        error(where(f, node, offset), field, message);
    }
    void warning(const FileInfo& f, const YAML::Node& node, const std::string& field,
                 const std::string& message) {
        add(out_.warnings, where(f, node), field, message);
    }

    // Checks a step's mapping: unknown and duplicate keys. False when it is not a mapping.
    bool check_map(const FileInfo& f, const YAML::Node& node, const std::string& field,
                   const std::vector<std::string>& allowed) {
        if (!node.IsMap()) {
            error(f, node, field, "expected a mapping with keys: " + join(allowed));
            return false;
        }
        if (!visit(f, node, field, node.size())) {
            return false;
        }
        std::set<std::string> seen;
        for (const auto& kv : node) {
            const std::string key = kv.first.Scalar();
            if (!seen.insert(key).second) {
                error(f, kv.first, field + "." + key, "duplicate key");
            } else if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
                error(f, kv.first, field + "." + key,
                      "unknown key '" + key + "' (expected: " + join(allowed) + ")");
            }
        }
        return true;
    }

    // --- budgets (limits.hpp, issue 14) ----------------------------------------------------
    // A budget refused stops the compile (exhausted_): what follows would only spend more.

    void exhaust(SourceLocation loc, const std::string& field, const std::string& message) {
        error(std::move(loc), field, message);
        exhausted_ = true;
    }

    // Counts `n` YAML nodes about to be visited at `node`; false once kMaxNodeVisits is
    // passed. Loops and includes visit their nodes again each time, so this bounds the work
    // of a loop that yields no operations (its steps are wrong) or walks a long list.
    bool visit(const FileInfo& f, const YAML::Node& node, const std::string& field,
               std::size_t n = 1) {
        if (exhausted_) {
            return false;
        }
        visits_ += n;
        if (visits_ > kMaxNodeVisits) {
            exhaust(where(f, node), field,
                    "compiling the procedure visits more than the limit of " +
                        std::to_string(kMaxNodeVisits) +
                        " YAML nodes (loops and includes count theirs each time)");
            return false;
        }
        return true;
    }

    // One step's time within kMaxStepTimeS (`dwell: 1e15 s` was accepted).
    bool step_time(const FileInfo& f, const YAML::Node& node, const std::string& field, double t_s,
                   const std::string& what) {
        if (t_s <= kMaxStepTimeS) {
            return true;
        }
        error(f, node, field,
              what + " " + format_number(t_s) + " s is longer than the limit of " +
                  format_number(kMaxStepTimeS) + " s (24 h) for one step");
        return false;
    }

    // Adds the memory of what was just added to the plan: the structures and the text they
    // hold (an op's file name and prompt; a run's key, which grows with the loop variables in
    // scope). A count of operations alone would let each carry a long prompt or key.
    bool plan_memory(SourceLocation loc, const std::string& field, std::size_t bytes) {
        if (exhausted_) {
            return false;
        }
        plan_bytes_ += bytes;
        if (plan_bytes_ > kMaxPlanBytes) {
            exhaust(std::move(loc), field,
                    "the plan would take more than the limit of " +
                        std::to_string(kMaxPlanBytes >> 20) + " MiB of memory");
        }
        return !exhausted_;
    }
    static std::size_t bytes_of(const Op& op) {
        const auto* p = std::get_if<Prompt>(&op.kind);
        return sizeof(Op) + op.where.file.size() + (p != nullptr ? p->text.size() : 0);
    }
    static std::size_t bytes_of(const Run& r) {
        return sizeof(Run) + r.key.size() + r.spec_clause.size() + r.where.file.size();
    }

    // Where the plan stands, to undo a reused iteration and to project a loop's cost.
    struct Mark {
        std::size_t ops = 0;
        std::size_t visits = 0;
        std::size_t bytes = 0;
        double time_s = 0.0;
        DryRun dry_run;
    };
    Mark mark() const {
        return Mark{out_.plan.ops.size(), visits_, plan_bytes_, station_time_s_, dry_run_};
    }

    // After a loop's first iteration, its cost times `count` against the budgets, before the
    // other iterations spend the memory and time (10^5 × 10^5 repeats took 5.7 GB before
    // bad_alloc). Exact for iterations alike; the budgets are checked again as ops are added.
    bool project(const FileInfo& f, const YAML::Node& key, const std::string& field,
                 std::size_t count, const Mark& start) {
        if (exhausted_) {  // an inner loop has been refused already
            return false;
        }
        const auto n = static_cast<std::uint64_t>(count);
        const std::uint64_t ops = start.ops + (out_.plan.ops.size() - start.ops) * n;
        const std::uint64_t visits = start.visits + (visits_ - start.visits) * n;
        const std::uint64_t bytes = start.bytes + (plan_bytes_ - start.bytes) * n;
        const double time_s =
            start.time_s + (station_time_s_ - start.time_s) * static_cast<double>(count);
        if (ops > kMaxOperations) {
            exhaust(where(f, key), field,
                    "the plan would have " + std::to_string(ops) +
                        " operations, more than the limit of " + std::to_string(kMaxOperations));
        } else if (visits > kMaxNodeVisits) {
            exhaust(where(f, key), field,
                    "compiling the loop would visit " + std::to_string(visits) +
                        " YAML nodes, more than the limit of " + std::to_string(kMaxNodeVisits));
        } else if (bytes > kMaxPlanBytes) {
            exhaust(where(f, key), field,
                    "the plan would take " + std::to_string(bytes) +
                        " bytes of memory, more than the limit of " +
                        std::to_string(kMaxPlanBytes >> 20) + " MiB");
        } else if (time_s > kMaxStationTimeS) {
            exhaust(where(f, key), field,
                    "the plan would take " + format_number(std::round(time_s)) +
                        " s of station time, more than the limit of " +
                        format_number(kMaxStationTimeS) + " s (7 days)");
        }
        return !exhausted_;
    }

    bool require(const FileInfo& f, const YAML::Node& map, const std::string& field,
                 const std::string& key) {
        if (map[key]) {
            return true;
        }
        error(f, map, field, "missing key '" + key + "'");
        return false;
    }

    // --- values ------------------------------------------------------------------------

    std::optional<Value> value(const FileInfo& f, const Scope& scope, const YAML::Node& node,
                               const std::string& field) {
        if (!node.IsScalar()) {
            error(f, node, field, "expected a single value");
            return std::nullopt;
        }
        return value_text(f, scope, node, field, node.Scalar(), 0);
    }

    std::optional<Value> value_text(const FileInfo& f, const Scope& scope, const YAML::Node& node,
                                    const std::string& field, std::string_view text,
                                    std::size_t offset) {
        const VariableLookup lookup = [&scope](std::string_view name) -> const Value* {
            const auto it = scope.vars.find(name);
            return it == scope.vars.end() ? nullptr : &it->second;
        };
        Evaluation ev = evaluate(text, lookup);
        for (const auto& e : ev.errors) {
            const std::string_view prefix = "undefined variable '$";
            if (e.message.starts_with(prefix)) {
                const std::string_view rest = std::string_view{e.message}.substr(prefix.size());
                if (scope.poisoned.count(rest.substr(0, rest.find('\''))) != 0) {
                    continue;
                }
            }
            error(f, node, field, e.message, offset + e.offset);
        }
        return ev.value;
    }

    std::optional<Quantity> check_dimension(const FileInfo& f, const YAML::Node& node,
                                            const std::string& field, const Value& v,
                                            Dimension expected, std::size_t offset = 0) {
        if (const auto* w = std::get_if<std::string>(&v)) {
            error(f, node, field, "expected " + describe(expected) + ", got the word '" + *w + "'",
                  offset);
            return std::nullopt;
        }
        const auto& q = std::get<Quantity>(v);
        if (q.dim == expected) {
            return q;
        }
        if (q.dim == kNumber && !q.has_unit) {
            const std::string unit = example_unit(expected);
            error(f, node, field,
                  "expected " + describe(expected) + ", got a bare number: write its unit" +
                      (unit.empty() ? "" : ", e.g. '" + format_number(q.value) + " " + unit + "'"),
                  offset);
        } else {
            error(f, node, field, "expected " + describe(expected) + ", got " + describe(q.dim),
                  offset);
        }
        return std::nullopt;
    }

    std::optional<Quantity> quantity(const FileInfo& f, const Scope& scope, const YAML::Node& node,
                                     const std::string& field, Dimension expected) {
        const auto v = value(f, scope, node, field);
        if (!v) {
            return std::nullopt;
        }
        return check_dimension(f, node, field, *v, expected);
    }

    std::optional<std::string> word(const FileInfo& f, const Scope& scope, const YAML::Node& node,
                                    const std::string& field,
                                    const std::vector<std::string>& allowed) {
        const auto v = value(f, scope, node, field);
        if (!v) {
            return std::nullopt;
        }
        const auto* w = std::get_if<std::string>(&*v);
        if (w == nullptr || std::find(allowed.begin(), allowed.end(), *w) == allowed.end()) {
            const std::string got =
                w != nullptr ? "'" + *w + "'" : format_quantity(std::get<Quantity>(*v));
            error(f, node, field, "expected one of " + join(allowed) + ", got " + got);
            return std::nullopt;
        }
        return *w;
    }

    std::optional<Pointing> pointing(const FileInfo& f, const Scope& scope, const YAML::Node& node,
                                     const std::string& field) {
        const auto w = word(f, scope, node, field, kPointingWords);
        return w ? parse_pointing(*w) : std::nullopt;
    }

    // A rate: a quantity in deg/s, or the word "max" for the station's maximum.
    std::optional<double> rate(const FileInfo& f, const Scope& scope, const YAML::Node& node,
                               const std::string& field) {
        const auto v = value(f, scope, node, field);
        if (!v) {
            return std::nullopt;
        }
        if (const auto* w = std::get_if<std::string>(&*v); w != nullptr && *w == "max") {
            return limits_.max_rate_deg_s;
        }
        const auto q = check_dimension(f, node, field, *v, kRate);
        if (!q) {
            return std::nullopt;
        }
        if (q->value <= 0.0) {
            error(f, node, field, "a rate must be greater than 0 deg/s");
            return std::nullopt;
        }
        if (q->value > limits_.max_rate_deg_s + kEpsilon) {
            error(f, node, field,
                  format_quantity(*q) + " is beyond the station's maximum rate of " +
                      format_number(limits_.max_rate_deg_s) + " deg/s");
            return std::nullopt;
        }
        return q->value;
    }

    // --- steps ---------------------------------------------------------------------------

    void steps(const FileInfo& f, const Scope& scope, const YAML::Node& seq,
               const std::string& field) {
        if (!seq.IsSequence()) {
            error(f, seq, field, "expected a list of steps");
            return;
        }
        for (std::size_t i = 0; i < seq.size(); ++i) {
            const YAML::Node item = seq[i];
            const std::string at = field + "[" + std::to_string(i) + "]";
            if (!visit(f, item, at, std::max<std::size_t>(1, item.size()))) {
                return;
            }
            if (!item.IsMap() || item.size() == 0) {
                error(f, item, at,
                      "a step is a mapping with one key, its name (" + join(kStepNames) + ")");
                continue;
            }
            if (item.size() > 1) {
                error(f, item, at,
                      "one step per list item: found " + std::to_string(item.size()) +
                          " keys (start each step with '- ')");
            }
            for (const auto& kv : item) {
                const std::string name = kv.first.Scalar();
                if (std::find(kStepNames.begin(), kStepNames.end(), name) == kStepNames.end()) {
                    error(f, kv.first, at + "." + name,
                          "unknown step '" + name + "' (known: " + join(kStepNames) + ")");
                    continue;
                }
                step(f, scope, name, kv.first, kv.second, at + "." + name);
            }
        }
    }

    // Adds an op to the plan within the budgets of operations and station time.
    void push(OpKind kind, SourceLocation loc, const std::string& field) {
        if (exhausted_) {
            return;
        }
        if (out_.plan.ops.size() >= kMaxOperations) {
            exhaust(std::move(loc), field,
                    "the plan would have more than the limit of " + std::to_string(kMaxOperations) +
                        " operations");
            return;
        }
        Op op{std::move(kind), loc, in_run_ ? out_.plan.runs.size() - 1 : kNoRun};
        station_time_s_ += dry_run_.advance(op);
        const std::size_t bytes = bytes_of(op);
        out_.plan.ops.push_back(std::move(op));
        if (!plan_memory(loc, field, bytes)) {
            return;
        }
        if (station_time_s_ > kMaxStationTimeS) {
            exhaust(std::move(loc), field,
                    "the plan would take more than the limit of " +
                        format_number(kMaxStationTimeS) + " s (7 days) of station time");
        }
    }

    void step(const FileInfo& f, const Scope& scope, const std::string& name, const YAML::Node& key,
              const YAML::Node& body, const std::string& field) {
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
                push(
                    EarthRateCompensation{pointing_, limits_.earth_rate_compensation ==
                                                         StationLimits::Compensation::operator_set},
                    loc, field);
            }
        }
    }

    void set_pointing(const FileInfo& f, const YAML::Node& node, const std::string& field,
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

    void move(const FileInfo& f, const Scope& scope, bool absolute, SourceLocation loc,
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
                      format_number(limits_.max_angle_deg) + " deg" +
                      (absolute ? "" : " in one move"));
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
                  "the station cannot meet this bound: the move takes " + format_number(t) +
                      " s at " + format_number(*r) + " deg/s with " +
                      format_number(limits_.accel_deg_s2) + " deg/s^2, beyond " +
                      format_number(max_time->value) + " s");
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

    void zero(const FileInfo& f, const Scope& scope, SourceLocation loc, const YAML::Node& body,
              const std::string& field) {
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

    void sample(const FileInfo& f, const Scope& scope, SourceLocation loc, const YAML::Node& body,
                const std::string& field) {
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
            } else if (a &&
                       step_time(f, body["average"], field + ".average", a->value, "average")) {
                s.average_s = a->value;
            }
        }
        if (body["max_delay"]) {
            if (const auto d = quantity(f, scope, body["max_delay"], field + ".max_delay", kTime);
                d && step_time(f, body["max_delay"], field + ".max_delay", d->value, "max_delay")) {
                s.max_delay_s = d->value;
                // One bound for the runner's flags and the analysis's (README "Read delay").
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
        // One convention with the runner and the analysis (README "Read delay"): a reading's
        // time is the mean of its latch times, estimated here as the window's middle (half a
        // trigger spacing later than the runner's mean, never earlier).
        const double reading_s = since_zero_s_ + s.average_s / 2.0;
        since_zero_s_ += s.average_s;
        if (s.max_delay_s && reading_s > *s.max_delay_s + kEpsilon) {
            warning(
                f, body["max_delay"], field + ".max_delay",
                "the " + std::string{to_string(s.labels.item)} + " reading" +
                    (s.labels.point_deg ? " at " + format_number(*s.labels.point_deg) + " deg"
                                        : "") +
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

    int repeat_label() const { return repeat_stack_.empty() ? 1 : repeat_stack_.back(); }

    void run(const FileInfo& f, const Scope& scope, SourceLocation loc, const YAML::Node& body,
             const std::string& field) {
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

    void loop(const FileInfo& f, const Scope& scope, bool is_repeat, const YAML::Node& key,
              const YAML::Node& body, const std::string& field) {
        const std::vector<std::string> allowed =
            is_repeat ? std::vector<std::string>{"count", "var", "reuse", "run", "steps"}
                      : std::vector<std::string>{"var", "values", "reuse", "run", "steps"};
        if (!check_map(f, body, field, allowed)) {
            return;
        }
        const bool has_run = static_cast<bool>(body["run"]);
        const bool has_steps = static_cast<bool>(body["steps"]);
        if (has_run == has_steps) {
            error(f, body, field,
                  has_run ? "give 'run' (each iteration is a run) or 'steps', not both"
                          : "missing key 'run' (each iteration is a run) or 'steps'");
            return;
        }
        const YAML::Node inner = has_run ? body["run"] : body["steps"];
        const std::string inner_field = field + (has_run ? ".run" : ".steps");
        bool reuse = false;
        if (body["reuse"]) {
            bool b = false;
            if (!body["reuse"].IsScalar() || !YAML::convert<bool>::decode(body["reuse"], b)) {
                error(f, body["reuse"], field + ".reuse", "expected true or false");
            }
            reuse = b;
        }
        std::string var;
        if (body["var"]) {
            const YAML::Node v = body["var"];
            var = v.IsScalar() ? v.Scalar() : "";
            bool ok = !var.empty() &&
                      (std::isalpha(static_cast<unsigned char>(var[0])) != 0 || var[0] == '_');
            for (const char c : var) {
                ok = ok && (std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_');
            }
            if (!ok) {
                error(f, v, field + ".var", "expected a variable name (letters, digits, _)");
                var.clear();
            }
        } else if (!is_repeat) {
            error(f, body, field, "missing key 'var'");
        }
        // A repeat's counter is made for each iteration, not stored: 10^5 of them in each of
        // a few hundred nested repeats would take gigabytes before the first is compiled.
        std::vector<Value> values;
        std::size_t count = 0;
        if (is_repeat) {
            if (!require(f, body, field, "count")) {
                return;
            }
            const auto n = quantity(f, scope, body["count"], field + ".count", kNumber);
            if (!n) {
                return;
            }
            if (n->value < 1.0 || n->value > static_cast<double>(kMaxRepeatCount) ||
                std::floor(n->value) != n->value) {
                error(f, body["count"], field + ".count",
                      "expected a whole number from 1 to the limit of " +
                          std::to_string(kMaxRepeatCount));
                return;
            }
            count = static_cast<std::size_t>(n->value);
        } else {
            if (!require(f, body, field, "values")) {
                return;
            }
            const YAML::Node list = body["values"];
            if (!list.IsSequence() || list.size() == 0) {
                error(f, list, field + ".values", "expected a non-empty list of values");
                return;
            }
            if (!visit(f, list, field + ".values", list.size())) {
                return;
            }
            std::optional<Value> first;
            for (std::size_t i = 0; i < list.size(); ++i) {
                const std::string vf = field + ".values[" + std::to_string(i) + "]";
                auto v = value(f, scope, list[i], vf);
                if (!v) {
                    continue;
                }
                if (first && first->index() != v->index()) {
                    error(f, list[i], vf, "every value of a for_each is of one kind");
                    continue;
                }
                if (first && std::holds_alternative<Quantity>(*v)) {
                    const Dimension d = std::get<Quantity>(*first).dim;
                    if (!check_dimension(f, list[i], vf, *v, d)) {
                        continue;
                    }
                }
                if (!first) {
                    first = v;
                }
                values.push_back(*v);
            }
            count = values.size();
        }
        const Mark start = mark();
        for (std::size_t i = 0; i < count && !exhausted_; ++i) {
            Scope inner_scope = scope;
            const Value v =
                is_repeat ? Value{Quantity{static_cast<double>(i + 1), kNumber, false}} : values[i];
            const std::string text = std::holds_alternative<std::string>(v)
                                         ? std::get<std::string>(v)
                                         : format_number(std::get<Quantity>(v).value);
            if (!var.empty()) {
                inner_scope.vars[var] = v;
                inner_scope.bindings.push_back({var, text, is_repeat});
            }
            if (is_repeat) {
                repeat_stack_.push_back(static_cast<int>(i) + 1);
            }
            const Mark before = mark();
            const std::size_t runs_before = out_.plan.runs.size();
            const double position_before = position_deg_;
            const Pointing pointing_before = pointing_;
            if (has_run) {
                run(f, inner_scope, where(f, key), inner, inner_field);
            } else {
                steps(f, inner_scope, inner, inner_field);
            }
            if (is_repeat) {
                repeat_stack_.pop_back();
            }
            if (i == 0 && count > 1 && !project(f, key, field, count, start)) {
                break;
            }
            if (reuse && out_.plan.runs.size() > runs_before) {
                bool all_known = true;
                for (std::size_t r = runs_before; r < out_.plan.runs.size(); ++r) {
                    bool known = false;
                    for (std::size_t e = 0; e < runs_before && !known; ++e) {
                        known = out_.plan.runs[e].key == out_.plan.runs[r].key;
                    }
                    all_known = all_known && known;
                }
                if (all_known) {
                    std::size_t reused_bytes = 0;
                    for (std::size_t r = runs_before; r < out_.plan.runs.size(); ++r) {
                        out_.plan.reused.push_back({out_.plan.runs[r].key, where(f, key)});
                        reused_bytes += sizeof(Reuse) + out_.plan.reused.back().key.size() +
                                        out_.plan.reused.back().where.file.size();
                    }
                    out_.plan.ops.resize(before.ops);
                    out_.plan.runs.resize(runs_before);
                    station_time_s_ = before.time_s;
                    dry_run_ = before.dry_run;
                    plan_bytes_ = before.bytes;
                    plan_memory(where(f, key), field, reused_bytes);
                    position_deg_ = position_before;
                    pointing_ = pointing_before;
                }
            }
        }
    }

    void include(const FileInfo& f, const Scope& scope, const YAML::Node& key,
                 const YAML::Node& body, const std::string& field) {
        std::map<std::string, Override> overrides;
        if (body.IsMap()) {
            if (!check_map(f, body, field, {"file", "parameters"})) {
                return;
            }
            if (!require(f, body, field, "file")) {
                return;
            }
            if (const YAML::Node params = body["parameters"]) {
                if (!params.IsMap()) {
                    error(f, params, field + ".parameters", "expected a mapping name: value");
                } else if (visit(f, params, field + ".parameters", params.size())) {
                    for (const auto& kv : params) {
                        const std::string name = kv.first.Scalar();
                        if (auto v = value(f, scope, kv.second, field + ".parameters." + name)) {
                            overrides[name] = Override{*v, kv.first, f.path, false};
                        } else {
                            // Known to be bad: keep the callee from reporting it as missing.
                            overrides[name] =
                                Override{Value{std::string{}}, kv.first, f.path, true};
                        }
                    }
                }
            }
        }
        // (yaml-cpp's Node::operator= writes through to the tree: bind once, never assign.)
        const YAML::Node file_node = body.IsMap() ? body["file"] : body;
        if (!file_node.IsScalar() || file_node.Scalar().empty()) {
            error(f, file_node, field, "expected a procedure file name");
            return;
        }
        const std::filesystem::path target =
            std::filesystem::path(f.path).parent_path() / file_node.Scalar();
        const std::string canonical = std::filesystem::weakly_canonical(target).string();
        if (std::find(stack_.begin(), stack_.end(), canonical) != stack_.end()) {
            std::string chain;
            bool started = false;
            for (const auto& s : stack_) {
                started = started || s == canonical;
                if (started) {
                    chain += std::filesystem::path(s).filename().string() + " → ";
                }
            }
            chain += target.filename().string();
            error(f, file_node, field, "circular include: " + chain);
            return;
        }
        // stack_ holds the top file and the includes open below it.
        if (stack_.size() > kMaxIncludeDepth) {
            exhaust(where(f, file_node), field,
                    "includes nested deeper than the limit of " + std::to_string(kMaxIncludeDepth) +
                        " below " + std::filesystem::path(out_.plan.source).filename().string());
            return;
        }
        if (++includes_ > kMaxIncludes) {
            exhaust(where(f, file_node), field,
                    "more than the limit of " + std::to_string(kMaxIncludes) +
                        " includes in one procedure (each counted every time it is compiled)");
            return;
        }
        compile_file(target, overrides, false, where(f, key));
        for (const auto& [name, o] : overrides) {
            if (!o.used && !exhausted_) {  // a compile cut short has not asked for them all
                error(f, o.node, field + ".parameters." + name,
                      "unknown parameter '" + name + "' of " + target.filename().string());
            }
        }
    }

    // A band "20 ± 1 degC", "19 degC .. 21 degC", or one limit (a maximum).
    std::optional<Band> band(const FileInfo& f, const Scope& scope, const YAML::Node& node,
                             const std::string& field, Dimension d) {
        if (!node.IsScalar()) {
            error(f, node, field, "expected a band such as '20 ± 1 degC' or '30 % .. 75 %'");
            return std::nullopt;
        }
        const std::string& text = node.Scalar();
        std::size_t sep = text.find("\u00b1");
        std::size_t sep_len = 2;
        if (sep == std::string::npos) {
            sep = text.find("+/-");
            sep_len = 3;
        }
        const bool plus_minus = sep != std::string::npos;
        if (!plus_minus) {
            sep = text.find("..");
            sep_len = 2;
        }
        if (sep == std::string::npos) {
            error(f, node, field,
                  "expected a band such as '20 ± 1 " + example_unit(d) + "' or 'low .. high'");
            return std::nullopt;
        }
        const auto a = value_text(f, scope, node, field, std::string_view{text}.substr(0, sep), 0);
        const auto b = value_text(f, scope, node, field,
                                  std::string_view{text}.substr(sep + sep_len), sep + sep_len);
        if (!a || !b) {
            return std::nullopt;
        }
        const auto qb = check_dimension(f, node, field, *b, d, sep + sep_len);
        std::optional<Quantity> qa;
        // "20 ± 1 degC" writes the unit once, after the tolerance.
        if (const auto* q = std::get_if<Quantity>(&*a);
            q != nullptr && q->dim == kNumber && !q->has_unit && qb) {
            qa = Quantity{q->value, d, true};
        } else {
            qa = check_dimension(f, node, field, *a, d, 0);
        }
        if (!qa || !qb) {
            return std::nullopt;
        }
        Band out = plus_minus ? Band{qa->value - qb->value, qa->value + qb->value}
                              : Band{qa->value, qb->value};
        if (out.low > out.high) {
            error(f, node, field, "the band's low end is above its high end");
            return std::nullopt;
        }
        return out;
    }

    void check_environment(const FileInfo& f, const Scope& scope, SourceLocation loc,
                           const YAML::Node& body, const std::string& field) {
        if (!check_map(f, body, field, {"temperature", "temperature_drift", "humidity"})) {
            return;
        }
        CheckEnvironment c;
        if (body["temperature"]) {
            c.temperature_c =
                band(f, scope, body["temperature"], field + ".temperature", kTemperature);
        }
        if (body["temperature_drift"]) {
            if (const auto q = quantity(f, scope, body["temperature_drift"],
                                        field + ".temperature_drift", kTemperatureRate)) {
                c.max_temperature_drift_c_h = q->value * 3600.0;
            }
        }
        if (body["humidity"]) {
            c.humidity_pct = band(f, scope, body["humidity"], field + ".humidity", kPercent);
        }
        push(c, std::move(loc), field);
    }

    // --- files ---------------------------------------------------------------------------

    // A file's text: read once (a file included again compiles the text read the first time,
    // so the plan and the sources agree), from read_ when given, else from the disk.
    std::string source_text(const std::string& path) {
        for (const auto& [p, text] : out_.sources) {
            if (p == path) {
                return text;
            }
        }
        std::string text;
        if (read_ != nullptr) {
            auto found = (*read_)(path);
            if (!found) {
                throw InputError(Diagnostic{{path, 0, 0}, "", "cannot open: not in the snapshot"});
            }
            text = std::move(*found);
        } else {
            text = read_yaml_text(path);
        }
        out_.sources.emplace_back(path, text);
        return text;
    }

    void compile_file(const std::filesystem::path& path, std::map<std::string, Override>& overrides,
                      bool top, const SourceLocation& included_at) {
        if (exhausted_) {
            return;
        }
        FileInfo f;
        f.path = path.string();
        std::string text;
        try {
            text = source_text(f.path);
        } catch (const InputError& e) {
            for (const auto& d : e.diagnostics()) {
                if (d.where.line > 0) {
                    error(d.where, d.field, d.message);  // too long: where the limit is passed
                } else {
                    std::string_view why = d.message;
                    if (why.starts_with("cannot open: ")) {
                        why.remove_prefix(std::string_view{"cannot open: "}.size());
                    }
                    error(included_at, "include",
                          "cannot open procedure file " + f.path + ": " + std::string{why});
                }
            }
            return;
        }
        source_bytes_ += text.size();
        if (source_bytes_ > kMaxSourceBytes) {
            exhaust(included_at, "include",
                    "the procedure's files come to more than the limit of " +
                        std::to_string(kMaxSourceBytes >> 20) +
                        " MiB of source (each counted every time it is included)");
            return;
        }
        std::vector<std::string>& lines = lines_[f.path];
        lines.clear();
        std::istringstream split(text);
        for (std::string line; std::getline(split, line);) {
            lines.push_back(line);
        }
        f.lines = &lines;
        YAML::Node root;
        try {
            root = parse_yaml(text, f.path);
        } catch (const InputError& e) {
            for (const auto& d : e.diagnostics()) {
                error(d.where, d.field, d.message);
            }
            return;
        }
        out_.plan.files.push_back(f.path);
        const std::vector<std::string> header = {"procedure",  "spec_clause", "title",   "requires",
                                                 "parameters", "steps",       "analysis"};
        if (!check_map(f, root, "", header)) {
            return;
        }
        std::string procedure;
        if (require(f, root, "procedure", "procedure") && root["procedure"].IsScalar()) {
            procedure = root["procedure"].Scalar();
        }
        f.clause = procedure;
        if (root["spec_clause"]) {
            f.clause = root["spec_clause"].Scalar();
        }
        if (top) {
            out_.plan.procedure = procedure;
            out_.plan.spec_clause = root["spec_clause"] ? root["spec_clause"].Scalar() : "";
            out_.plan.title = root["title"] ? root["title"].Scalar() : "";
        }
        Scope scope;
        scope.vars["max_rate"] = Quantity{limits_.max_rate_deg_s, kRate, true};
        scope.vars["accel"] = Quantity{limits_.accel_deg_s2, kAcceleration, true};
        parameters(f, scope, root["parameters"], overrides, top, included_at);

        stack_.push_back(std::filesystem::weakly_canonical(path).string());
        if (const YAML::Node req = root["requires"]) {
            if (check_map(f, req, "requires", {"axis", "motorised_pointing"})) {
                if (req["motorised_pointing"]) {
                    bool b = false;
                    if (!YAML::convert<bool>::decode(req["motorised_pointing"], b)) {
                        error(f, req["motorised_pointing"], "requires.motorised_pointing",
                              "expected true or false");
                    } else if (b && !limits_.motorised_pointing) {
                        error(f, req["motorised_pointing"], "requires.motorised_pointing",
                              "this procedure needs a table that points its own axis; the "
                              "station's cannot");
                    }
                }
                if (req["axis"]) {
                    if (const auto p = pointing(f, scope, req["axis"], "requires.axis")) {
                        set_pointing(f, req["axis"], "requires.axis", *p, where(f, req["axis"]));
                    }
                }
            }
        }
        if (require(f, root, "steps", "steps") && !exhausted_) {
            steps(f, scope, root["steps"], "steps");
        }
        stack_.pop_back();
        if (const YAML::Node a = root["analysis"]) {
            analysis(f, a, top);
        }
    }

    void parameters(const FileInfo& f, Scope& scope, const YAML::Node& params,
                    std::map<std::string, Override>& overrides, bool top,
                    const SourceLocation& included_at) {
        if (!params) {
            return;
        }
        if (!params.IsMap()) {
            error(f, params, "parameters", "expected a mapping name: value with unit");
            return;
        }
        if (!visit(f, params, "parameters", params.size())) {
            return;
        }
        for (const auto& kv : params) {
            const std::string name = kv.first.Scalar();
            const std::string field = "parameters." + name;
            if (scope.vars.count(name) != 0) {
                error(f, kv.first, field, "'" + name + "' is already defined");
                continue;
            }
            if (!kv.second.IsScalar()) {
                error(f, kv.second, field, "expected a value with its unit, e.g. '60 deg/s'");
                continue;
            }
            // A unit alone ("deg/s") declares a parameter the includer must give.
            std::string text = kv.second.Scalar();
            const auto unit_only = parse_unit(text);
            std::optional<Value> declared;
            if (!unit_only) {
                declared = value(f, scope, kv.second, field);
            }
            auto o = overrides.find(name);
            if (o != overrides.end()) {
                const bool bad = o->second.used;  // the includer already reported it
                o->second.used = true;
                if (bad) {
                    scope.poisoned.insert(name);
                    continue;
                }
                const Value& given = o->second.value;
                const auto* gq = std::get_if<Quantity>(&given);
                const Dimension want = unit_only ? unit_only->dim
                                       : declared && std::holds_alternative<Quantity>(*declared)
                                           ? std::get<Quantity>(*declared).dim
                                           : kNumber;
                const bool want_word =
                    !unit_only && declared && std::holds_alternative<std::string>(*declared);
                FileInfo of;
                of.path = o->second.file;
                of.lines = lines_of(o->second.file);
                if (want_word && gq != nullptr) {
                    error(of, o->second.node, field, "expected a word, got a quantity");
                } else if (!want_word && (unit_only || declared)) {
                    if (check_dimension(of, o->second.node, "parameters." + name, given, want)) {
                        scope.vars[name] = given;
                    } else {
                        scope.poisoned.insert(name);
                    }
                    continue;
                }
                scope.vars[name] = given;
                continue;
            }
            if (unit_only) {
                error(top ? where(f, kv.first) : included_at, field,
                      "missing parameter '" + name + "' (" + describe(unit_only->dim) +
                          "): give it in the include's parameters");
                scope.poisoned.insert(name);
                continue;
            }
            if (declared) {
                scope.vars[name] = *declared;
            } else {
                scope.poisoned.insert(name);
            }
        }
    }

    const std::vector<std::string>* lines_of(const std::string& file) const {
        const auto it = lines_.find(file);
        return it == lines_.end() ? &kNoLines : &it->second;
    }

    void analysis(const FileInfo& f, const YAML::Node& a, bool top) {
        if (!check_map(f, a, "analysis", {"items", "consistency"})) {
            return;
        }
        if (a["consistency"]) {
            const YAML::Node c = a["consistency"];
            if (!c.IsScalar() || (c.Scalar() != "from-reference" && c.Scalar() != "range")) {
                error(f, c, "analysis.consistency", "expected from-reference or range");
            } else if (top) {
                out_.plan.consistency = c.Scalar();
            }
        }
        if (!require(f, a, "analysis", "items")) {
            return;
        }
        const YAML::Node items = a["items"];
        if (!items.IsSequence()) {
            error(f, items, "analysis.items", "expected a list of items: K, Kl, Bs, E, R, Cv, Cg");
            return;
        }
        if (!visit(f, items, "analysis.items", items.size())) {
            return;
        }
        static const std::vector<std::pair<std::string, AnalysisItem>> kItems = {
            {"K", AnalysisItem::K},  {"Kl", AnalysisItem::Kl}, {"Bs", AnalysisItem::Bs},
            {"E", AnalysisItem::E},  {"R", AnalysisItem::R},   {"Cv", AnalysisItem::Cv},
            {"Cg", AnalysisItem::Cg}};
        for (const auto& n : items) {
            const auto it = std::find_if(kItems.begin(), kItems.end(), [&](const auto& p) {
                return n.IsScalar() && p.first == n.Scalar();
            });
            if (it == kItems.end()) {
                error(f, n, "analysis.items",
                      "unknown item '" + (n.IsScalar() ? n.Scalar() : std::string{}) +
                          "' (expected K, Kl, Bs, E, R, Cv, Cg)");
                continue;
            }
            if (top) {
                out_.plan.analysis.push_back(it->second);
                analysis_where_.push_back(where(f, n));
            }
        }
    }

    // Every analysis item of the top file must have the readings it is computed from.
    void check_analysis() {
        std::set<double> k_points;
        std::size_t bs = 0;
        std::set<int> ref_repeats;
        std::set<double> other_rates;        // E, pointing up, rate ≠ 60
        std::set<Pointing> other_pointings;  // E, 60 °/s, pointing ≠ up
        for (const auto& op : out_.plan.ops) {
            const auto* s = std::get_if<Sample>(&op.kind);
            if (s == nullptr) {
                continue;
            }
            const ReadingLabels& l = s->labels;
            if (l.item == Item::K && l.point_deg) {
                k_points.insert(*l.point_deg);
            } else if (l.item == Item::Bs) {
                ++bs;
            } else if (l.item == Item::E && l.rate_deg_s) {
                const bool ref_rate = std::abs(*l.rate_deg_s - kReferenceRateDegS) < kEpsilon;
                if (ref_rate && l.pointing == Pointing::up) {
                    ref_repeats.insert(l.repeat.value_or(1));
                } else if (ref_rate) {
                    other_pointings.insert(l.pointing);
                } else if (l.pointing == Pointing::up) {
                    other_rates.insert(*l.rate_deg_s);
                }
            }
        }
        const bool ref = !ref_repeats.empty();
        for (std::size_t i = 0; i < out_.plan.analysis.size(); ++i) {
            const AnalysisItem item = out_.plan.analysis[i];
            std::string missing;
            switch (item) {
                case AnalysisItem::K:
                    if (k_points.empty()) {
                        missing = "K readings (7.1)";
                    }
                    break;
                case AnalysisItem::Kl:
                    if (k_points.size() < 2) {
                        missing = "K readings at two or more angles (7.2)";
                    }
                    break;
                case AnalysisItem::Bs:
                    if (bs < 2) {
                        missing = "two or more Bs readings (7.3)";
                    }
                    break;
                case AnalysisItem::E:
                    if (!ref) {
                        missing = "E readings at 60 deg/s pointing up (7.4)";
                    }
                    break;
                case AnalysisItem::R:
                    if (ref_repeats.size() < 2) {
                        missing =
                            "two or more repeats of the E readings at 60 deg/s pointing up "
                            "(7.5)";
                    }
                    break;
                case AnalysisItem::Cv:
                    if (!ref || other_rates.empty()) {
                        missing =
                            "E readings pointing up at 60 deg/s (the reference) and at "
                            "other rates (7.6)";
                    }
                    break;
                case AnalysisItem::Cg:
                    if (!ref || other_pointings.empty()) {
                        missing =
                            "E readings at 60 deg/s pointing up (the reference) and at "
                            "other pointings (7.7)";
                    }
                    break;
            }
            if (!missing.empty()) {
                error(analysis_where_[i], "analysis.items",
                      "item " + std::string{to_string(item)} + " needs " + missing +
                          ", which this procedure never takes");
            }
        }
    }

    void finalize() {
        std::size_t reading = 0;
        for (auto& op : out_.plan.ops) {
            if (auto* s = std::get_if<Sample>(&op.kind)) {
                s->reading = reading++;
            }
        }
        out_.plan.readings = reading;
        // Keys are unique: a second run with the same labels and loop variables is "#2".
        std::map<std::string, int> count;
        for (auto& r : out_.plan.runs) {
            const int n = ++count[r.key];
            if (n > 1) {
                r.key += "#" + std::to_string(n);
            }
        }
    }

    const StationLimits& limits_;
    CompileResult& out_;
    const SourceReader* read_;  // null: the disk
    std::set<std::string> seen_;
    std::vector<std::string> stack_;
    std::map<std::string, std::vector<std::string>> lines_;
    std::vector<SourceLocation> analysis_where_;

    double position_deg_ = 0.0;
    Pointing pointing_;
    std::set<double> warned_delay_;  // max_delay values already warned about
    bool in_run_ = false;
    double since_zero_s_ = 0.0;
    std::optional<double> last_rate_;
    std::optional<double> run_rate_;
    std::vector<int> repeat_stack_;

    // Budgets (limits.hpp): what the compile has spent so far.
    bool exhausted_ = false;
    std::size_t visits_ = 0;
    std::size_t includes_ = 0;
    std::size_t source_bytes_ = 0;
    std::size_t plan_bytes_ = 0;
    double station_time_s_ = 0.0;
    DryRun dry_run_;
};

}  // namespace

CompileResult compile_procedure(const std::filesystem::path& file, const StationLimits& limits) {
    CompileResult out;
    Compiler compiler(limits, out, nullptr);
    compiler.compile_top(file);
    return out;
}

CompileResult compile_procedure(const std::filesystem::path& file, const StationLimits& limits,
                                const SourceReader& read) {
    CompileResult out;
    Compiler compiler(limits, out, &read);
    compiler.compile_top(file);
    return out;
}

StationLimits read_station_limits(YamlMapReader& table, YamlMapReader& sim_table) {
    StationLimits limits;
    const auto number = [&](std::string_view key, double min, double max) {
        auto v = sim_table.number(key, min, max);
        return v ? v : table.number(key, min, max);
    };
    if (const auto v = number("max_rate_deg_s", 1e-6, 1e5)) {
        limits.max_rate_deg_s = *v;
    }
    if (const auto v = number("accel_deg_s2", 1e-6, 1e6)) {
        limits.accel_deg_s2 = *v;
    }
    if (const auto v = number("pointing_time_s", 0.0, 86400.0)) {
        limits.pointing_time_s = *v;
    }
    if (auto v = sim_table.boolean("motorised_pointing");
        v || (v = table.boolean("motorised_pointing"))) {
        limits.motorised_pointing = *v;
    }
    auto initial = sim_table.word("initial_pointing", kPointingWords);
    if (!initial) {
        initial = table.word("initial_pointing", kPointingWords);
    }
    if (initial) {
        limits.initial_pointing = parse_pointing(*initial).value_or(Pointing::up);
    }
    return limits;
}

}  // namespace gyrocal::engine
