#pragma once
// `gyrocal preflight` (preflight_command.cpp). Private to the cli library.

#include <iosfwd>
#include <optional>
#include <string>

#include "client_commands.hpp"

namespace gyrocal::cli {

struct PreflightArgs {
    std::string station;    // the daemon's station name, or (locally) the station file
    std::string procedure;  // a path in the daemon's procedures folder, or (locally) a file
    std::optional<std::string> plugins;  // locally: the driver plugins' directory
    std::string out = ".";               // locally: where the run's files would go (the disk)
    bool local = false;                  // never ask the daemon
    bool json = false;
};
int preflight_command(const PreflightArgs& a, const ClientOptions& options, std::ostream& out,
                      std::ostream& err);

}  // namespace gyrocal::cli
