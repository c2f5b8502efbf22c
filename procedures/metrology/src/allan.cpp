// Issue 27 (supplementary, outside the specification): the overlapping Allan deviation of a
// static record, its 68 % interval from Howe's EDF, and the IEEE 952 Annex C slope method.

#include "gyrocal/metrology/allan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gyrocal::metrology {

namespace {

constexpr double kSecondsPerHour = 3600.0;
constexpr double kArcsecPerDeg = 3600.0;
// ±1 standard deviation of a normal distribution, Φ(−1) and Φ(+1): the "68 %" is 68.27 %.
constexpr double kPLow = 0.15865525393145705;
constexpr double kPHigh = 0.8413447460685429;
// IEEE 952 C.1: the flat floor of flicker rate noise is B·√(2 ln2 / π) ≈ 0.664 B.
const double kBiasFloor = std::sqrt(2.0 * std::numbers::ln2 / std::numbers::pi);

// The log-log slope of each noise type's σ(τ), in AllanNoise's order (IEEE 952 Figure C.2).
constexpr std::array<double, 5> kSlopes = {-1.0, -0.5, 0.0, 0.5, 1.0};
constexpr std::array<AllanNoise, 5> kNoises = {
    AllanNoise::quantization, AllanNoise::angle_random_walk, AllanNoise::bias_instability,
    AllanNoise::rate_random_walk, AllanNoise::rate_ramp};

// A stretch of σ(τ) counts as one noise's line when each octave's segment slope is within
// kSegmentTolerance of the line's, over at least kMinSegments octaves, and the weighted fit of
// a free slope over the stretch is within kFitTolerance of it with a standard uncertainty of at
// most kFitTolerance (so the neighbouring lines, 1/2 away, are 5 u off). Two octaves because an
// ARW + RRW record's minimum has one segment of slope near 0 and no flicker floor: its
// neighbours are at ±0.16 or ±0.29, outside the tolerance.
constexpr double kSegmentTolerance = 0.1;
constexpr std::size_t kMinSegments = 2;
constexpr double kFitTolerance = 0.1;
// Passes that refit each line with the other lines' variance removed (C.1: the terms add in
// variance), so the points near a crossover do not bias a line by the other term.
constexpr int kRefitPasses = 6;

// Σ (x_{i+2m} − 2x_{i+m} + x_i)² over i < n − 2m, summed in blocks so the rounding of 10⁷
// terms stays near that of 10⁴.
double second_difference_sum(const double* x, std::size_t n, std::size_t m) {
    const std::size_t terms = n - 2 * m;
    constexpr std::size_t kBlock = 4096;
    double total = 0.0;
    for (std::size_t start = 0; start < terms; start += kBlock) {
        const std::size_t end = std::min(terms, start + kBlock);
        double block = 0.0;
        for (std::size_t i = start; i < end; ++i) {
            const double d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
            block += d * d;
        }
        total += block;
    }
    return total;
}

void check_finite_positive(double v, const char* what) {
    if (!std::isfinite(v) || v <= 0.0) {
        throw std::invalid_argument(std::string{"allan: "} + what + " must be finite and > 0");
    }
}

// The nearest line's noise for a local slope.
AllanNoise noise_for_slope(double slope) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < kSlopes.size(); ++i) {
        if (std::abs(slope - kSlopes[i]) < std::abs(slope - kSlopes[best])) {
            best = i;
        }
    }
    return kNoises[best];
}

struct Line {
    std::size_t first = 0;  // point indices, inclusive
    std::size_t last = 0;
    double slope = 0.0;
    double ln_c = 0.0;  // σ(τ) = C·τ_h^slope on the stretch, σ in °/h, τ_h in hours
    double u_ln_c = 0.0;
};

struct Prepared {
    std::vector<double> ln_tau_h;
    std::vector<double> ln_sigma;
    std::vector<double> weight;  // 1 / var(ln σ̂) ≈ 2·edf (σ̂² is χ²_edf · σ² / edf)
};

