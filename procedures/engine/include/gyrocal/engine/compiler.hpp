#pragma once
// Compiles a procedure file (and the files it includes) into a Plan, validating as it goes:
// every error in every file is collected with its file:line:column (an unknown step or key,
// a missing parameter or key, a missing or wrong unit, a rate or angle beyond the station's
// limits, an undefined variable, a circular include, an analysis item whose readings the
// procedure never takes, a spec bound the station cannot meet), and each limit of limits.hpp
// and of the YAML reader at the place it is passed (a refused budget ends the compile).
//
// The language (docs/procedures.md "`gyrocal validate` and procedure files"): a file is a mapping
// with `procedure`, `spec_clause`, `title`, `requires`, `parameters`, `steps` and `analysis`; each
// step is a one-key mapping:
//   move_to {angle, rate, max_time?}   move_by {angle, rate, max_time?}
//   zero: [turntable, gyro]            settle: <time>            dwell: <time>
//   sample {item: K|Bs|E, point?, average?, max_delay?}
//   repeat {count, var?, reuse?, run|steps: [...]}
//   for_each {var, values: [...], reuse?, run|steps: [...]}
//   run: [...]                         include: file | {file, parameters}
//   set_pointing: up|north|south|east|west      prompt: "text"
//   check_environment {temperature?: "20 ± 1 degC", temperature_drift?: "1 degC/h",
//                      humidity?: "30 % .. 75 %"}
// In loops, `run:` makes each iteration a run (the checkpoint unit), `steps:` does not.
// Predefined variables: $max_rate and $accel (the station's), plus parameters and loop
// variables.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/engine/plan.hpp"

namespace gyrocal::engine {

struct CompileResult {
    Plan plan;
    std::vector<Diagnostic> errors;    // the plan must not be run when there are any
    std::vector<Diagnostic> warnings;  // e.g. a reading predicted beyond its max_delay
    // Every file the compile read, once each in the order first read (path as in plan.files,
    // text as read): what was compiled, so a journal can snapshot exactly that (issue 30 item
    // 10) rather than read the files a second time. A file included twice is read once.
    std::vector<std::pair<std::string, std::string>> sources;
    bool ok() const { return errors.empty(); }
};

CompileResult compile_procedure(const std::filesystem::path& file, const StationLimits& limits);

// Where the compiler reads a file's text: the path as the compiler names it (the top file as
// given, an include as its includer's folder / the include's name); nullopt when there is no
// such file (reported "cannot open", as a missing file is).
using SourceReader = std::function<std::optional<std::string>(const std::string& path)>;

// The same compile reading every file through `read` and never from the disk: a session's
// procedure compiled again from its journal snapshot (issue 30 item 10).
CompileResult compile_procedure(const std::filesystem::path& file, const StationLimits& limits,
                                const SourceReader& read);

// Reads the station's limits from its parsed turntable: and sim.turntable: sections (the
// station model, procedures/station, hands them in): sim.turntable.{max_rate_deg_s,
// accel_deg_s2, pointing_time_s, motorised_pointing, initial_pointing} when present, else the
// same keys under turntable:, else the StationLimits defaults. A bad value goes to the
// readers' sink; every key read is marked known to its reader (the model rejects the rest).
StationLimits read_station_limits(YamlMapReader& turntable, YamlMapReader& sim_turntable);

}  // namespace gyrocal::engine
