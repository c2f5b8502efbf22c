// `gyrocal drivers [--plugins DIR]`: the driver types the plugins provide, with their
// parameters, so a lab engineer can write a station file without reading the source.

#include <ostream>
#include <sstream>

#include "commands.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/cli/cli.hpp"

namespace gyrocal::cli {

int drivers_command(const DriversArgs& a, std::ostream& out, std::ostream& err) {
    const std::filesystem::path dir = a.plugins ? std::filesystem::path{*a.plugins}
                                                : drivers::PluginRegistry::default_directory();
    drivers::PluginRegistry registry;
    const auto errors = registry.load_directory(dir);
    for (const auto& e : errors) {
        err << "error: " << e.message << "\n";
    }
    std::ostringstream text;
    text << "driver plugins in " << dir.string() << "\n";
    for (const auto& f : registry.factories()) {
        text << "\n"
             << f.type << "  (" << drivers::to_string(f.kind) << ", plugin " << f.plugin << ")\n  "
             << f.description << "\n";
        std::istringstream params(f.parameters);
        for (std::string line; std::getline(params, line);) {
            text << "    " << line << "\n";
        }
    }
    out << text.str();
    return errors.empty() ? kExitOk : kExitFailure;
}

}  // namespace gyrocal::cli
