#pragma once
// `gyrocal ARGS...` in-process (cli::run), its exit code and what it printed, for the CLI tests.

#include <sstream>
#include <string>
#include <vector>

#include "gyrocal/cli/cli.hpp"

namespace gyrocal::test {

struct Outcome {
    int code = -1;
    std::string out;
    std::string err;
};

inline Outcome gyrocal(const std::vector<std::string>& args) {
    std::ostringstream out;
    std::ostringstream err;
    Outcome o;
    o.code = cli::run(args, out, err);
    o.out = out.str();
    o.err = err.str();
    return o;
}

}  // namespace gyrocal::test
