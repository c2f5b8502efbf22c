#pragma once
// Helpers for the CAN driver tests: collecting streamed samples while the simulator's server
// thread catches up with virtual time (a real-time wait in the test, never in the driver).

#include <chrono>
#include <thread>
#include <vector>

#include "gyrocal/api/gyro_daq.hpp"

namespace gyrocal::drivers::test {

// Takes samples until `out` holds at least `want` or `real_ms` of real time passed; then
// (with `settle`) keeps reading briefly so that a surplus sample would be seen too.
inline void collect(GyroDaq& gyro, std::vector<GyroSample>& out, std::size_t want,
                    int real_ms = 3000, bool settle = false) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(real_ms);
    while (out.size() < want && std::chrono::steady_clock::now() < deadline) {
        auto s = gyro.take_samples();
        if (!s) {
            return;
        }
        out.insert(out.end(), s.value().begin(), s.value().end());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (settle) {
        for (int i = 0; i < 30; ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            auto s = gyro.take_samples();
            if (s) {
                out.insert(out.end(), s.value().begin(), s.value().end());
            }
        }
    }
}

}  // namespace gyrocal::drivers::test
