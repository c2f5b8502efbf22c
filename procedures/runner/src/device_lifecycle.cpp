#include "gyrocal/runner/device_lifecycle.hpp"

#include <algorithm>

namespace gyrocal::runner {

Error DeviceFailure::error() const {
    return make_error(cause.code, device + ": " + step + ": " + cause.message);
}

bool is_link_error(Errc code) {
    return code == Errc::io || code == Errc::timeout || code == Errc::protocol;
}

namespace {

// One step of one device under the policy's retries; the failure when its last try failed.
template <class Step>
std::optional<DeviceFailure> attempt(drivers::Device& d, const char* name,
                                     const LifecyclePolicy& policy, Clock* clock, Step&& step) {
    const int tries = std::max(policy.attempts, 1);
    for (int n = 1;; ++n) {
        auto r = step();
        if (r) {
            return std::nullopt;
        }
        if (n >= tries || !is_link_error(r.error().code)) {
            return DeviceFailure{d.name(), name, n, r.error()};
        }
        if (clock != nullptr && policy.retry_delay > Clock::duration::zero()) {
            clock->sleep_for(policy.retry_delay);
        }
    }
}

}  // namespace

std::optional<DeviceFailure> bring_up(const std::vector<drivers::Device*>& devices,
                                      const LifecyclePolicy& policy, Clock* clock) {
    for (drivers::Device* d : devices) {
        if (d->state() == drivers::DeviceState::active) {
            continue;  // a resumed runner on the devices of the last one
        }
        if (policy.restart) {
            d->disconnect();
        }
        if (auto f = attempt(*d, "connect", policy, clock, [d] { return d->connect(); })) {
            return f;
        }
        if (!policy.activate) {
            continue;
        }
        if (auto f = attempt(*d, "activate", policy, clock, [d] { return d->activate(); })) {
            return f;
        }
    }
    return std::nullopt;
}

void let_go(const std::vector<drivers::Device*>& devices) {
    for (drivers::Device* d : devices) {
        d->disconnect();
    }
}

}  // namespace gyrocal::runner
