#pragma once
// The key census: while one is set, every closed list of configuration keys reports itself when
// it is checked for unknown keys, with the mapping's name ("sim.gyro", "alerts.webhooks[0]",
// empty for the document root). A YamlMapReader reports the keys its getters asked for (at
// reject_unknown); a parser with a list of its own (the procedure compiler's check_map, its step
// names) reports that list. So the test that the manual pages document every key the parsers
// read, and no other (tests/unit/docs), takes the lists from the parsers themselves, not from a
// copy that could drift. Unset, the default, nothing is reported. Not thread-safe: set it only
// in a single-threaded tool, never in the product.

#include <functional>
#include <string>
#include <vector>

namespace gyrocal {

using KeyCensus =
    std::function<void(const std::string& mapping, const std::vector<std::string>& keys)>;

// An empty census stops the reports.
void set_key_census(KeyCensus census);
// Reports one closed list to the census, if one is set.
void report_key_census(const std::string& mapping, const std::vector<std::string>& keys);

}  // namespace gyrocal
