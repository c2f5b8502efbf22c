// gyrocal-sim: the simulated station behind its real wire protocols, in one process.
//
//   gyrocal-sim --config config/sim.yaml [--speed N | --realtime] [--decoupled]
//
// Starts every server the config enables, prints one JSON line naming the endpoints, serves
// until SIGINT or SIGTERM, then exits 0. A bad config is reported at file:line:column, exit 2.

#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <system_error>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/sim/sim_config.hpp"
#include "gyrocal/sim/sim_servers.hpp"

namespace {

constexpr int kExitBadInput = 2;

void usage(std::ostream& out) {
    out << "usage: gyrocal-sim --config FILE [--speed N | --realtime] [--decoupled]\n"
           "  --speed N     station time runs N times faster than wall time (N > 0)\n"
           "  --realtime    station time is wall time (the default)\n"
           "  --decoupled   sim.coupled_trigger: false whatever the config says: the table\n"
           "                latches only when told, the gyro only on its own trigger\n";
}

std::filesystem::path make_runtime_dir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "gyrocal-sim-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
        throw std::system_error(errno, std::generic_category(), "mkdtemp");
    }
    return pattern;
}

}  // namespace

int main(int argc, char** argv) {
    std::optional<std::string> config_path;
    double speed = 1.0;
    bool decoupled = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--config" && i + 1 < argc) {
            config_path = argv[++i];
        } else if (a == "--speed" && i + 1 < argc) {
            const std::string v = argv[++i];
            const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), speed);
            if (ec != std::errc{} || ptr != v.data() + v.size() || !(speed > 0.0) ||
                !std::isfinite(speed)) {
                std::cerr << "gyrocal-sim: --speed: expected a positive number, got '" << v
                          << "'\n";
                return kExitBadInput;
            }
        } else if (a == "--realtime") {
            speed = 1.0;
        } else if (a == "--decoupled") {
            decoupled = true;
        } else if (a == "--help" || a == "-h") {
            usage(std::cout);
            return 0;
        } else {
            std::cerr << "gyrocal-sim: unexpected argument '" << a << "'\n";
            usage(std::cerr);
            return kExitBadInput;
        }
    }
    if (!config_path) {
        usage(std::cerr);
        return kExitBadInput;
    }

    // Block the stop signals before any server thread starts, so every thread inherits the
    // mask and sigwait below is the only receiver.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

    std::filesystem::path runtime_dir;
    try {
        gyrocal::sim::SimConfig config = gyrocal::sim::load_sim_config(*config_path);
        if (decoupled) {
            config.params.coupled_trigger = false;
        }
        runtime_dir = make_runtime_dir();
        std::unique_ptr<gyrocal::Clock> clock;
        if (speed == 1.0) {
            clock = std::make_unique<gyrocal::RealClock>();
        } else {
            clock = std::make_unique<gyrocal::ScaledClock>(speed);
        }
        gyrocal::sim::SimServers servers(config, *clock, runtime_dir);
        const auto& e = servers.endpoints();
        nlohmann::ordered_json line;
        const auto put = [&](const char* key, const std::optional<std::string>& v) {
            line[key] = v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
        };
        put("modbus_tcp", e.modbus_tcp);
        put("modbus_rtu", e.modbus_rtu);
        put("line", e.line);
        put("serial_gyro", e.serial_gyro);
        put("env_rtu", e.env_rtu);
        put("can", e.can);
        line["can_carrier"] = config.servers.can_carrier;
        line["turntable_unit_id"] = config.servers.turntable_unit_id;
        line["env_unit_id"] = config.servers.env_unit_id;
        line["speed"] = speed;
        line["seed"] = config.params.seed;
        line["coupled_trigger"] = config.params.coupled_trigger;
        line["pid"] = ::getpid();
        std::cout << line.dump() << std::endl;

        int sig = 0;
        sigwait(&stop_signals, &sig);
        servers.stop();
        std::cerr << "gyrocal-sim: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ": stopped\n";
    } catch (const gyrocal::InputError& e) {
        for (const auto& d : e.diagnostics()) {
            std::cerr << "error: " << d.describe() << "\n";
        }
        return kExitBadInput;
    } catch (const std::exception& e) {
        std::cerr << "gyrocal-sim: " << e.what() << "\n";
        if (!runtime_dir.empty()) {
            std::filesystem::remove_all(runtime_dir);
        }
        return 1;
    }
    std::filesystem::remove_all(runtime_dir);
    return 0;
}
