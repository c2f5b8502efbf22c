#pragma once
// Reads a YAML mapping key by key with diagnostics at file:line:column: a number out of its
// range, a wrong type, an unknown key (a typo must not silently fall back to a default). Every
// config of the project (station, simulator, protocols) is read through it, so every one
// reports its errors the same way, and every one is read within the same limits.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"

namespace gyrocal {

// Limits on any YAML the project reads (issue 14; docs/procedures.md "`gyrocal validate` and
// procedure files"), so that a hostile or broken file is refused at file:line:column, quickly and
// in little memory, instead of overflowing the stack or exhausting memory. The largest shipped file
// (config/protocols/turntable-modbus.yaml) has 3.2 KB and 268 nodes; the deepest
// (procedures/clause7/zero-stability.yaml) nests 9 levels.
//
// Bytes of one file or text, 300 times the largest. Read no further: 50 MB of steps are
// refused after reading this much.
inline constexpr std::size_t kMaxYamlFileBytes = std::size_t{1} << 20;
// Nesting of sequences and mappings, 7 times the deepest. yaml-cpp's parser recurses once a
// level (its own guard allows 2000), and so do our walks of the tree (the procedure
// compiler's steps, repeats and runs).
inline constexpr int kMaxYamlDepth = 64;
// Nodes of one document with every alias expanded, 370 times the largest. yaml-cpp's aliases
// share their nodes, so a walk visits an aliased subtree once per alias: 9 levels of 9
// aliases are 1 KB of text and 9^9 = 387 million nodes to walk. Counted on the parser's
// events, before the tree is built.
inline constexpr std::size_t kMaxYamlNodes = 100'000;

SourceLocation yaml_location(const std::string& file, const YAML::Mark& mark);

// Parses YAML text; a syntax error becomes an InputError at its line and column, and so does
// text beyond the limits above (at the byte, node or alias that crosses the limit).
YAML::Node parse_yaml(std::string_view text, const std::string& file);
// The text of a file, read with a bounded read: InputError for a file that cannot be opened,
// is not a regular file (/dev/zero, a FIFO, a directory: opened without blocking), or is
// longer than kMaxYamlFileBytes.
std::string read_yaml_text(const std::string& path);
// Reads (read_yaml_text) and parses (parse_yaml) a file.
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
