#pragma once
// Finds and loads driver plugins, and creates devices by type name.
//
// Ownership: the registry keeps every plugin loaded until it is destroyed, so it must outlive
// every device it created (their code lives in the plugins).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gyrocal/api/device.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/plugin.hpp"

namespace gyrocal::drivers {

struct FactoryInfo {
    std::string type;
    DeviceKind kind = DeviceKind::turntable;
    std::string description;
    std::string parameters;
    std::string plugin;  // the plugin's name
    std::string file;    // the shared library it came from
};

class PluginRegistry {
  public:
    PluginRegistry() = default;
    PluginRegistry(const PluginRegistry&) = delete;
    PluginRegistry& operator=(const PluginRegistry&) = delete;
    ~PluginRegistry();

    // Loads one plugin. Nothing of a plugin that fails is kept: a file that cannot be opened,
    // lacks the entry point, has another ABI version or ABI stamp (built against other
    // interface headers), or repeats a known type.
    Result<void> load(const std::filesystem::path& library);
    // Loads every gyrocal-*.so in `dir`; returns the failures (each names its file), having
    // loaded the rest. A missing directory is one failure.
    std::vector<Error> load_directory(const std::filesystem::path& dir);

    const std::vector<FactoryInfo>& factories() const { return infos_; }
    const FactoryInfo* find(std::string_view type) const;

    // Creates a device of `type`, checking it is of `kind`. Unknown types (the message lists
    // the known ones), a kind mismatch and a factory's own failures go to `sink`, located at
    // `where` (the type key in the station file).
    std::unique_ptr<Device> create(std::string_view type, DeviceKind kind, const FactoryArgs& args,
                                   const SourceLocation& where, DiagnosticSink& sink) const;

    // The plugin directory of the build tree or the installed one (GYROCAL_PLUGIN_DIR in the
    // environment overrides both).
    static std::filesystem::path default_directory();

  private:
    struct Loaded {
        void* handle;
        const gyrocal_plugin_v1* plugin;
        std::string file;
    };
    std::vector<Loaded> loaded_;
    std::vector<FactoryInfo> infos_;
    std::vector<const gyrocal_factory_v1*> factories_;  // parallel to infos_
};

}  // namespace gyrocal::drivers