// The weighted fit of a free slope over [first, last]; its slope and standard uncertainty.
std::pair<double, double> free_slope(const Prepared& p, std::size_t first, std::size_t last) {
    double sw = 0.0, sx = 0.0, sy = 0.0;
    for (std::size_t i = first; i <= last; ++i) {
        sw += p.weight[i];
        sx += p.weight[i] * p.ln_tau_h[i];
        sy += p.weight[i] * p.ln_sigma[i];
    }
    const double mx = sx / sw, my = sy / sw;
    double sxx = 0.0, sxy = 0.0;
    for (std::size_t i = first; i <= last; ++i) {
        const double dx = p.ln_tau_h[i] - mx;
        sxx += p.weight[i] * dx * dx;
        sxy += p.weight[i] * dx * (p.ln_sigma[i] - my);
    }
    return {sxy / sxx, std::sqrt(1.0 / sxx)};
}

// The best stretch of σ(τ) on the line of `slope`: among the runs of segments within
// kSegmentTolerance that pass the free-slope test, the one with the most weight.
std::optional<Line> find_line(const Prepared& p, double slope) {
    const std::size_t n = p.ln_sigma.size();
    std::optional<Line> best;
    double best_weight = 0.0;
    std::size_t k = 0;
    while (k + 1 < n) {
        auto on_line = [&](std::size_t s) {
            const double seg =
                (p.ln_sigma[s + 1] - p.ln_sigma[s]) / (p.ln_tau_h[s + 1] - p.ln_tau_h[s]);
            return std::abs(seg - slope) <= kSegmentTolerance;
        };
        if (!on_line(k)) {
            ++k;
            continue;
        }
        std::size_t end = k;
        while (end + 1 < n && on_line(end)) {
            ++end;
        }
        // Segments k … end − 1 are on the line: points k … end.
        if (end - k >= kMinSegments) {
            const auto [b, u_b] = free_slope(p, k, end);
            double w = 0.0;
            for (std::size_t i = k; i <= end; ++i) {
                w += p.weight[i];
            }
            if (std::abs(b - slope) <= kFitTolerance && u_b <= kFitTolerance && w > best_weight) {
                best = Line{k, end, slope, 0.0, 0.0};
                best_weight = w;
            }
        }
        k = end;
    }
    return best;
}

// ln C of `line` by the weighted mean of ln σ − slope·ln τ over its stretch, with the variance
// `others` of the other lines at each point taken out of σ² first (never more than 3/4 of it).
void fit_intercept(const Prepared& p, Line& line, const std::vector<double>& others) {
    double sw = 0.0, swy = 0.0;
    std::vector<double> y(line.last - line.first + 1);
    for (std::size_t i = line.first; i <= line.last; ++i) {
        const double var = std::exp(2.0 * p.ln_sigma[i]);
        const double own = std::max(var - others[i], 0.25 * var);
        y[i - line.first] = 0.5 * std::log(own) - line.slope * p.ln_tau_h[i];
        sw += p.weight[i];
        swy += p.weight[i] * y[i - line.first];
    }
    line.ln_c = swy / sw;
    // The fit's uncertainty: what the EDFs give, scaled up by the scatter about the line where
    // that is larger than they predict (Birge ratio).
    double chi2 = 0.0;
    for (std::size_t i = line.first; i <= line.last; ++i) {
        const double r = y[i - line.first] - line.ln_c;
        chi2 += p.weight[i] * r * r;
    }
    const double dof = static_cast<double>(line.last - line.first);
    // The octaves of one record share their data (σ(2τ) sums the same second differences'
    // angles as σ(τ)), so the points of a stretch are far from independent: a realisation low
    // at one τ is low at the next. The weighted mean of n such points is not better known than
    // its best single point, whose u is 1/√weight (IEEE 952 C.2.2's EDF); without this floor a
    // flicker floor's B came out 1.5 times its stated u from the truth over 30 simulated records.
    double best_weight = 0.0;
    for (std::size_t i = line.first; i <= line.last; ++i) {
        best_weight = std::max(best_weight, p.weight[i]);
    }
    line.u_ln_c = std::max(std::sqrt(std::max(1.0, chi2 / dof) / sw), std::sqrt(1.0 / best_weight));
}

double line_variance(const Line& line, double ln_tau_h) {
    return std::exp(2.0 * (line.ln_c + line.slope * ln_tau_h));
}

