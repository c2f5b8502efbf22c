#pragma once
// The checks `gyrocal preflight` and `start` make before a night (issue 24 item 5;
// docs/operating.md "Before a night"): each a pure function of what was measured, so each
// rule is unit-tested by itself with values worked out by hand
// (tests/unit/preflight/checks_test.cpp). Gathering the measurements (statvfs, the time
// source, the devices, the history file) is preflight.hpp's.
//
// A check says ok, FAIL or n/a, with its reason in plain words; a report passes when no
// check failed (n/a is a check that does not apply to the station, never a doubt).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/station/station.hpp"

namespace gyrocal::preflight {

enum class Outcome { ok, fail, na };
const char* to_string(Outcome outcome);  // "ok", "FAIL", "n/a"

struct CheckLine {
    std::string name;  // "standards", "disk", "clock", "devices", "environment", "soak", "end"
    Outcome outcome = Outcome::ok;
    std::string reason;
};

struct Report {
    std::vector<CheckLine> lines;
    bool passed() const;
    // The failed checks as one line: "disk: …; clock: …", what `start` refuses with.
    std::string failures() const;
    // One line per check, "FAIL  disk         …", the command's output.
    std::string text() const;
};

// ---- dates ----

// The UTC date (YYYY-MM-DD) and "YYYY-MM-DD HH:MM UTC" of a Unix time.
std::string utc_date(double unix_s);
std::string utc_minute(double unix_s);

// Every standard in date until `end_date` (the run's planned end, YYYY-MM-DD): a standard due
// before that day fails (17025 6.4.7: the same rule `start` applies to today, applied to the
// last day the run uses it). A standard without a due date is not checked; a station that
// states none is n/a.
CheckLine check_standards(const std::vector<station::StandardIdentity>& standards,
                          const std::string& end_date);

// ---- disk ----

// What a session writes, with room to spare: the journal's row of a reading with its indexes,
// its raw.csv line and its events (4 KiB is several times the ~500 bytes measured), and a
// document (a certificate PDF with its embedded fonts, the DCC XML, results.json: 4 MiB each,
// about twice the largest seen). A session has 3 documents: the draft, the issued PDF and its
// DCC.
inline constexpr std::uint64_t kBytesPerReading = 4096;
inline constexpr std::uint64_t kBytesPerDocument = 4ULL << 20U;
inline constexpr std::uint64_t kDocumentsPerSession = 3;
// The margin: twice the estimate, plus 64 MiB for the journal's WAL, the log and the other
// sessions' growth.
inline constexpr std::uint64_t kMarginFactor = 2;
inline constexpr std::uint64_t kMarginBytes = 64ULL << 20U;

// The free bytes a session of `readings` readings needs: kMarginFactor × (readings ×
// kBytesPerReading + kDocumentsPerSession × kBytesPerDocument) + kMarginBytes.
std::uint64_t bytes_needed(std::uint64_t readings);
// `where` names the folder ("the journal's folder /var/lib/gyrocal").
CheckLine check_disk(const std::string& where, std::uint64_t free_bytes, std::uint64_t readings);

// ---- clock ----

// What the time source said: synchronised or not, or nothing when it could not be asked;
// `source` names it ("timedatectl", "adjtimex", "GYROCAL_TIME_SYNC_FILE /tmp/x").
struct ClockStatus {
    std::optional<bool> synchronised;
    std::string source;
    std::string detail;  // why it could not be asked, when it could not
};
// `timedatectl show -p NTPSynchronized` prints "NTPSynchronized=yes"; `--value` prints "yes".
// Anything else is nothing.
std::optional<bool> parse_ntp_synchronized(const std::string& text);
CheckLine check_clock(const ClockStatus& status);

// ---- the environment, now and over the soak (clause 6.2) ----

// Clause 6.2: "temperature (20 ± 1) °C, change ≤ 1 °C/h, soak ≥ 4 h before work; humidity
// 30 %–75 %".
struct EnvironmentLimits {
    double temperature_c = 20.0;
    double temperature_tolerance_c = 1.0;
    double max_change_c_per_h = 1.0;
    double soak_s = 4.0 * 3600.0;
    double humidity_low_pct = 30.0;
    double humidity_high_pct = 75.0;
    // The longest gap between two samples of the history (and from the last to now) that
    // still counts as watched: 10 samples of gyrocald's one a minute.
    double max_gap_s = 600.0;
};

struct EnvironmentSample {
    double unix_s = 0.0;
    double temperature_c = 0.0;
    double humidity_pct = 0.0;
    bool operator==(const EnvironmentSample&) const = default;
};

// The reading now; nothing (the station has no environment sensor) is n/a.
CheckLine check_environment_now(const std::optional<EnvironmentSample>& now,
                                const EnvironmentLimits& limits = {});

// The soak over the history, oldest first, at `now_unix_s`: the samples of the last soak_s
// must cover it (the first at most max_gap_s after its start, no gap longer than max_gap_s,
// the last at most max_gap_s before now), every one inside the band, and no two of them at
// most an hour apart may differ by more than max_change_c_per_h (the change "per hour" read
// as over any hour of the soak: minute-to-minute noise is not a rate). `available` false:
// the history is not kept here (no daemon), which fails too, saying so.
CheckLine check_soak(const std::vector<EnvironmentSample>& history, double now_unix_s,
                     bool available, const EnvironmentLimits& limits = {});

// ---- the planned end ----

// "2026-12-25 02:13 UTC, in 7 h 20 min (the plan's estimate)"; always ok.
CheckLine check_planned_end(double now_unix_s, double estimate_s);

}  // namespace gyrocal::preflight
