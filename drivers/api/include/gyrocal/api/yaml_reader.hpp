#pragma once
// Reads a YAML mapping key by key with diagnostics at file:line:column: a number out of its
// range, a wrong type, an unknown key (a typo must not silently fall back to a default). Every
// config of the project (station, simulator, protocols) is read through it, so every one
// reports its errors the same way.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"

namespace gyrocal {

SourceLocation yaml_location(const std::string& file, const YAML::Mark& mark);

// Parses YAML text; a syntax error becomes an InputError at its line and column.
YAML::Node parse_yaml(std::string_view text, const std::string& file);
// Reads and parses a file; unreadable files are InputErrors naming them.
YAML::Node load_yaml_file(const std::string& path);

class YamlMapReader {
  public:
    // `prefix` names the mapping in messages ("sim.gyro"); empty for the document root.
    YamlMapReader(YAML::Node map, std::string prefix, std::string file, DiagnosticSink& sink);

    bool valid() const { return valid_; }  // false when the node is not a mapping
    bool has(std::string_view key) const;

    // Each getter marks the key as known. Absent keys return nothing (the caller keeps its
    // default); present but bad keys add a diagnostic and return nothing.
    std::optional<double> number(std::string_view key, double min, double max);
    std::optional<std::int64_t> integer(std::string_view key, std::int64_t min, std::int64_t max);
    std::optional<bool> boolean(std::string_view key);
    std::optional<std::string> string(std::string_view key);
    // One of a fixed set of words.
    std::optional<std::string> word(std::string_view key, const std::vector<std::string>& allowed);
    // A nested mapping (absent: an empty, valid reader).
    YamlMapReader child(std::string_view key);
    // A key this reader will not check itself (handled elsewhere); marks it known.
    void skip(std::string_view key);

    // Adds an "unknown key" diagnostic for every key no getter asked for.
    void reject_unknown();

    void error(std::string_view key, const std::string& message);
    const std::string& file() const { return file_; }
    std::string field(std::string_view key) const;

  private:
    YAML::Node scalar(std::string_view key);

    YAML::Node map_;
    std::string prefix_;
    std::string file_;
    DiagnosticSink* sink_;
    bool valid_ = true;
    std::set<std::string, std::less<>> known_;
};

}  // namespace gyrocal
