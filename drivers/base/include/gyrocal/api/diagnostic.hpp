#pragma once
// Diagnostics for bad input (a config, a procedure, a CSV): each names the file, line and
// column, or the field, so an operator can find and fix it. Collected, not thrown one by one,
// so a file with five mistakes is fixed in one pass.

#include <stdexcept>
#include <string>
#include <vector>

namespace gyrocal {

struct SourceLocation {
    std::string file;
    int line = 0;    // 1-based; 0 when not known
    int column = 0;  // 1-based; 0 when not known

    // "file:line:column", leaving out the parts that are not known.
    std::string describe() const;
};

struct Diagnostic {
    SourceLocation where;
    std::string field;  // e.g. "turntable.mpe_arcsec" or "gyro_counts"; may be empty
    std::string message;

    // "data.csv:12:31: gyro_counts: expected an integer, got '12x'"
    std::string describe() const;
};

// Thrown at start-up and parse time only (never across a device boundary). Carries every
// diagnostic found; what() is all of them, one per line.
class InputError : public std::runtime_error {
  public:
    explicit InputError(std::vector<Diagnostic> diagnostics);
    explicit InputError(Diagnostic diagnostic);
    const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
    // Every diagnostic on one line, "; " between them (for a log line or an error reply).
    std::string summary() const;

  private:
    std::vector<Diagnostic> diagnostics_;
};

// Collects diagnostics while a file is checked; throw_if_any() at the end.
class DiagnosticSink {
  public:
    void add(SourceLocation where, std::string field, std::string message);
    bool empty() const { return diagnostics_.empty(); }
    std::size_t size() const { return diagnostics_.size(); }
    const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
    void throw_if_any();

  private:
    std::vector<Diagnostic> diagnostics_;
};

}  // namespace gyrocal
