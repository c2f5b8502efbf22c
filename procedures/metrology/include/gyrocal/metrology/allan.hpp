#pragma once
// Issue 27, supplementary (outside the specification): the gyro's noise from a static record by
// the overlapping Allan deviation and the slope method of IEEE Std 952-1997 Annex C (FOG) and
// IEEE Std 647 (RLG). Pure functions, no I/O; the CLI (`gyrocal allan`), the result catalogue
// and the outputs all take the one AllanAnalysis value computed here.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gyrocal::metrology {

// A record of the gyro at rest: the cumulative counts sampled at a constant interval τ₀, as the
// static-record step stores it and static.csv exports it (`t_s,gyro_counts`). The counts are
// doubles: below 2⁵³ a double holds every whole count exactly, and a record from elsewhere may
// carry fractional counts. Angle xᵢ = counts[i] / counts_per_deg, in degrees.
struct StaticRecord {
    double tau0_s = 0.0;          // the constant sampling interval, s (> 0)
    std::vector<double> counts;   // cumulative gyro counts, one per sample
    double counts_per_deg = 1.0;  // K, counts per degree (> 0)
};

// The noise type that dominates at one τ, identified from the local log-log slope of σ(τ)
// (IEEE 952 Annex C, Figure C.2); it chooses Howe's EDF formula for that τ.
enum class AllanNoise {
    quantization,       // slope −1   (white phase: Q)
    angle_random_walk,  // slope −1/2 (white rate: N)
    bias_instability,   // slope 0    (flicker rate: B)
    rate_random_walk,   // slope +1/2 (random walk of the rate: K)
    rate_ramp,          // slope +1   (R; Howe's random-walk EDF is used for it)
};
std::string_view to_string(AllanNoise noise);

// One τ of the octave series m = 1, 2, 4, … while N − 2m ≥ 1.
struct AllanPoint {
    std::size_t m = 0;        // averaging factor
    double tau_s = 0.0;       // τ = m τ₀
    double adev_deg_h = 0.0;  // overlapping σ(τ), °/h
    std::size_t n_terms = 0;  // N − 2m second differences in the sum
    double edf = 0.0;         // equivalent degrees of freedom (Howe, for `noise`)
    AllanNoise noise = AllanNoise::angle_random_walk;
    double ci68_low_deg_h = 0.0;   // σ·√(edf / χ²(0.8413; edf))
    double ci68_high_deg_h = 0.0;  // σ·√(edf / χ²(0.1587; edf))
};

// One coefficient of the slope method: its value and standard uncertainty from the fit, or
// nothing ("not resolved") when the record shows no stretch of its slope.
struct NoiseCoefficient {
    double value = 0.0;
    double u = 0.0;            // standard uncertainty, same unit
    double tau_first_s = 0.0;  // the stretch of σ(τ) the line was fitted on
    double tau_last_s = 0.0;
    std::size_t points = 0;  // σ(τ) points on that stretch
};

struct AllanNoiseTerms {
    std::optional<NoiseCoefficient> quantization_arcsec;     // Q: −1 line at τ = √3 h
    std::optional<NoiseCoefficient> arw_deg_sqrt_h;          // N: −1/2 line at τ = 1 h
    std::optional<NoiseCoefficient> bias_instability_deg_h;  // B: flat minimum / 0.664
    std::optional<NoiseCoefficient> rrw_deg_h_sqrt_h;        // K: +1/2 line at τ = 3 h
    std::optional<NoiseCoefficient> rate_ramp_deg_h2;        // R: +1 line at τ = √2 h
};

struct AllanAnalysis {
    double tau0_s = 0.0;
    std::size_t samples = 0;  // N
    std::vector<AllanPoint> points;
    AllanNoiseTerms noise;
};

// The analysis of one record. Preconditions: tau0_s > 0 and finite, counts_per_deg > 0 and
// finite, at least 3 samples, every count finite; otherwise std::invalid_argument. Each τ costs
// one pass over the record (O(N)), so the octave series is O(N log N).
AllanAnalysis allan_analysis(const StaticRecord& record);

// The overlapping Allan deviation alone at averaging factor m (1 ≤ m, N − 2m ≥ 1), °/h, from
// angles in degrees sampled every tau0_s.
double overlapping_adev_deg_h(const std::vector<double>& angle_deg, double tau0_s, std::size_t m);

// Howe's equivalent degrees of freedom of the overlapping Allan variance for `noise`, N angle
// samples and averaging factor m (Howe, Allan, Barnes 1981; IEEE 952 Annex C, C.2.2).
double allan_edf(AllanNoise noise, std::size_t n_samples, std::size_t m);

// The quantile of the χ² distribution with ν > 0 degrees of freedom: the x with
// P(χ²_ν ≤ x) = p, 0 < p < 1. Relative accuracy 1e-10 or better (inverted regularized lower
// incomplete gamma).
double chi_square_quantile(double p, double nu);

// static.csv (issue 27): a header `t_s,gyro_counts`, then one row per sample with a constant
// interval (each within 0.1 % of the first), the counts cumulative. Refuses, with every problem
// at FILE:LINE:COL (gyrocal::InputError): a bad header, a cell that is not a finite number, a
// non-constant interval or a gap in t (a whole number of intervals), t not increasing, an
// interval below 1 ns, |t| beyond 1e9 s or |counts| beyond 9e15, an empty row, fewer than 3
// samples, more than kMaxStaticRows rows. τ₀ is the mean interval.
inline constexpr std::size_t kMaxStaticRows = 50'000'000;  // 5.8 days at 100 Hz, 400 MB of counts
StaticRecord parse_static_csv(std::string_view text, const std::string& file,
                              double counts_per_deg);

}  // namespace gyrocal::metrology