AllanNoiseTerms slope_method(const std::vector<AllanPoint>& points) {
    Prepared p;
    for (const auto& pt : points) {
        if (pt.adev_deg_h <= 0.0) {
            return {};  // a record without noise (a straight line of counts) has no lines
        }
        p.ln_tau_h.push_back(std::log(pt.tau_s / kSecondsPerHour));
        p.ln_sigma.push_back(std::log(pt.adev_deg_h));
        p.weight.push_back(2.0 * pt.edf);
    }
    std::array<std::optional<Line>, 5> lines;
    for (std::size_t j = 0; j < kSlopes.size(); ++j) {
        lines[j] = find_line(p, kSlopes[j]);
    }
    const std::size_t n = points.size();
    const std::vector<double> none(n, 0.0);
    for (auto& line : lines) {
        if (line) {
            fit_intercept(p, *line, none);
        }
    }
    for (int pass = 0; pass < kRefitPasses; ++pass) {
        for (std::size_t j = 0; j < lines.size(); ++j) {
            if (!lines[j]) {
                continue;
            }
            std::vector<double> others(n, 0.0);
            for (std::size_t k = 0; k < lines.size(); ++k) {
                if (k != j && lines[k]) {
                    for (std::size_t i = 0; i < n; ++i) {
                        others[i] += line_variance(*lines[k], p.ln_tau_h[i]);
                    }
                }
            }
            fit_intercept(p, *lines[j], others);
        }
    }
    // Read each line where IEEE 952 C.1 reads it, τ in hours: σ_Q = √3 Q/τ (Q = C/√3),
    // σ_N = N/√τ (N = C), σ_B = 0.664 B (B = C/0.664), σ_K = K√(τ/3) (K = C√3),
    // σ_R = Rτ/√2 (R = C√2).
    const std::array<double, 5> factor = {kArcsecPerDeg / std::sqrt(3.0), 1.0, 1.0 / kBiasFloor,
                                          std::sqrt(3.0), std::sqrt(2.0)};
    std::array<std::optional<NoiseCoefficient>, 5> out;
    for (std::size_t j = 0; j < lines.size(); ++j) {
        if (!lines[j]) {
            continue;
        }
        const Line& line = *lines[j];
        NoiseCoefficient c;
        c.value = std::exp(line.ln_c) * factor[j];
        c.u = c.value * line.u_ln_c;
        c.tau_first_s = points[line.first].tau_s;
        c.tau_last_s = points[line.last].tau_s;
        c.points = line.last - line.first + 1;
        out[j] = c;
    }
    AllanNoiseTerms terms;
    terms.quantization_arcsec = out[0];
    terms.arw_deg_sqrt_h = out[1];
    terms.bias_instability_deg_h = out[2];
    terms.rrw_deg_h_sqrt_h = out[3];
    terms.rate_ramp_deg_h2 = out[4];
    return terms;
}

}  // namespace

std::string_view to_string(AllanNoise noise) {
    switch (noise) {
        case AllanNoise::quantization:
            return "quantization";
        case AllanNoise::angle_random_walk:
            return "angle random walk";
        case AllanNoise::bias_instability:
            return "bias instability";
        case AllanNoise::rate_random_walk:
            return "rate random walk";
        case AllanNoise::rate_ramp:
            return "rate ramp";
    }
    return "?";
}

double allan_edf(AllanNoise noise, std::size_t n_samples, std::size_t m) {
    if (m < 1 || n_samples < 2 * m + 1) {
        throw std::invalid_argument("allan_edf: needs m >= 1 and N - 2m >= 1");
    }
    const double n = static_cast<double>(n_samples);
    const double mm = static_cast<double>(m);
    double edf = 0.0;
    // Howe, Allan, Barnes (1981), the simple approximations for the overlapping estimator that
    // IEEE 952 C.2.2 refers to (as Stable32 and allantools use them), N the number of phase
    // (here angle) samples.
    switch (noise) {
        case AllanNoise::quantization:  // white PM
            edf = (n + 1.0) * (n - 2.0 * mm) / (2.0 * (n - mm));
            break;
        case AllanNoise::angle_random_walk:  // white FM
            edf = (3.0 * (n - 1.0) / (2.0 * mm) - 2.0 * (n - 2.0) / n) * 4.0 * mm * mm /
                  (4.0 * mm * mm + 5.0);
            break;
        case AllanNoise::bias_instability:  // flicker FM
            edf = m == 1 ? 2.0 * (n - 2.0) * (n - 2.0) / (2.3 * n - 4.9)
                         : 5.0 * n * n / (4.0 * mm * (n + 3.0 * mm));
            break;
        case AllanNoise::rate_random_walk:  // random-walk FM
        case AllanNoise::rate_ramp:
            edf = (n - 2.0) / mm * ((n - 1.0) * (n - 1.0) - 3.0 * mm * (n - 1.0) + 4.0 * mm * mm) /
                  ((n - 3.0) * (n - 3.0));
            break;
    }
    // The approximations fail at the very shortest records (N = 3 divides by N − 3 = 0); one
    // term never carries less than one degree of freedom.
    if (!std::isfinite(edf) || edf < 1.0) {
        edf = 1.0;
    }
    return edf;
}

