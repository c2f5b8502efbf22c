// Fuzz target: static.csv's reader (metrology::parse_static_csv, issue 27) and the Allan
// analysis of what it accepts. InputError is the reader's documented error channel and is
// caught; anything else is a finding. What parses must be a record the analysis takes (≥ 3
// finite counts, τ₀ > 0), and the analysis must give finite σ(τ) inside its 68 % interval at
// every octave with N − 2m terms.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/metrology/allan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace gyrocal::metrology;
    StaticRecord record;
    try {
        record = parse_static_csv(gyrocal::fuzz::as_text(data, size), "fuzz.csv", 2768.0);
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
        return 0;
    }
    GYROCAL_FUZZ_CHECK(record.counts.size() >= 3);
    GYROCAL_FUZZ_CHECK(record.counts.size() <= kMaxStaticRows);
    GYROCAL_FUZZ_CHECK(std::isfinite(record.tau0_s) && record.tau0_s > 0.0);
    for (double c : record.counts) {
        GYROCAL_FUZZ_CHECK(std::isfinite(c));
    }
    const AllanAnalysis a = allan_analysis(record);
    GYROCAL_FUZZ_CHECK(a.samples == record.counts.size());
    GYROCAL_FUZZ_CHECK(!a.points.empty());
    std::size_t m = 1;
    for (const auto& p : a.points) {
        GYROCAL_FUZZ_CHECK(p.m == m);
        GYROCAL_FUZZ_CHECK(p.n_terms == a.samples - 2 * m);
        GYROCAL_FUZZ_CHECK(std::isfinite(p.adev_deg_h) && p.adev_deg_h >= 0.0);
        GYROCAL_FUZZ_CHECK(p.edf >= 1.0 && std::isfinite(p.edf));
        GYROCAL_FUZZ_CHECK(p.ci68_low_deg_h <= p.adev_deg_h && p.adev_deg_h <= p.ci68_high_deg_h);
        m *= 2;
    }
    GYROCAL_FUZZ_CHECK(a.samples < 2 * m + 1);  // the octaves stop where N − 2m < 1
    for (const auto& c :
         {a.noise.quantization_arcsec, a.noise.arw_deg_sqrt_h, a.noise.bias_instability_deg_h,
          a.noise.rrw_deg_h_sqrt_h, a.noise.rate_ramp_deg_h2}) {
        if (c) {
            GYROCAL_FUZZ_CHECK(std::isfinite(c->value) && c->value > 0.0);
            GYROCAL_FUZZ_CHECK(std::isfinite(c->u) && c->u >= 0.0);
        }
    }
    return 0;
}
