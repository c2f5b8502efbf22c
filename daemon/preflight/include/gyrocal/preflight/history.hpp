#pragma once
// The laboratory's environment history that gyrocald keeps per station (issue 24 item 5,
// docs/operating.md "Before a night"): one sample a minute of the station's environment
// sensor, between sessions and during them, for the last 24 h, so `preflight` and `start` can
// show clause 6.2's 4 h soak. Not in the journal's chain: it is the daemon's own state, a text
// file in its state folder (beside the journal), which survives a restart.
//
// The file: one line per sample, oldest first, "UNIX_S TEMPERATURE_C HUMIDITY_PCT"
// ("1798675200.000 20.031 45.2"). Appended a line at a time; rewritten (atomically, through a
// temporary and a rename) with only the last `keep_s` when it holds twice as many lines as a
// full history. A line that does not parse (a torn last line after a crash) is skipped.
//
// Threads: one owner (gyrocald's loop); the file has one writer.

#include <filesystem>
#include <string>
#include <vector>

#include "gyrocal/preflight/checks.hpp"

namespace gyrocal::preflight {

std::vector<EnvironmentSample> parse_history(const std::string& text);
std::string format_sample(const EnvironmentSample& sample);  // one line, with its '\n'

class EnvironmentHistory {
  public:
    // `interval_s`: the sampling period, which with `keep_s` bounds the file's lines.
    EnvironmentHistory(std::filesystem::path file, double keep_s, double interval_s);

    // Reads the file (a missing one is an empty history). Returns false with `why` when the
    // file exists and cannot be read.
    bool load(std::string& why);
    // Appends one sample (the file's folder is made when missing); false with `why` on an
    // I/O error, the sample kept in memory all the same.
    bool append(const EnvironmentSample& sample, std::string& why);

    // The samples no older than keep_s before `now_unix_s`, oldest first.
    std::vector<EnvironmentSample> recent(double now_unix_s) const;
    const std::filesystem::path& file() const { return file_; }

  private:
    bool rewrite(std::string& why);

    std::filesystem::path file_;
    double keep_s_;
    std::size_t max_lines_;
    std::size_t lines_in_file_ = 0;
    std::vector<EnvironmentSample> samples_;
};

}  // namespace gyrocal::preflight
