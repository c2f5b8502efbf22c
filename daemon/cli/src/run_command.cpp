// `gyrocal run --station S --procedure P --out DIR`: a calibration in-process, without the
// daemon, for the demo and for scripts. Writes DIR/raw.csv (every reading, the `gyrocal
// analyze` format) as soon as the run ends, then DIR/results.json (the analysis of the items
// the procedure lists, plus the session's identity) and DIR/certificate.pdf, each atomically.

#include <spdlog/logger.h>
#include <spdlog/sinks/ostream_sink.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/journal/station_key.hpp"
#include "gyrocal/outputs/outputs.hpp"
#include "gyrocal/report/appendix_b_table.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/results_json.hpp"
#include "gyrocal/runner/runner.hpp"
#include "gyrocal/session/record_outputs.hpp"
#include "gyrocal/station/laboratory.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::cli {

namespace {

// What the parser does not check: the texts the certificate prints, and the date's form.
std::optional<std::string> check(const RunArgs& a) {
    for (const auto& [name, text] :
         {std::pair{"--customer", &a.customer},
          std::pair{"--customer-address", &a.customer_address},
          std::pair{"--manufacturer", &a.manufacturer}, std::pair{"--operator", &a.operator_name},
          std::pair{"--instrument-model", &a.instrument_model},
          std::pair{"--instrument-serial", &a.instrument_serial}}) {
        if (text->size() > 256 || std::any_of(text->begin(), text->end(), [](char c) {
                return static_cast<unsigned char>(c) < 0x20 || c == 0x7F;
            })) {
            return std::string{name} + ": at most 256 bytes, without control characters";
        }
    }
    if (!a.date.empty() && !station::is_iso_date(a.date)) {
        return "--date " + a.date + ": expected a date YYYY-MM-DD";
    }
    return std::nullopt;
}

std::string hms(double s) {
    const auto total = static_cast<long long>(std::llround(std::max(0.0, s)));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lldh%02lldm%02llds", total / 3600, (total / 60) % 60,
                  total % 60);
    return buf;
}

void print_diagnostics(const InputError& e, std::ostream& err) {
    for (const auto& d : e.diagnostics()) {
        err << "error: " << d.describe() << "\n";
    }
}

// "station time 12.43 s: opening the devices 0.42 s, the procedure 12.01 s against its plan
// of 12.00 s (1.001 x)": what a commissioning run is judged by (docs/connecting.md).
void print_timing(double opened_s, double end_s, double plan_s, std::ostream& err) {
    const double procedure_s = end_s - opened_s;
    char line[200];
    std::snprintf(line, sizeof line,
                  "station time %.2f s: opening the devices %.2f s, the procedure %.2f s against "
                  "its plan of %.2f s",
                  end_s, opened_s, procedure_s, plan_s);
    err << line;
    if (plan_s > 0.0) {
        std::snprintf(line, sizeof line, " (%.3f x)", procedure_s / plan_s);
        err << line;
    }
    err << "\n";
}

