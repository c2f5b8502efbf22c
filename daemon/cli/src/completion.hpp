#pragma once
// Shell completion generated from the command line's own definitions, so it cannot drift from
// what the parser accepts.

#include <string>

namespace CLI {
class App;
}

namespace gyrocal::cli {

// A bash completion script (`complete -F _gyrocal gyrocal`) for `app`: the command names after
// the program's name, the current command's option names, and file or directory names after an
// option whose value is a FILE, DIR or PATH. Hidden commands (no group) are left out.
std::string bash_completion(const CLI::App& app);

}  // namespace gyrocal::cli
