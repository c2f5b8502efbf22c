#pragma once
// The station key at gyrocald's start (issue 30 item 2): loaded from config.station_key, or made
// there when absent, and installed for every Journal of the process (journal::set_station_key)
// before the journal is opened, so no head is ever committed unsigned. Called once, from main().

#include "gyrocal/daemon/config.hpp"

namespace gyrocal::daemon {

// False (logged, with the fix) for a key file the daemon must refuse: readable by others,
// unreadable, or no Ed25519 key.
bool install_station_key(const DaemonConfig& config);

}  // namespace gyrocal::daemon
