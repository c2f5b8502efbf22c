#pragma once
// A text's lines, for tests that check output line by line.

#include <sstream>
#include <string>
#include <vector>

namespace gyrocal::test {

// The lines of `text`, without their '\n'; a last line without one counts too.
inline std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        out.push_back(line);
    }
    return out;
}

}  // namespace gyrocal::test
