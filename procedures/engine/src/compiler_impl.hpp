#pragma once
// The procedure compiler's one class (compiler.cpp: the files, includes, loops and parameters;
// compiler_steps.cpp: the steps), private to the engine: split by concern so no file is over
// 1,000 lines (issue 29 item 1), the class and its small members here.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "gyrocal/api/key_census.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/engine/expression.hpp"
#include "gyrocal/engine/limits.hpp"

namespace gyrocal::engine::detail {

constexpr double kReferenceRateDegS = 60.0;  // SPEC 7.6 Decision: the reference rate
constexpr double kEpsilon = 1e-9;

inline const std::vector<std::string> kStepNames = {"move_to",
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
                                                    "earth_rate_compensation",
                                                    "static_record"};

inline const std::vector<std::string> kPointingWords = {"up", "north", "south", "east", "west"};

inline std::string join(const std::vector<std::string>& words) {
    std::string out;
    for (const auto& w : words) {
        out += (out.empty() ? "" : ", ") + w;
    }
    return out;
}

// How to write a value of a dimension, for "a bare number needs its unit" messages.
inline std::string example_unit(Dimension d) {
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

inline const std::vector<std::string> kNoLines;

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
        report_key_census(field, allowed);  // the manual's keys are these (tests/unit/docs)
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
            report_key_census(at, kStepNames);  // a step's name is its one key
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
              const YAML::Node& body, const std::string& field);

    void set_pointing(const FileInfo& f, const YAML::Node& node, const std::string& field,
                      Pointing p, SourceLocation loc);

    void move(const FileInfo& f, const Scope& scope, bool absolute, SourceLocation loc,
              const YAML::Node& body, const std::string& field);

    void zero(const FileInfo& f, const Scope& scope, SourceLocation loc, const YAML::Node& body,
              const std::string& field);

    void sample(const FileInfo& f, const Scope& scope, SourceLocation loc, const YAML::Node& body,
                const std::string& field);
    void static_record(const FileInfo& f, const Scope& scope, SourceLocation loc,
                       const YAML::Node& body, const std::string& field);

    int repeat_label() const { return repeat_stack_.empty() ? 1 : repeat_stack_.back(); }

    void run(const FileInfo& f, const Scope& scope, SourceLocation loc, const YAML::Node& body,
             const std::string& field);

    void loop(const FileInfo& f, const Scope& scope, bool is_repeat, const YAML::Node& key,
              const YAML::Node& body, const std::string& field);

    void include(const FileInfo& f, const Scope& scope, const YAML::Node& key,
                 const YAML::Node& body, const std::string& field);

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
    std::string source_text(const std::string& path);
    void compile_file(const std::filesystem::path& path, std::map<std::string, Override>& overrides,
                      bool top, const SourceLocation& included_at);

    void parameters(const FileInfo& f, Scope& scope, const YAML::Node& params,
                    std::map<std::string, Override>& overrides, bool top,
                    const SourceLocation& included_at);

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
            error(f, items, "analysis.items",
                  "expected a list of items: " + results::Catalogue::appendix_b().symbols());
            return;
        }
        if (!visit(f, items, "analysis.items", items.size())) {
            return;
        }
        // The catalogue's rows are the items a procedure may ask for (issue 23.1).
        const auto& catalogue = results::Catalogue::appendix_b();
        for (const auto& n : items) {
            const results::ItemDefinition* row =
                n.IsScalar() ? catalogue.find(std::string_view{n.Scalar()}) : nullptr;
            if (row == nullptr) {
                error(f, n, "analysis.items",
                      "unknown item '" + (n.IsScalar() ? n.Scalar() : std::string{}) +
                          "' (expected " + catalogue.symbols() + ")");
                continue;
            }
            if (top) {
                out_.plan.analysis.push_back(row->id);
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
        // How many of each selection the plan takes, as the catalogue's feeds count them.
        const auto taken = [&](results::Selection selection) -> std::size_t {
            switch (selection) {
                case results::Selection::k_runs:
                    return k_points.size();
                case results::Selection::bs_readings:
                    return bs;
                case results::Selection::reference_first:
                    return ref ? 1 : 0;
                case results::Selection::reference_repeats:
                    return ref_repeats.size();
                case results::Selection::other_rates:
                    return ref ? other_rates.size() : 0;
                case results::Selection::other_pointings:
                    return ref ? other_pointings.size() : 0;
                case results::Selection::none:
                    break;
            }
            return std::numeric_limits<std::size_t>::max();
        };
        const auto& catalogue = results::Catalogue::appendix_b();
        for (std::size_t i = 0; i < out_.plan.analysis.size(); ++i) {
            const AnalysisItem item = out_.plan.analysis[i];
            const results::Feed& feed = catalogue.at(item).feeds;
            std::string missing;
            if (taken(feed.selection) < feed.minimum) {
                missing = std::string{feed.needs};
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

}  // namespace gyrocal::engine::detail
