#pragma once
// A flag in the words a certificate's reader uses (issue 12): what happened, in Chinese and in
// English, the reading it concerns and where in the procedure, without the build's paths. The
// runner and the analysis write a flag as "FILE:LINE:COLUMN: reading N: detail" (or
// "raw.csv:LINE: …"), for a developer; this takes that apart.

#include <optional>
#include <string>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"

namespace gyrocal::report {

struct PlainFlag {
    std::string code;
    std::string title_zh;         // 陀螺数据帧丢失
    std::string title_en;         // gyro frames lost
    std::optional<long> reading;  // the reading it concerns (1-based, as the runner counts)
    // "procedure e.yaml, line 29"; or empty. raw.csv's line numbers are for developers: they
    // stay in results.json and the journal, never on the certificate (issue 23.5).
    std::string where;
    std::string detail;  // the rest of the message, paths and raw.csv lines stripped
};

PlainFlag plain_flag(const analysis::Flag& flag);

// What a flag is to the certificate's reader (issue 23.5): a deviation from the method (an
// override, a fault, a lost sample, what the laboratory chose) or a note the method itself
// causes. The notes: a late reading at a rate whose full turn 360°/v already takes longer
// than Appendix A's bound (procedure.max_read_delay_s; 7.6's 1 °/s and 10 °/s), so the far
// points cannot be read in time at that rate; and `rotation_bound`, 7.4's literal bound that
// a table with a < v/2 cannot meet at the rates where 7.4 states none.
enum class FlagKind { deviation, method_note };

// The kind of `flag`; `raw` (the readings analysed, optional) gives a late reading's rate by
// its raw.csv line. A late reading whose rate is unknown is a deviation.
FlagKind flag_kind(const analysis::Flag& flag, const analysis::RawDataSet* raw,
                   double max_read_delay_s);

// The reading a flag names by its raw.csv line ("(line 144)"), or nullptr.
const analysis::RawReading* flag_reading(const analysis::Flag& flag,
                                         const analysis::RawDataSet* raw);

// `s` with every absolute path cut to its last part: no output names a folder of the
// station's machine (issue 23.5).
std::string without_paths(std::string s);

// "gyro frames lost × 3, reading late × 1": each kind of flag once with its count, in the order
// first raised, in English or in Chinese.
std::string flag_summary(const std::vector<analysis::Flag>& flags, bool chinese);

}  // namespace gyrocal::report