// Runs the plan and writes its outputs. From here on the table may move, so nothing is bad
// input any more: every failure exits 1, after raw.csv has every reading taken.
int run_and_write(const RunArgs& a, const engine::Plan& plan, const station::Station& st,
                  const std::optional<station::Laboratory>& lab,
                  const std::vector<report::OverrideRecord>& overrides,
                  const std::string& procedure_text, drivers::StationDevices& devices, Clock& clock,
                  const std::filesystem::path& dir, std::ostream& out, std::ostream& err) {
    runner::Runner run(plan, st.limits, devices, clock);
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    std::size_t last_run = engine::kNoRun;
    int last_percent = -1;
    run.on_progress([&](const runner::Progress& p) {
        const int percent = static_cast<int>(p.percent);
        if (p.run == last_run && percent == last_percent) {
            return;
        }
        last_run = p.run;
        last_percent = percent;
        char line[256];
        std::snprintf(line, sizeof line, "[%3d%%] run %zu/%zu, %zu readings, ETA %s: %s", percent,
                      p.run == engine::kNoRun ? 0 : p.run + 1, p.runs, p.readings,
                      hms(p.eta_s).c_str(), p.step.c_str());
        err << (tty ? "\r\033[K" : "") << line << (tty ? "" : "\n");
    });
    run.on_prompt([&](const std::string& text) {
        if (a.yes) {
            err << "\nprompt: " << text << " (--yes: confirmed)\n";
            return true;
        }
        if (::isatty(STDIN_FILENO) == 0) {
            err << "\nprompt: " << text << " (no operator: refusing)\n";
            return false;
        }
        err << "\n" << text << " [y/N] ";
        std::string answer;
        std::getline(std::cin, answer);
        return answer == "y" || answer == "Y" || answer == "yes";
    });
    // Issue 27 item 1: a static record's chunks, kept for DIR/static.csv (no journal here).
    std::vector<journal::StaticChunkRecord> chunks;
    run.on_static_chunk([&](const runner::StaticChunk& c) -> Result<void> {
        chunks.push_back({plan.runs[c.run].key,
                          static_cast<std::int64_t>(c.record),
                          c.segment,
                          c.chunk,
                          c.first_sample,
                          c.rate_hz,
                          c.t0_s,
                          c.counts,
                          {}});
        return {};
    });
    std::optional<std::string> failed;  // the run's error line
    try {
        if (auto r = run.run(); !r) {
            failed = "error: " + r.error().describe();
        }
    } catch (const std::exception& e) {
        failed = std::string{"gyrocal: internal error: "} + e.what();
    }
    if (tty) {
        err << "\n";
    }
    // Opening the devices (connects, init sequences such as a reference move) is station
    // time the plan does not hold: the procedure is timed from its first op (issue 28).
    if (!failed) {
        print_timing(seconds_between(Clock::time_point{}, run.ops_started()),
                     seconds_between(Clock::time_point{}, clock.now()),
                     engine::estimate_duration(plan, st.limits), err);
    }

    outputs::OutputsInput in;
    in.plan = &plan;
    in.station = &st;
    in.procedure_text = procedure_text;
    in.identity = {a.session_id, a.instrument_model, a.instrument_serial, a.operator_name,
                   a.date.empty() ? outputs::utc_date() : a.date};
    in.certificate.language = *report::parse_language(a.language);
    in.certificate.laboratory = lab ? &*lab : nullptr;
    in.certificate.customer = {a.customer, a.customer_address};
    in.certificate.instrument_manufacturer = a.manufacturer;
    in.certificate.overrides = overrides;
    in.certificate.recalibration_interval_months = a.recalibration_months;
    in.certificate.station_key_fingerprint = a.station_key_fingerprint;
    in.readings = run.readings();
    in.flags = run.flags();
    in.static_record = session::static_record_of(chunks, &st);
    in.conditions = run.conditions();
    in.virtual_clock = clock.is_virtual();
    in.station_time_s = seconds_between(Clock::time_point{}, clock.now());
    // The readings first, whatever becomes of the analysis; no results of an earlier run are
    // left beside them.
    const std::filesystem::path raw = dir / "raw.csv";
    std::error_code ec;
    std::filesystem::remove(dir / "results.json", ec);
    std::filesystem::remove(dir / "certificate.pdf", ec);
    std::filesystem::remove(dir / "certificate.xml", ec);
    std::filesystem::remove(dir / "static.csv", ec);
    if (!chunks.empty()) {
        const auto segments = journal::join_static_chunks(chunks);
        const auto longest = segments ? journal::longest_segment(segments.value()) : std::nullopt;
        if (longest && !write_atomically(dir / "static.csv", journal::static_csv(*longest), err)) {
            return kExitFailure;
        }
    }
    if (!write_atomically(raw, outputs::raw_csv(a.session_id, plan, in.readings), err)) {
        if (failed) {
            err << *failed << "\n";
        }
        return kExitFailure;
    }
    const std::string kept =
        "the " + std::to_string(in.readings.size()) + " readings taken are in " + raw.string();
    if (failed) {
        err << *failed << "\n" << kept << "\n";
        return kExitFailure;
    }
    // The same outputs, byte for byte, as the daemon makes from its journal.
    std::optional<outputs::Outputs> made;
    try {
        auto o = outputs::make_outputs(in);
        if (o) {
            made = std::move(o).value();
        } else {
            err << "error: " << o.error().describe() << "\n";
        }
    } catch (const InputError& e) {
        print_diagnostics(e, err);
    } catch (const std::exception& e) {
        err << "gyrocal: internal error: " << e.what() << "\n";
    }
    if (!made) {
        err << "the analysis failed: " << kept << "; no results.json or certificate.pdf\n";
        return kExitFailure;
    }
    const outputs::Outputs& o = *made;
    const std::string pdf(o.certificate_pdf.begin(), o.certificate_pdf.end());
    if (!write_atomically(dir / "results.json", o.results_json, err) ||
        !write_atomically(dir / "certificate.pdf", pdf, err) ||
        !write_atomically(dir / "certificate.xml", o.certificate_xml, err)) {
        return kExitFailure;
    }
    if (a.json) {
        out << o.results_json;
    } else {
        report::write_appendix_b_table(out, o.analysed);
        out << "\nwrote " << raw.string() << ", " << (dir / "results.json").string() << ", "
            << (dir / "certificate.pdf").string() << " and " << (dir / "certificate.xml").string()
            << "\n";
    }
    return kExitOk;
}

}  // namespace

