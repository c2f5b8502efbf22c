// `gyrocal allan FILE.csv [--counts-per-deg K | --station S] [--json]` (issue 27.3): the Allan
// deviation of any static record, recorded by the station or from elsewhere. Supplementary:
// outside the specification, so it prints no certificate figure.

#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/file_io.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/metrology/allan.hpp"
#include "gyrocal/report/allan_json.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::cli {

namespace {

// static.csv rows are at most ~40 bytes ("86400.00000001,-9000000000000000\n"): the file limit
// follows the row limit.
constexpr std::size_t kMaxStaticBytes = metrology::kMaxStaticRows * 40;

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

void write_coefficient(std::ostream& out, const char* name, const char* unit,
                       const std::optional<metrology::NoiseCoefficient>& c) {
    char line[160];
    if (c) {
        std::snprintf(line, sizeof line,
                      "  %-28s %.4g %s (u = %.2g), from τ = %s … %s s (%zu points)\n", name,
                      c->value, unit, c->u, number(c->tau_first_s).c_str(),
                      number(c->tau_last_s).c_str(), c->points);
    } else {
        std::snprintf(line, sizeof line, "  %-28s not resolved\n", name);
    }
    out << line;
}

void write_table(std::ostream& out, const std::string& file, const metrology::AllanAnalysis& a,
                 double counts_per_deg) {
    out << "Allan deviation of " << file << " (supplementary, outside the specification)\n"
        << "  " << a.samples << " samples, τ₀ = " << number(a.tau0_s)
        << " s, K = " << number(counts_per_deg) << " counts/°; overlapping ADEV, 68 % interval"
        << " from Howe's EDF (IEEE 952 Annex C)\n\n";
    char line[200];
    std::snprintf(line, sizeof line, "%14s %14s %14s %14s %12s %10s  %s\n", "tau_s", "adev_deg_h",
                  "ci68_low", "ci68_high", "n_terms", "edf", "noise");
    out << line;
    for (const auto& p : a.points) {
        std::snprintf(line, sizeof line, "%14.6g %14.6g %14.6g %14.6g %12zu %10.4g  %s\n", p.tau_s,
                      p.adev_deg_h, p.ci68_low_deg_h, p.ci68_high_deg_h, p.n_terms, p.edf,
                      std::string{metrology::to_string(p.noise)}.c_str());
        out << line;
    }
    out << "\nnoise coefficients (IEEE 952 slope method):\n";
    write_coefficient(out, "Q  quantization", "″", a.noise.quantization_arcsec);
    write_coefficient(out, "N  angle random walk", "°/√h", a.noise.arw_deg_sqrt_h);
    write_coefficient(out, "B  bias instability", "°/h", a.noise.bias_instability_deg_h);
    write_coefficient(out, "K  rate random walk", "°/h/√h", a.noise.rrw_deg_h_sqrt_h);
    write_coefficient(out, "R  rate ramp", "°/h²", a.noise.rate_ramp_deg_h2);
}

}  // namespace

int allan_command(const AllanArgs& a, std::ostream& out, std::ostream& err) {
    try {
        double counts_per_deg = 0.0;
        if (a.counts_per_deg) {
            counts_per_deg = *a.counts_per_deg;
        } else if (a.station) {
            const station::Station st = station::load_station(*a.station);
            if (!st.inputs.counts_per_deg) {
                return usage_error(err, "allan",
                                   "the station " + *a.station +
                                       " gives no gyro.counts_per_deg; use --counts-per-deg K");
            }
            counts_per_deg = *st.inputs.counts_per_deg;
        } else {
            return usage_error(err, "allan", "needs --counts-per-deg K or --station S");
        }
        const std::string text = read_text_file(a.data, kMaxStaticBytes, "static.csv");
        const metrology::StaticRecord record =
            metrology::parse_static_csv(text, a.data, counts_per_deg);
        const metrology::AllanAnalysis analysis = metrology::allan_analysis(record);
        std::ostringstream rendered;
        if (a.json) {
            rendered << report::allan_json(analysis).dump(2) << "\n";
        } else {
            write_table(rendered, a.data, analysis, counts_per_deg);
        }
        out << rendered.str();
        out.flush();
        return kExitOk;
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            err << "error: " << d.describe() << "\n";
        }
        return kExitBadInput;
    }
}

}  // namespace gyrocal::cli
