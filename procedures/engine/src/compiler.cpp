// The procedure compiler: its files, includes, loops and parameters (the steps are
// compiler_steps.cpp, the class compiler_impl.hpp).
#include <cmath>

#include "compiler_impl.hpp"

namespace gyrocal::engine {

namespace detail {

void Compiler::loop(const FileInfo& f, const Scope& scope, bool is_repeat, const YAML::Node& key,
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

void Compiler::include(const FileInfo& f, const Scope& scope, const YAML::Node& key,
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
                        overrides[name] = Override{Value{std::string{}}, kv.first, f.path, true};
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

std::string Compiler::source_text(const std::string& path) {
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

void Compiler::compile_file(const std::filesystem::path& path,
                            std::map<std::string, Override>& overrides, bool top,
                            const SourceLocation& included_at) {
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

void Compiler::parameters(const FileInfo& f, Scope& scope, const YAML::Node& params,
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

}  // namespace detail

using detail::Compiler;
using detail::kPointingWords;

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
    if (const auto v = table.number("in_position_hold_ms", 0.0, 10000.0)) {
        limits.in_position_hold_ms = static_cast<int>(std::lround(*v));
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
