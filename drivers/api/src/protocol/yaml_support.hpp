#pragma once
// Private helpers shared by the protocol loaders: reading a file into text, parsing it with
// every error placed at file:line:column, and integers written in decimal or 0x hex (CAN ids
// read best in hex). yaml-cpp stays out of the public headers, so it is linked PRIVATE.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"

namespace gyrocal::protocol::detail {

// A DiagnosticSink that reports in file order (by line, then column) however the checks
// happen to be ordered, so an operator reads the errors top to bottom.
class SortedSink {
  public:
    void add(SourceLocation where, std::string field, std::string message);
    std::size_t size() const { return diagnostics_.size(); }
    void throw_if_any();

  private:
    std::vector<Diagnostic> diagnostics_;
};

// yaml-cpp marks are 0-based; a null mark (-1) means unknown.
SourceLocation location(const std::string& file, const YAML::Mark& mark);

// The whole file as text; InputError "cannot open" when it cannot be read.
std::string read_text(const std::filesystem::path& path);

// Parses one YAML document; InputError at the mark of a syntax error.
YAML::Node parse_yaml(std::string_view text, const std::string& file);

// "42", "+42", "-7", "0x181" (any case): the value; nullopt for anything else ("2.5", "1e3",
// "0x", "twelve") and for values beyond int64.
std::optional<std::int64_t> parse_integer(std::string_view text);

}  // namespace gyrocal::protocol::detail
