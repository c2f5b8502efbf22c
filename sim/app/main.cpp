// gyrocal-sim: the simulated station behind its real wire protocols, in one process.
//
//   gyrocal-sim --config config/sim.yaml [--speed N | --realtime] [--decoupled] [--record DIR]
//   gyrocal-sim --replay DIR
//
// Starts every server the config enables (or, with --replay, one replayer per capture in
// DIR), prints one JSON line naming the endpoints, serves until SIGINT or SIGTERM, then exits
// 0. A bad config or capture is reported at file:line:column, exit 2. A replay the host
// diverged from, or did not finish, exits 3 (docs/simulator.md "Record and replay").

#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/sim/capture.hpp"
#include "gyrocal/sim/replay.hpp"
#include "gyrocal/sim/sim_config.hpp"
#include "gyrocal/sim/sim_servers.hpp"
#include "recording.hpp"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitReplayDiverged = 3;

// --speed N: N > 0.
const CLI::Validator kPositive{[](std::string& value) {
                                   double n = 0.0;
                                   const auto [ptr, ec] = std::from_chars(
                                       value.data(), value.data() + value.size(), n);
                                   if (ec != std::errc{} || ptr != value.data() + value.size() ||
                                       !(n > 0.0) || !std::isfinite(n)) {
                                       return "expected a positive number, got '" + value + "'";
                                   }
                                   return std::string{};
                               },
                               "", "positive"};

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    ::gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

void print_endpoints(const gyrocal::sim::SimEndpoints& e, nlohmann::ordered_json& line) {
    // One key per link of the table (sim/links), in its order.
    for (const gyrocal::sim::LinkInfo& link : gyrocal::sim::kLinks) {
        const std::optional<std::string>& v = e[link.link];
        line[std::string{link.name}] =
            v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    }
}

sigset_t block_stop_signals() {
    // Blocked before any server thread starts, so every thread inherits the mask and sigwait
    // is the only receiver.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    return stop_signals;
}