double overlapping_adev_deg_h(const std::vector<double>& angle_deg, double tau0_s, std::size_t m) {
    check_finite_positive(tau0_s, "tau0_s");
    if (m < 1 || angle_deg.size() < 2 * m + 1) {
        throw std::invalid_argument("overlapping_adev: needs m >= 1 and N - 2m >= 1");
    }
    const std::size_t terms = angle_deg.size() - 2 * m;
    const double tau = static_cast<double>(m) * tau0_s;
    const double var = second_difference_sum(angle_deg.data(), angle_deg.size(), m) /
                       (2.0 * tau * tau * static_cast<double>(terms));
    return std::sqrt(var) * kSecondsPerHour;
}

AllanAnalysis allan_analysis(const StaticRecord& record) {
    check_finite_positive(record.tau0_s, "tau0_s");
    check_finite_positive(record.counts_per_deg, "counts_per_deg");
    const std::size_t n = record.counts.size();
    if (n < 3) {
        throw std::invalid_argument("allan: needs at least 3 samples");
    }
    for (double c : record.counts) {
        if (!std::isfinite(c)) {
            throw std::invalid_argument("allan: every count must be finite");
        }
    }
    AllanAnalysis a;
    a.tau0_s = record.tau0_s;
    a.samples = n;
    // The second differences in counts (exact for whole counts below 2⁵³), scaled to degrees
    // once: x = counts / K. A constant rate (the Earth's) cancels in them exactly.
    for (std::size_t m = 1; n >= 2 * m + 1; m *= 2) {
        AllanPoint pt;
        pt.m = m;
        pt.tau_s = static_cast<double>(m) * record.tau0_s;
        pt.n_terms = n - 2 * m;
        const double var_counts = second_difference_sum(record.counts.data(), n, m) /
                                  (2.0 * pt.tau_s * pt.tau_s * static_cast<double>(pt.n_terms));
        pt.adev_deg_h = std::sqrt(var_counts) / record.counts_per_deg * kSecondsPerHour;
        a.points.push_back(pt);
    }
    // The dominant noise at each τ from the local slope (the mean of the two segments beside
    // it), then its EDF and the χ² interval (IEEE 952 C.2.2).
    const std::size_t count = a.points.size();
    auto segment = [&](std::size_t k) {
        const auto& p0 = a.points[k];
        const auto& p1 = a.points[k + 1];
        if (p0.adev_deg_h <= 0.0 || p1.adev_deg_h <= 0.0) {
            return -0.5;
        }
        return std::log(p1.adev_deg_h / p0.adev_deg_h) / std::log(p1.tau_s / p0.tau_s);
    };
    for (std::size_t k = 0; k < count; ++k) {
        double slope = -0.5;
        if (count > 1) {
            if (k == 0) {
                slope = segment(0);
            } else if (k + 1 == count) {
                slope = segment(k - 1);
            } else {
                slope = 0.5 * (segment(k - 1) + segment(k));
            }
        }
        auto& pt = a.points[k];
        pt.noise = noise_for_slope(slope);
        pt.edf = allan_edf(pt.noise, n, pt.m);
        pt.ci68_low_deg_h = pt.adev_deg_h * std::sqrt(pt.edf / chi_square_quantile(kPHigh, pt.edf));
        pt.ci68_high_deg_h = pt.adev_deg_h * std::sqrt(pt.edf / chi_square_quantile(kPLow, pt.edf));
    }
    a.noise = slope_method(a.points);
    return a;
}

}  // namespace gyrocal::metrology
