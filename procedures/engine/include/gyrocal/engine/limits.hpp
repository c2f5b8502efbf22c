#pragma once
// The procedure engine's limits (issue 14; docs/procedures.md "`gyrocal validate` and procedure
// files"): a hostile or careless procedure is refused at file:line:column with the limit stated,
// before it can overflow the stack or spend the machine's memory and time. The limits on any YAML
// the project reads (file size, nesting, alias expansion) are in gyrocal/api/yaml_reader.hpp.
//
// Each has a wide margin over the real clause 7 campaign, procedures/clause7/full.yaml: 7
// files, 26 includes at most 2 deep, 46 KB of source read, 5,400 YAML nodes visited, 235 runs,
// 249 readings, 1,483 operations and 26,444 s (7.3 h) of station time, its longest step the
// 1 h warm-up of 7.3. And each is low enough that a refused plan has cost little: the compiler
// checks them as it goes, and multiplies a loop's first iteration by its count before it
// expands the others; the first limit passed stops the compile.

#include <cstddef>

namespace gyrocal::engine {

// Nesting of '(' and unary '-' in one expression. Each level is four frames of the recursive
// descent (expr → term → unary → primary); the shipped procedures use none.
inline constexpr int kMaxExpressionDepth = 64;
// Characters of one expression, 8 times the longest shipped, "$max_time_margin + $stop /
// $rate" (32). Parsing is linear in it; the limit keeps messages and depth in proportion.
inline constexpr std::size_t kMaxExpressionLength = 256;

// Includes open below the top file at once, 8 times the campaign's 2 (full.yaml →
// repeatability.yaml → position-deviation.yaml). Each level is a few frames of the compiler's
// recursion, on top of the steps' own nesting (kMaxYamlDepth per file): at both limits (16
// includes, each nesting 19 repeats) the compiler needs 1–1.25 MB of stack (measured with
// ulimit -s), well within a thread's default 8 MB.
inline constexpr std::size_t kMaxIncludeDepth = 16;
// Includes compiled in one procedure, each counted every time it is compiled: 38 times the
// campaign's 26. An include diamond 2^26 wide stops here, or at the depth.
inline constexpr std::size_t kMaxIncludes = 1000;
// Bytes of source read in one procedure, the top file and each include every time it is
// compiled: 90 times the campaign's 46 KB. With kMaxYamlFileBytes a file, this bounds the
// parsing time.
inline constexpr std::size_t kMaxSourceBytes = std::size_t{4} << 20;

// Iterations of one repeat (the campaign's largest count is 14).
inline constexpr std::size_t kMaxRepeatCount = 100'000;
// Operations of the compiled plan: 67 times the campaign's 1,483, and 3 times a week of
// station time at the campaign's pace (34,000). 100,000 operations take about 20 MB.
inline constexpr std::size_t kMaxOperations = 100'000;
// Memory of the compiled plan, its operations and runs with the text they hold (an op's file
// name and prompt, a run's key): 190 times the campaign's 350 KB. Without it 100,000 prompts
// of 100 KB each, or keys grown long with loop variables, would each be within the count.
inline constexpr std::size_t kMaxPlanBytes = std::size_t{64} << 20;
// YAML nodes the compiler visits, each loop iteration and include visiting its own again: 185
// times the campaign's 5,400. Bounds the work of loops over steps that give no operations (a
// mistake, reported once) or over long lists (a `zero:` of 50,000 words).
inline constexpr std::size_t kMaxNodeVisits = 1'000'000;
// Station time of the plan by the dry run's estimate: a week, 23 times the campaign's 7.3 h.
inline constexpr double kMaxStationTimeS = 7.0 * 24.0 * 3600.0;
// One step's time (settle, dwell, a sample's average and max_delay, a move's max_time and the
// move itself): a day, 24 times the longest real step (7.3's 1 h warm-up).
inline constexpr double kMaxStepTimeS = 24.0 * 3600.0;

}  // namespace gyrocal::engine