// --replay DIR: every DIR/*.capture, each on its own endpoint.
int replay(const std::filesystem::path& dir, const std::filesystem::path& runtime_dir,
           const sigset_t& stop_signals) {
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
        if (entry.path().extension() == ".capture") {
            files.push_back(entry.path());
        }
    }
    if (ec) {
        throw gyrocal::InputError(
            gyrocal::Diagnostic{{dir.string(), 0, 0}, "", "cannot read: " + ec.message()});
    }
    if (files.empty()) {
        throw gyrocal::InputError(
            gyrocal::Diagnostic{{dir.string(), 0, 0}, "", "no *.capture files to replay"});
    }
    std::sort(files.begin(), files.end());
    std::vector<gyrocal::sim::Capture> captures;
    std::vector<gyrocal::Diagnostic> problems;
    for (const auto& f : files) {
        try {
            captures.push_back(gyrocal::sim::read_capture(f));
        } catch (const gyrocal::InputError& e) {
            problems.insert(problems.end(), e.diagnostics().begin(), e.diagnostics().end());
        }
    }
    if (!problems.empty()) {
        throw gyrocal::InputError(std::move(problems));
    }
    std::mutex report_mutex;
    const auto report = [&report_mutex](const std::string& message) {
        std::lock_guard lock(report_mutex);
        std::cerr << "gyrocal-sim: replay: " << message << std::endl;
    };
    std::vector<std::unique_ptr<gyrocal::sim::ReplayServer>> servers;
    gyrocal::sim::SimEndpoints e;
    for (auto& c : captures) {
        const std::string link = c.header.link;
        for (const auto& s : servers) {
            if (s->link() == link) {
                throw std::runtime_error(c.file + ": a second capture of link " + link);
            }
        }
        servers.push_back(
            std::make_unique<gyrocal::sim::ReplayServer>(std::move(c), runtime_dir, report));
        // read_capture has checked that the link is one of the table's.
        if (auto* endpoint = e.find(link)) {
            *endpoint = servers.back()->endpoint();
        }
    }
    nlohmann::ordered_json line;
    print_endpoints(e, line);
    line["can_carrier"] = e[gyrocal::sim::Link::can] ? nlohmann::ordered_json("unix")
                                                     : nlohmann::ordered_json(nullptr);
    line["replay"] = dir.string();
    line["pid"] = ::getpid();
    for (const auto& s : servers) {
        s->start();
    }
    std::cout << line.dump() << std::endl;

    int sig = 0;
    sigwait(&stop_signals, &sig);
    bool ok = true;
    for (const auto& s : servers) {
        s->stop();
        ok = ok && s->complete() && !s->failed();
        report(s->summary());
    }
    std::cerr << "gyrocal-sim: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ": stopped\n";
    return ok ? 0 : kExitReplayDiverged;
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
    std::optional<std::string> record_dir;
    std::optional<std::string> replay_dir;
    double speed = 1.0;
    bool decoupled = false;
    bool speed_given = false;
    CLI::App app{
        "gyrocal-sim: the simulated station (turntable, gyro, environment) on its "
        "endpoints",
        "gyrocal-sim"};
    app.footer(
        "Either gyrocal-sim --config FILE [--speed N | --realtime] [--decoupled] "
        "[--record DIR]\nor     gyrocal-sim --replay DIR\n");
    const auto optional_text = [&app](const std::string& name, std::optional<std::string>& target,
                                      const std::string& description) {
        return app.add_option_function<std::string>(
            name, [&target](const std::string& value) { target = value; }, description);
    };
    optional_text("--config", config_path, "the simulator's configuration")->type_name("FILE");
    CLI::Option* speed_option =
        app.add_option("--speed", speed, "station time runs N times faster than wall time")
            ->type_name("N")
            ->check(kPositive);
    bool realtime = false;  // the default: nothing to do but exclude --speed
    app.add_flag("--realtime", realtime, "station time is wall time (the default)")
        ->excludes(speed_option);
    app.add_flag("--decoupled", decoupled,
                 "sim.coupled_trigger: false whatever the config says: the table latches only "
                 "when told, the gyro only on its own trigger");
    optional_text("--record", record_dir, "write every wire exchange to DIR/<link>.capture")
        ->type_name("DIR");
    optional_text("--replay", replay_dir, "serve the captures of DIR back on their endpoints")
        ->type_name("DIR");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        return 0;
    } catch (const CLI::ParseError& e) {
        std::cerr << "gyrocal-sim: " << e.what() << "\nsee 'gyrocal-sim --help'\n";
        return kExitBadInput;
    }
    speed_given = speed_option->count() > 0 || decoupled;
    if (replay_dir && (config_path || record_dir || speed_given)) {
        std::cerr << "gyrocal-sim: --replay takes no --config, --record or --speed: the "
                     "captures say what was recorded and on which clock\n";
        return kExitBadInput;
    }
    if (!config_path && !replay_dir) {
        std::cerr << app.help();
        return kExitBadInput;
    }

    const sigset_t stop_signals = block_stop_signals();

    std::filesystem::path runtime_dir;
    try {
        if (replay_dir) {
            runtime_dir = make_runtime_dir();
            const int rc = replay(*replay_dir, runtime_dir, stop_signals);
            std::filesystem::remove_all(runtime_dir);
            return rc;
        }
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
        std::unique_ptr<gyrocal::sim::SimServers> servers;
        std::unique_ptr<gyrocal::sim::RecordingServers> recording;
        if (record_dir) {
            gyrocal::sim::RecordingProvenance p;
            p.config = *config_path;
            p.config_sha256 = config.sha256;
            std::ostringstream clock_name;
            clock_name << "scaled " << speed;
            p.clock = speed == 1.0 ? "real" : clock_name.str();
            p.date = utc_now();
            recording = std::make_unique<gyrocal::sim::RecordingServers>(
                config, *clock, runtime_dir, *record_dir, p);
            for (const auto& n : recording->not_recorded()) {
                std::cerr << "gyrocal-sim: --record: " << n << " is served but not recorded\n";
            }
        } else {
            servers = std::make_unique<gyrocal::sim::SimServers>(config, *clock, runtime_dir);
        }
        const auto& e = recording ? recording->endpoints() : servers->endpoints();
        nlohmann::ordered_json line;
        print_endpoints(e, line);
        line["can_carrier"] = config.servers.can_carrier;
        line["turntable_unit_id"] = config.servers.turntable_unit_id;
        line["env_unit_id"] = config.servers.env_unit_id;
        line["speed"] = speed;
        line["seed"] = config.params.seed;
        line["coupled_trigger"] = config.params.coupled_trigger;
        if (record_dir) {
            line["record"] = *record_dir;
        }
        line["pid"] = ::getpid();
        std::cout << line.dump() << std::endl;

        int sig = 0;
        sigwait(&stop_signals, &sig);
        if (recording) {
            recording->stop();
            for (const auto& c : recording->captures()) {
                std::cerr << "gyrocal-sim: recorded " << c.string() << "\n";
            }
        } else {
            servers->stop();
        }
        std::cerr << "gyrocal-sim: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ": stopped\n";
    } catch (const gyrocal::InputError& e) {
        for (const auto& d : e.diagnostics()) {
            std::cerr << "error: " << d.describe() << "\n";
        }
        if (!runtime_dir.empty()) {
            std::filesystem::remove_all(runtime_dir);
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
