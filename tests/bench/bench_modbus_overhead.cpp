// The per-read overhead of modbus-turntable (issue 4, target ≤ 1.2): N position() calls through
// the driver against N bare modbus_read_registers of the same four registers (position_deg,
// 2…5) with libmodbus, on one simulated controller over Modbus TCP on loopback, in one run.
// The two loops alternate in rounds so that drift of the machine falls on both alike.
//
//   bench_modbus_overhead [N]   (default 20000)

#include <modbus/modbus.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/drivers/modbus/modbus_turntable.hpp"
#include "gyrocal/sim/modbus_server.hpp"
#include "quiet_params.hpp"

namespace {

using namespace gyrocal;
using Steady = std::chrono::steady_clock;

constexpr int kRounds = 10;

double seconds(Steady::duration d) {
    return std::chrono::duration<double>(d).count();
}

}  // namespace

int main(int argc, char** argv) {
    const long n = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 20000;
    if (n < kRounds) {
        std::fprintf(stderr, "usage: bench_modbus_overhead [N >= %d]\n", kRounds);
        return 2;
    }
    const std::string map_file =
        std::string{GYROCAL_SOURCE_DIR} + "/config/protocols/turntable-modbus.yaml";

    VirtualClock clock;
    sim::SimStation station(sim::test::quiet_params(), clock);
    sim::TurntableRegisters regs(station, protocol::load_register_map(map_file));
    sim::LinkFaults faults;
    auto server = sim::ModbusServer::tcp(regs, faults, "127.0.0.1", 0);
    server->start();

    drivers::modbus::TurntableConfig config;
    config.link.port = server->port();
    config.map = protocol::load_register_map(map_file);
    drivers::modbus::ModbusTurntable table("turntable", std::move(config), clock);
    if (auto r = table.connect(); !r) {
        std::fprintf(stderr, "driver connect: %s\n", r.error().describe().c_str());
        return 1;
    }

    modbus_t* bare = modbus_new_tcp("127.0.0.1", server->port());
    if (bare == nullptr || modbus_set_response_timeout(bare, 0, 500000) != 0 ||
        modbus_connect(bare) != 0) {
        std::fprintf(stderr, "bare connect: %s\n", modbus_strerror(errno));
        return 1;
    }
    // The same registers the driver reads for position(): position_deg, 4 words at 2.
    const protocol::RegisterMap map = protocol::load_register_map(map_file);
    const protocol::RegisterField& position = map.at("position_deg");
    const int address = position.address;
    const int count = static_cast<int>(protocol::word_count(position.type));

    const long per_round = n / kRounds;
    Steady::duration driver_time{};
    Steady::duration bare_time{};
    std::array<std::uint16_t, 4> words{};
    double sink = 0.0;
    // One warm-up round of each, not timed.
    for (int round = -1; round < kRounds; ++round) {
        auto t0 = Steady::now();
        for (long i = 0; i < per_round; ++i) {
            auto p = table.position();
            if (!p) {
                std::fprintf(stderr, "driver read: %s\n", p.error().describe().c_str());
                return 1;
            }
            sink += p.value().angle.deg();
        }
        auto t1 = Steady::now();
        for (long i = 0; i < per_round; ++i) {
            if (modbus_read_registers(bare, address, count, words.data()) != count) {
                std::fprintf(stderr, "bare read: %s\n", modbus_strerror(errno));
                return 1;
            }
            sink += words[0];
        }
        auto t2 = Steady::now();
        if (round >= 0) {
            driver_time += t1 - t0;
            bare_time += t2 - t1;
        }
    }
    const auto reads = static_cast<double>(per_round * kRounds);
    const double driver_us = seconds(driver_time) / reads * 1e6;
    const double bare_us = seconds(bare_time) / reads * 1e6;
    const double ratio = driver_us / bare_us;
    std::printf("modbus-turntable position(): %.2f us/read\n", driver_us);
    std::printf("bare modbus_read_registers:  %.2f us/read\n", bare_us);
    std::printf("ratio: %.3f (target <= 1.2) %s  [%ld reads each, checksum %g]\n", ratio,
                ratio <= 1.2 ? "ok" : "ABOVE TARGET", per_round * kRounds, sink * 0.0);
    const auto stats = table.stats();
    std::printf("driver stats: %llu requests, %llu errors, max latency %.3f ms\n",
                static_cast<unsigned long long>(stats.requests),
                static_cast<unsigned long long>(stats.errors), stats.max_latency_ms);

    modbus_close(bare);
    modbus_free(bare);
    table.disconnect();
    server->stop();
    return 0;
}
