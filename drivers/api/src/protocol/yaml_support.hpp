#pragma once
// Private helpers shared by the protocol loaders: reading a file into text, parsing it with
// every error placed at file:line:column, and integers written in decimal or 0x hex (CAN ids
// read best in hex).

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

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

// Marks to file:line:column and parsing with located syntax errors: the project's own
// (gyrocal/api/yaml_reader.hpp), so every config reports errors the same way.
using gyrocal::parse_yaml;
inline SourceLocation location(const std::string& file, const YAML::Mark& mark) {
    return yaml_location(file, mark);
}

// The whole file as text; InputError "cannot open" when it cannot be read.
std::string read_text(const std::filesystem::path& path);

// "42", "+42", "-7", "0x181" (any case): the value; nullopt for anything else ("2.5", "1e3",
// "0x", "twelve") and for values beyond int64.
std::optional<std::int64_t> parse_integer(std::string_view text);

}  // namespace gyrocal::protocol::detail
