#include "gyrocal/api/plugin_registry.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <string_view>
#include <system_error>

namespace gyrocal::drivers {

PluginRegistry::~PluginRegistry() {
    for (auto it = loaded_.rbegin(); it != loaded_.rend(); ++it) {
        ::dlclose(it->handle);
    }
}

Result<void> PluginRegistry::load(const std::filesystem::path& library) {
    const std::string file = library.string();
    void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
        const char* why = ::dlerror();
        return make_error(Errc::io, file + ": cannot load: " + (why ? why : "unknown reason"));
    }
    const auto close_with = [&](std::string message) -> Result<void> {
        ::dlclose(handle);
        return make_error(Errc::protocol, file + ": " + message);
    };
    void* symbol = ::dlsym(handle, "gyrocal_plugin_entry");
    if (symbol == nullptr) {
        return close_with("not a gyrocal plugin (no gyrocal_plugin_entry)");
    }
    const auto entry = reinterpret_cast<gyrocal_plugin_entry_fn>(symbol);
    const gyrocal_plugin_v1* plugin = entry();
    if (plugin == nullptr) {
        return close_with("gyrocal_plugin_entry returned nothing");
    }
    if (plugin->abi_version != kPluginAbiVersion) {
        return close_with("plugin ABI version " + std::to_string(plugin->abi_version) +
                          ", this program needs " + std::to_string(kPluginAbiVersion) +
                          " (rebuild the plugin against this gyrocal)");
    }
    // The stamp is compared before any factory is read: with other headers, even the factory
    // table's meaning may differ.
    const std::string_view stamp = plugin->abi_stamp != nullptr ? plugin->abi_stamp : "";
    if (stamp != kPluginAbiStamp) {
        return close_with("plugin built against other interface headers: its ABI stamp is " +
                          (stamp.empty() ? std::string{"missing"} : std::string{stamp}) +
                          ", this program's is " + kPluginAbiStamp +
                          " (rebuild the plugin against this gyrocal)");
    }
    const std::string plugin_name = plugin->name != nullptr ? plugin->name : "?";
    for (std::size_t i = 0; i < plugin->factory_count; ++i) {
        const gyrocal_factory_v1& f = plugin->factories[i];
        if (f.type == nullptr || f.create == nullptr) {
            return close_with("factory " + std::to_string(i) + " has no type or no create");
        }
        if (const FactoryInfo* known = find(f.type)) {
            return close_with(std::string{"type '"} + f.type + "' is already provided by " +
                              known->file);
        }
    }
    for (std::size_t i = 0; i < plugin->factory_count; ++i) {
        const gyrocal_factory_v1& f = plugin->factories[i];
        infos_.push_back(FactoryInfo{f.type, static_cast<DeviceKind>(f.kind),
                                     f.description ? f.description : "",
                                     f.parameters ? f.parameters : "", plugin_name, file});
        factories_.push_back(&f);
    }
    loaded_.push_back({handle, plugin, file});
    return {};
}

std::vector<Error> PluginRegistry::load_directory(const std::filesystem::path& dir) {
    std::vector<Error> errors;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
        errors.push_back(make_error(Errc::io, dir.string() + ": no such plugin directory"));
        return errors;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("gyrocal-", 0) == 0 && entry.path().extension() == ".so") {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());  // a stable order: the same errors every time
    for (const auto& f : files) {
        if (auto r = load(f); !r) {
            errors.push_back(r.error());
        }
    }
    return errors;
}

const FactoryInfo* PluginRegistry::find(std::string_view type) const {
    for (const auto& info : infos_) {
        if (info.type == type) {
            return &info;
        }
    }
    return nullptr;
}

std::unique_ptr<Device> PluginRegistry::create(std::string_view type, DeviceKind kind,
                                               const FactoryArgs& args, const SourceLocation& where,
                                               DiagnosticSink& sink) const {
    const std::string field = args.instance + ".driver.type";
    for (std::size_t i = 0; i < infos_.size(); ++i) {
        if (infos_[i].type != type) {
            continue;
        }
        if (infos_[i].kind != kind) {
            sink.add(where, field,
                     "driver type '" + std::string{type} + "' makes a " +
                         std::string{to_string(infos_[i].kind)} + ", not a " +
                         std::string{to_string(kind)});
            return nullptr;
        }
        const std::size_t before = sink.size();
        Device* device = factories_[i]->create(&args, &sink);
        if (device == nullptr && sink.size() == before) {
            sink.add(where, field, "the " + std::string{type} + " factory failed without a reason");
        }
        return std::unique_ptr<Device>(device);
    }
    std::string known;
    for (const auto& info : infos_) {
        if (info.kind == kind) {
            known += (known.empty() ? "" : ", ") + info.type;
        }
    }
    sink.add(where, field,
             "unknown driver type '" + std::string{type} + "' (known " +
                 std::string{to_string(kind)} + " types: " + (known.empty() ? "none" : known) +
                 ")");
    return nullptr;
}

std::filesystem::path PluginRegistry::default_directory() {
    if (const char* env = std::getenv("GYROCAL_PLUGIN_DIR"); env != nullptr && *env != '\0') {
        return env;
    }
    // An installed program finds its plugins beside its prefix: bin/../lib/gyrocal/plugins.
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const auto installed =
            exe.parent_path().parent_path() / GYROCAL_INSTALL_LIBDIR / "gyrocal" / "plugins";
        if (std::filesystem::is_directory(installed, ec)) {
            return installed;
        }
    }
    return GYROCAL_BUILD_PLUGIN_DIR;
}

}  // namespace gyrocal::drivers
