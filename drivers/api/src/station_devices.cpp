#include "gyrocal/api/station_devices.hpp"

#include "gyrocal/api/host_trigger.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::drivers {

std::vector<Device*> StationDevices::all() const {
    std::vector<Device*> out;
    for (Device* d : std::initializer_list<Device*>{turntable.get(), gyro.get(), trigger.get(),
                                                    environment.get()}) {
        if (d != nullptr) {
            out.push_back(d);
        }
    }
    return out;
}

StationDevices::~StationDevices() {
    environment.reset();
    trigger.reset();
    trigger_targets.clear();
    gyro.reset();
    turntable.reset();
    host.reset();
}

namespace {

class DaqSoftwareTrigger final : public TriggerTarget {
  public:
    explicit DaqSoftwareTrigger(GyroDaq& gyro) : gyro_(gyro) {}
    Result<void> on_trigger(std::uint32_t id) override { return gyro_.software_trigger(id); }

  private:
    GyroDaq& gyro_;
};

class TableLatchRequest final : public TriggerTarget {
  public:
    explicit TableLatchRequest(PositionLatch& latch) : latch_(latch) {}
    Result<void> on_trigger(std::uint32_t id) override { return latch_.request_latch(id); }

  private:
    PositionLatch& latch_;
};

}  // namespace

void wire_triggers(StationDevices& devices, Clock& clock) {
    if (!devices.trigger) {
        devices.trigger = std::make_unique<HostTrigger>("trigger", clock);
    }
    TriggerTimer& trigger = *devices.trigger;
    trigger.detach_all();
    devices.trigger_targets.clear();
    if (devices.gyro && !trigger.reaches_daq()) {
        devices.trigger_targets.push_back(std::make_unique<DaqSoftwareTrigger>(*devices.gyro));
    }
    if (devices.turntable && devices.turntable->latch_mode() == LatchMode::command) {
        if (PositionLatch* latch = devices.turntable->position_latch()) {
            devices.trigger_targets.push_back(std::make_unique<TableLatchRequest>(*latch));
        }
    }
    for (const auto& target : devices.trigger_targets) {
        trigger.attach(*target);
    }
}

namespace {

template <class T>
std::unique_ptr<T> downcast(std::unique_ptr<Device> d) {
    // The registry checked the factory's kind, so the object is a T (no dynamic_cast: plugins
    // have hidden visibility and their own type_info).
    return std::unique_ptr<T>(static_cast<T*>(d.release()));
}

// The role's driver: mapping, or an undefined node (with the reason in `sink` when the role
// is required or its section is malformed).
YAML::Node driver_of(const YAML::Node& root, const char* role, bool required,
                     const std::string& file, DiagnosticSink& sink) {
    const YAML::Node none{YAML::NodeType::Undefined};
    const YAML::Node section = root[role];
    if (!section.IsDefined() || section.IsNull()) {
        if (required) {
            sink.add(yaml_location(file, root.Mark()), role,
                     std::string{"the station has no "} + role + ": section with a driver:");
        }
        return none;
    }
    if (!section.IsMap()) {
        return none;  // reported by the station file's own reader
    }
    const YAML::Node driver = section["driver"];
    if (!driver.IsDefined()) {
        if (required) {
            sink.add(yaml_location(file, section.Mark()), std::string{role} + ".driver",
                     "missing: which driver runs this device");
        }
        return none;
    }
    if (!driver.IsMap()) {
        sink.add(yaml_location(file, driver.Mark()), std::string{role} + ".driver",
                 "expected a mapping with a type: key");
        return none;
    }
    const YAML::Node type = driver["type"];
    if (!type.IsDefined() || !type.IsScalar()) {
        sink.add(yaml_location(file, driver.Mark()), std::string{role} + ".driver.type",
                 "missing: the driver's type name (gyrocal drivers lists them)");
        return none;
    }
    return driver;
}

std::unique_ptr<Device> make(const YAML::Node& root, const char* role, DeviceKind kind,
                             bool required, const std::string& file, const PluginRegistry& registry,
                             HostContext& host, DiagnosticSink& sink) {
    const YAML::Node driver = driver_of(root, role, required, file, sink);
    if (!driver.IsDefined()) {
        return nullptr;
    }
    const YAML::Node type = driver["type"];
    FactoryArgs args{role, driver, file, &host};
    return registry.create(type.Scalar(), kind, args, yaml_location(file, type.Mark()), sink);
}

void require_mapping(const StationDocument& station) {
    if (!station.root.IsMap()) {
        throw InputError(Diagnostic{yaml_location(station.file, station.root.Mark()), "",
                                    "a station file is a YAML mapping (turntable:, gyro:, …)"});
    }
}

}  // namespace

void check_station_drivers(const StationDocument& station, DiagnosticSink& sink) {
    if (!station.root.IsMap()) {
        return;  // the station file's own reader says so
    }
    const YAML::Node& root = station.root;
    for (const char* role : {"turntable", "gyro", "trigger", "environment"}) {
        (void)driver_of(root, role, false, station.file, sink);
    }
}

StationDevices load_station_devices(const StationDocument& station, const PluginRegistry& registry,
                                    Clock& clock, std::shared_ptr<spdlog::logger> log) {
    require_mapping(station);
    const YAML::Node& root = station.root;
    const std::string& file = station.file;
    StationDevices s;
    s.host = std::make_unique<HostContext>();
    s.host->clock = &clock;
    s.host->config_dir = station.config_dir;
    s.host->station = root;
    s.host->log = std::move(log);
    DiagnosticSink sink;
    s.turntable = downcast<Turntable>(
        make(root, "turntable", DeviceKind::turntable, true, file, registry, *s.host, sink));
    s.gyro = downcast<GyroDaq>(
        make(root, "gyro", DeviceKind::gyro, true, file, registry, *s.host, sink));
    s.trigger = downcast<TriggerTimer>(
        make(root, "trigger", DeviceKind::trigger, false, file, registry, *s.host, sink));
    s.environment = downcast<EnvironmentSensor>(
        make(root, "environment", DeviceKind::environment, false, file, registry, *s.host, sink));
    sink.throw_if_any();  // s is destroyed on the way out: nothing half-made escapes
    wire_triggers(s, clock);
    return s;
}

}  // namespace gyrocal::drivers
