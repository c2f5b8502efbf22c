#include "station_key_start.hpp"

#include <spdlog/spdlog.h>

#include <memory>
#include <system_error>

#include "gyrocal/journal/station_key.hpp"

namespace gyrocal::daemon {

bool install_station_key(const DaemonConfig& config) {
    const auto& file = config.station_key;
    std::error_code ec;
    const bool absent = !std::filesystem::exists(std::filesystem::symlink_status(file, ec));
    auto key = absent ? journal::StationKey::create(file) : journal::StationKey::load(file);
    if (!key) {
        spdlog::critical("station key: {}", key.error().message);
        return false;
    }
    if (absent) {
        // The package's postinst makes the key at install; a daemon started without one makes
        // its own rather than commit heads nobody signed. A key that went missing is a new key:
        // verify names which key signed each head.
        spdlog::warn("station key: made a new one at {} ({}); keep {}.pub to verify its records",
                     file.string(), journal::grouped_fingerprint(key.value().fingerprint()),
                     file.string());
    } else {
        spdlog::info("station key: {} ({})", file.string(),
                     journal::grouped_fingerprint(key.value().fingerprint()));
    }
    journal::set_station_key(std::make_shared<const journal::StationKey>(std::move(key.value())));
    return true;
}

}  // namespace gyrocal::daemon
