// Test plugins, one source built several ways (FAKE_* definitions): a good one, one with a
// wrong ABI version, one whose factories throw or fail, one repeating a type, one without an
// entry point. They exercise the registry's refusals one by one.

#include <spdlog/logger.h>

#include <stdexcept>

#include "gyrocal/api/plugin.hpp"
#include "gyrocal/api/turntable.hpp"

namespace {

using namespace gyrocal;
using namespace gyrocal::drivers;

// Says "connected" through the logger its host lends it, as a real driver reports its link.
class FakeTable final : public Turntable {
  public:
    FakeTable(std::string n, std::shared_ptr<spdlog::logger> log)
        : Turntable(std::move(n)), log_(std::move(log)) {}

  protected:
    Result<void> do_connect() override {
        log_->info("connected to nothing");
        return {};
    }
    void do_disconnect() override {}
    Result<void> do_zero() override { return {}; }
    Result<void> do_move_to(Angle, AngularRate) override { return {}; }
    Result<void> do_move_by(Angle, AngularRate) override { return {}; }
    Result<void> do_spin(AngularRate) override { return {}; }
    Result<void> do_stop() override { return {}; }
    Result<void> do_emergency_stop() override { return {}; }
    Result<void> do_clear_fault() override { return {}; }
    Result<TablePosition> do_position() override { return TablePosition{}; }
    Result<TableStatus> do_status() override { return TableStatus{}; }
    Result<Pointing> do_pointing() override { return Pointing::up; }

  private:
    std::shared_ptr<spdlog::logger> log_;
};

Device* create_good(const FactoryArgs* a, DiagnosticSink* sink) {
    return guarded_create(a, sink, [](const FactoryArgs& args, DiagnosticSink&) -> Device* {
        return new FakeTable(args.instance, args.host->logger(args.instance));
    });
}

Device* create_throwing(const FactoryArgs* a, DiagnosticSink* sink) {
    return guarded_create(a, sink, [](const FactoryArgs&, DiagnosticSink&) -> Device* {
        throw std::runtime_error("cannot open /dev/ttyS9: no such device");
    });
}

Device* create_silent_failure(const FactoryArgs*, DiagnosticSink*) {
    return nullptr;
}

#ifndef FAKE_TYPE
#define FAKE_TYPE "fake-turntable"
#endif
#ifndef FAKE_ABI
#define FAKE_ABI kPluginAbiVersion
#endif

constexpr gyrocal_factory_v1 kFactories[] = {
    {FAKE_TYPE, static_cast<int>(DeviceKind::turntable), "a turntable that does nothing", "(none)",
     &create_good},
    {FAKE_TYPE "-throwing", static_cast<int>(DeviceKind::turntable), "a factory that throws",
     "(none)", &create_throwing},
    {FAKE_TYPE "-silent", static_cast<int>(DeviceKind::turntable),
     "a factory that fails without saying why", "(none)", &create_silent_failure},
};

constexpr gyrocal_plugin_v1 kPlugin = {FAKE_ABI, kPluginAbiStamp, "fake", std::size(kFactories),
                                       kFactories};

}  // namespace

#ifndef FAKE_NO_ENTRY
GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() {
    return &kPlugin;
}
#else
GYROCAL_PLUGIN_EXPORT int not_the_entry_point() {
    return kPlugin.abi_version == 0 ? 1 : 0;
}
#endif
