#pragma once
// A flag in the words a certificate's reader uses (issue 12): what happened, in Chinese and in
// English, the reading it concerns and where in the procedure, without the build's paths. The
// runner and the analysis write a flag as "FILE:LINE:COLUMN: reading N: detail" (or
// "raw.csv:LINE: …"), for a developer; this takes that apart.

#include <optional>
#include <string>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"

namespace gyrocal::report {

struct PlainFlag {
    std::string code;
    std::string title_zh;         // 陀螺数据帧丢失
    std::string title_en;         // gyro frames lost
    std::optional<long> reading;  // the reading it concerns (1-based, as the runner counts)
    std::string where;            // "procedure e.yaml, line 29", "raw.csv, line 144"; or empty
    std::string detail;           // the rest of the message, paths stripped
};

PlainFlag plain_flag(const analysis::Flag& flag);

// "gyro frames lost × 3, reading late × 1": each kind of flag once with its count, in the order
// first raised, in English or in Chinese.
std::string flag_summary(const std::vector<analysis::Flag>& flags, bool chinese);

}  // namespace gyrocal::report