int run_command(RunArgs a, std::ostream& out, std::ostream& err) {
    if (const auto problem = check(a)) {
        return usage_error(err, "run", *problem);
    }
    if (a.station_key) {
        const auto key = journal::load_public_key(*a.station_key);
        if (!key) {
            return usage_error(err, "run", key.error().message);
        }
        a.station_key_fingerprint = journal::key_fingerprint(key.value());
    }
    try {
        drivers::PluginRegistry registry;
        for (const auto& e :
             registry.load_directory(a.plugins ? std::filesystem::path{*a.plugins}
                                               : drivers::PluginRegistry::default_directory())) {
            err << "warning: " << e.message << "\n";
        }
        // Everything that can be wrong with the inputs is found before anything moves: the
        // station checked whole (its devices made, not connected), the procedure against it.
        const station::Station st = station::load_station(a.station, &registry);
        const engine::CompileResult compiled = engine::compile_procedure(a.procedure, st.limits);
        if (!compiled.ok()) {
            for (const auto& d : compiled.errors) {
                err << "error: " << d.describe() << "\n";
            }
            return kExitBadInput;
        }
        std::optional<station::Laboratory> lab;
        if (!a.laboratory.empty()) {
            lab = station::load_laboratory(a.laboratory);
        }
        // A standard past its due date stops the calibration before anything moves, unless
        // the operator overrides it with a reason, which the certificate then states.
        const std::string today = a.date.empty() ? outputs::utc_date() : a.date;
        std::vector<report::OverrideRecord> overrides;
        const auto due = station::standards_due(st.standards, today);
        for (const auto& d : due) {
            if (!a.override_reason) {
                err << "error: " << st.file << ": " << station::describe_due(d)
                    << ": a standard past its due date is refused\n";
            } else {
                overrides.push_back(
                    {station::describe_due(d), *a.override_reason, a.operator_name});
                err << "warning: " << station::describe_due(d) << ": overridden ("
                    << *a.override_reason << ")\n";
            }
        }
        if (!due.empty() && !a.override_reason) {
            err << "gyrocal run: --override REASON runs it, and the certificate says so\n";
            return kExitBadInput;
        }
        // What the results record is what was compiled, not what the files say hours later.
        const std::string procedure_text = outputs::procedure_text(compiled.plan);
        // A simulated station runs in virtual time: hours of dwell in seconds.
        std::unique_ptr<Clock> clock;
        if (st.simulated) {
            clock = std::make_unique<VirtualClock>();
        } else {
            clock = std::make_unique<RealClock>();
        }
        // The devices log to stderr, "warning: turntable: …", among the run's own lines.
        auto device_log = std::make_shared<spdlog::logger>(
            "", std::make_shared<spdlog::sinks::ostream_sink_mt>(err, true));
        device_log->set_pattern("%l: %n: %v");
        drivers::StationDevices devices = station::make_devices(st, registry, *clock, device_log);
        const std::filesystem::path dir = a.out;
        std::filesystem::create_directories(dir);
        if (a.session_id.empty()) {
            const auto now = std::chrono::system_clock::now().time_since_epoch();
            a.session_id =
                "run-" +
                std::to_string(std::chrono::duration_cast<std::chrono::seconds>(now).count());
        }
        return run_and_write(a, compiled.plan, st, lab, overrides, procedure_text, devices, *clock,
                             dir, out, err);
    } catch (const InputError& e) {
        print_diagnostics(e, err);
        return kExitBadInput;
    }
}

}  // namespace gyrocal::cli
