#include "gyrocal/drivers/serial/modem_trigger.hpp"

#include <chrono>

namespace gyrocal::drivers::serial {

ModemTrigger::ModemTrigger(std::string name, ModemTriggerParams params, Clock& clock)
    : TriggerTimer(std::move(name)), params_(std::move(params)), clock_(clock) {}

ModemTrigger::~ModemTrigger() {
    if (link_.is_open()) {
        (void)drive(false);
    }
    link_.close();
}

Result<void> ModemTrigger::drive(bool pulse) {
    return link_.set_modem_line(params_.line, pulse != params_.active_low);
}

Result<void> ModemTrigger::do_connect() {
    link_.close();
    // The baud rate is irrelevant to a modem line; 9600 is accepted by every UART.
    if (auto r = link_.open(params_.device, 9600); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return r;
    }
    if (auto r = drive(false); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        link_.close();
        return make_error(r.error().code, name() + ": " + r.error().message);
    }
    return {};
}

void ModemTrigger::do_disconnect() {
    if (link_.is_open()) {
        (void)drive(false);
    }
    link_.close();
}

Result<TriggerEvent> ModemTrigger::do_fire(std::uint32_t id) {
    update_stats([](DeviceStats& s) { ++s.requests; });
    if (auto r = drive(true); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        link_.close();
        return fail(make_error(
            r.error().code, name() + ": trigger " + std::to_string(id) + ": " + r.error().message));
    }
    // The trigger's instant is the leading edge.
    const TriggerEvent event{id, clock_.now()};
    clock_.sleep_for(std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double, std::milli>(params_.pulse_ms)));
    if (auto r = drive(false); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        link_.close();
        return fail(make_error(r.error().code, name() + ": releasing the line after trigger " +
                                                   std::to_string(id) + ": " + r.error().message));
    }
    return event;
}

}  // namespace gyrocal::drivers::serial
