// JCGM 101:2008 (GUM Supplement 1) / JJF 1059.2: propagation of distributions through the
// additive model Δ = Σ cᵢ·Xᵢ by the adaptive Monte Carlo procedure of 7.9, and the validation
// of the GUM interval of clause 8. See monte_carlo.hpp for the choices.

#include "gyrocal/metrology/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace gyrocal::metrology {

namespace {

// Our own transforms over the standard's fixed mt19937_64 sequence, so that a seed means the
// same numbers with every standard library (std::*_distribution are implementation-defined).
class Sampler {
  public:
    explicit Sampler(std::uint64_t seed) : engine_(seed) {}

    // [−1, 1): k·2⁻⁵² − 1 with k the top 53 bits; both steps are exact in binary64.
    double symmetric_uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-52 - 1.0; }

    // (0, 1]: (k + 1)·2⁻⁵³, exact; never 0, so its logarithm is finite.
    double open_uniform() { return static_cast<double>((engine_() >> 11) + 1) * 0x1.0p-53; }

    // Standard normal by Marsaglia's polar method; the second value of each pair is kept.
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        double v1 = 0.0;
        double v2 = 0.0;
        const double s = point_in_disc(v1, v2);
        const double f = std::sqrt(-2.0 * std::log(s) / s);
        spare_ = v2 * f;
        has_spare_ = true;
        return v1 * f;
    }

    // Arcsine on (−1, 1), cos Θ with Θ uniform (JCGM 101 6.4.6): the cosine of the angle of a
    // uniform point of the unit disc is v₁/√s, without a trigonometric call.
    double arcsine() {
        double v1 = 0.0;
        double v2 = 0.0;
        const double s = point_in_disc(v1, v2);
        return v1 / std::sqrt(s);
    }

    // Symmetric triangular on (−1, 1): the mean of two independent U(−1, 1) (JCGM 101 6.4.4).
    double triangular() { return 0.5 * (symmetric_uniform() + symmetric_uniform()); }

    // Gamma(α, 1) by Marsaglia & Tsang (2000) for α ≥ 1, which ν > 2 guarantees (α = ν/2).
    double gamma(double alpha) {
        const double d = alpha - 1.0 / 3.0;
        const double c = 1.0 / std::sqrt(9.0 * d);
        for (;;) {
            double x = 0.0;
            double v = 0.0;
            do {
                x = normal();
                v = 1.0 + c * x;
            } while (v <= 0.0);
            v = v * v * v;
            const double u = open_uniform();
            const double x2 = x * x;
            if (u < 1.0 - 0.0331 * x2 * x2) {
                return d * v;
            }
            if (std::log(u) < 0.5 * x2 + d * (1.0 - v + std::log(v))) {
                return d * v;
            }
        }
    }

    // Student's t_ν = Z / √(χ²_ν/ν), χ²_ν = 2·Gamma(ν/2) (JCGM 101 6.4.9).
    double student_t(double nu) {
        const double z = normal();
        const double chi2 = 2.0 * gamma(0.5 * nu);
        return z / std::sqrt(chi2 / nu);
    }

  private:
    // A uniform point of the open unit disc without its centre; returns s = v₁² + v₂².
    double point_in_disc(double& v1, double& v2) {
        double s = 0.0;
        do {
            v1 = symmetric_uniform();
            v2 = symmetric_uniform();
            s = v1 * v1 + v2 * v2;
        } while (s >= 1.0 || s == 0.0);
        return s;
    }

    std::mt19937_64 engine_;
    double spare_ = 0.0;
    bool has_spare_ = false;
};

// One input as the sampler draws it: Xᵢ·cᵢ = scale·(a standard variate of the kind).
struct Input {
    enum class Kind { uniform, triangular, arcsine, normal, student_t };
    Kind kind = Kind::normal;
    double scale = 0.0;  // cᵢ·a (Type B bound), cᵢ·a (normal sd) or cᵢ·s (Type A)
    double nu = 0.0;     // student_t only
};

std::vector<Input> inputs_of(const UncertaintyBudget& budget) {
    if (budget.components.empty()) {
        throw std::invalid_argument("Monte Carlo: the budget has no components");
    }
    std::vector<Input> inputs;
    inputs.reserve(budget.components.size());
    for (const auto& c : budget.components) {
        if (!std::isfinite(c.half_width) || c.half_width < 0.0) {
            throw std::invalid_argument("Monte Carlo: component " + c.name +
                                        " has a non-finite or negative half_width");
        }
        if (!std::isfinite(c.sensitivity)) {
            throw std::invalid_argument("Monte Carlo: component " + c.name +
                                        " has a non-finite sensitivity");
        }
        Input in;
        if (c.type == EvaluationType::A) {
            // t_ν has a variance only for ν > 2: below that u(y) and the stopping rule of
            // 7.9.4, which both need it, are undefined.
            if (std::isnan(c.dof) || !(c.dof > 2.0)) {
                throw std::invalid_argument("Monte Carlo: Type A component " + c.name +
                                            " needs dof > 2 (t_nu has no variance below)");
            }
            // 6.4.9 with the scale of a single observation (header): s = u(xᵢ).
            in.scale = c.sensitivity * c.standard_uncertainty();
            if (std::isfinite(c.dof)) {
                in.kind = Input::Kind::student_t;
                in.nu = c.dof;
            } else {
                in.kind = Input::Kind::normal;
            }
        } else {
            in.scale = c.sensitivity * c.half_width;
            switch (c.distribution) {
                case Distribution::uniform:
                    in.kind = Input::Kind::uniform;
                    break;
                case Distribution::triangular:
                    in.kind = Input::Kind::triangular;
                    break;
                case Distribution::u_shaped:
                    in.kind = Input::Kind::arcsine;
                    break;
                case Distribution::normal:
                    in.kind = Input::Kind::normal;
                    break;
            }
        }
        inputs.push_back(in);
    }
    return inputs;
}

double draw(Sampler& sampler, const Input& in) {
    switch (in.kind) {
        case Input::Kind::uniform:
            return in.scale * sampler.symmetric_uniform();
        case Input::Kind::triangular:
            return in.scale * sampler.triangular();
        case Input::Kind::arcsine:
            return in.scale * sampler.arcsine();
        case Input::Kind::normal:
            return in.scale * sampler.normal();
        case Input::Kind::student_t:
            return in.scale * sampler.student_t(in.nu);
    }
    return 0.0;
}

// JCGM 101 7.7.2, 1-based: q = ⌊pM + ½⌋ (= pM when that is an integer), and the
// probabilistically symmetric interval starts at r = (M − q)/2 when an integer, else at the
// integer part of (M − q + 1)/2; both cases are ⌊(M − q + 1)/2⌋.
struct IntervalIndices {
    std::size_t q = 0;
    std::size_t r = 0;
};

IntervalIndices interval_indices(std::size_t m, double p) {
    IntervalIndices ix;
    ix.q = static_cast<std::size_t>(std::floor(p * static_cast<double>(m) + 0.5));
    ix.r = (m - ix.q + 1) / 2;
    return ix;
}

// The q-th smallest |y| (1-based) of ascending `sorted`: the values below zero, read from the
// split towards the front, and those at or above it, read towards the back, are each
// ascending in |y|; merging q steps of the two gives the answer without a copy of the trials.
double centred_quantile(const std::vector<double>& sorted, std::size_t q) {
    auto pos = static_cast<std::size_t>(std::lower_bound(sorted.begin(), sorted.end(), 0.0) -
                                        sorted.begin());
    std::size_t neg = pos;  // sorted[neg − 1] is the next negative value, nearest zero first
    double last = 0.0;
    for (std::size_t taken = 0; taken < q; ++taken) {
        const bool take_neg = neg > 0 && (pos >= sorted.size() || -sorted[neg - 1] <= sorted[pos]);
        last = take_neg ? -sorted[--neg] : sorted[pos++];
    }
    return last;
}

// The shortest [y_(i), y_(i+q)] of ascending `sorted` (JCGM 101 7.7.2, 0-based i from 0 to
// n − q − 1, the first when tied).
CoverageInterval shortest_of(const std::vector<double>& sorted, std::size_t q) {
    std::size_t best = 0;
    for (std::size_t i = 1; i + q < sorted.size(); ++i) {
        if (sorted[i + q] - sorted[i] < sorted[best + q] - sorted[best]) {
            best = i;
        }
    }
    return {sorted[best], sorted[best + q]};
}

double average(const std::vector<double>& v) {
    double sum = 0.0;
    for (const double x : v) {
        sum += x;
    }
    return sum / static_cast<double>(v.size());
}

// Standard deviation of the average of h values (JCGM 101 7.9.4 c): √(Σ(v − v̄)²/(h(h − 1))).
double sd_of_average(const std::vector<double>& v) {
    const double mean_v = average(v);
    double ss = 0.0;
    for (const double x : v) {
        ss += (x - mean_v) * (x - mean_v);
    }
    const auto h = static_cast<double>(v.size());
    return std::sqrt(ss / (h * (h - 1.0)));
}

}  // namespace

double numerical_tolerance(double u, int significant_digits) {
    if (!std::isfinite(u) || !(u > 0.0)) {
        throw std::invalid_argument("numerical_tolerance: u must be finite and positive");
    }
    if (significant_digits < 1) {
        throw std::invalid_argument("numerical_tolerance: significant_digits must be >= 1");
    }
    // 7.9.2: u = c·10^l, c an n_dig-digit integer (u rounded to n_dig digits): δ = ½·10^l.
    const auto scale = [](int l) {
        // 10^l as an exact integer power, dividing for negative l so that 10⁻² is the double
        // nearest 0.01.
        double p = 1.0;
        for (int i = 0; i < std::abs(l); ++i) {
            p *= 10.0;
        }
        return l >= 0 ? p : 1.0 / p;
    };
    int l = static_cast<int>(std::floor(std::log10(u))) - significant_digits + 1;
    const double c_max = scale(significant_digits);
    const double c_min = scale(significant_digits - 1);
    const double c = std::round(u / scale(l));
    if (c >= c_max) {  // rounding carried into a new digit (0.0996 → 0.10) or log10 fell short
        ++l;
    } else if (c < c_min) {  // log10 came out a hair high at a power of ten
        --l;
    }
    return l >= 0 ? 0.5 * scale(l) : 0.5 / scale(-l);
}

MonteCarloResult propagate_monte_carlo(const UncertaintyBudget& budget,
                                       const MonteCarloOptions& options) {
    const double p = options.probability;
    if (!(p > 0.0 && p < 1.0)) {
        throw std::invalid_argument("Monte Carlo: probability must lie in (0, 1)");
    }
    if (options.significant_digits < 1) {
        throw std::invalid_argument("Monte Carlo: significant_digits must be >= 1");
    }
    if (!std::isfinite(options.tolerance_scale) || !(options.tolerance_scale > 0.0)) {
        throw std::invalid_argument("Monte Carlo: tolerance_scale must be finite and positive");
    }
    const std::vector<Input> inputs = inputs_of(budget);
    if (!(budget.combined() > 0.0)) {
        throw std::invalid_argument("Monte Carlo: the budget's combined uncertainty is zero");
    }

    // 7.9.4 a): M = max(J, 10⁴), J the smallest integer ≥ 100/(1 − p). The 1e-12 keeps the
    // binary 1 − 0.95 = 0.05000000000000004 from giving 2000 a fractional excess.
    const double j = std::ceil(100.0 / (1.0 - p) * (1.0 - 1e-12));
    if (!(j <= static_cast<double>(kMonteCarloTrialCap))) {
        throw std::invalid_argument("Monte Carlo: probability too close to 1 for the trial cap");
    }
    const std::size_t m = std::max<std::size_t>(static_cast<std::size_t>(j), 10'000);
    if (options.max_trials > kMonteCarloTrialCap) {
        throw std::invalid_argument("Monte Carlo: max_trials exceeds the cap of 10^7 trials");
    }
    const std::size_t max_batches = options.max_trials / m;
    if (max_batches < 2) {
        throw std::invalid_argument("Monte Carlo: max_trials must allow at least two batches of " +
                                    std::to_string(m) + " trials");
    }

    Sampler sampler(options.seed);
    const IntervalIndices batch_ix = interval_indices(m, p);
    std::vector<double> trials;
    std::vector<double> batch_mean;
    std::vector<double> batch_sd;
    std::vector<double> batch_low;
    std::vector<double> batch_high;
    std::vector<double> batch_centred;
    std::vector<double> batch_short_low;
    std::vector<double> batch_short_high;
    std::vector<double> sorted_batch(m);

    MonteCarloResult out;
    out.probability = p;
    out.seed = options.seed;
    out.batch_size = m;

    for (std::size_t h = 1; h <= max_batches; ++h) {
        // 7.9.4 b): M more trials of the model.
        const std::size_t begin = trials.size();
        for (std::size_t t = 0; t < m; ++t) {
            double y = 0.0;
            for (const auto& in : inputs) {
                y += draw(sampler, in);
            }
            trials.push_back(y);
        }
        const auto first = trials.begin() + static_cast<std::ptrdiff_t>(begin);
        const auto last = trials.end();

        // The batch's y, u(y), symmetric endpoints (7.6, 7.7.2), centred half-width and
        // shortest interval, from a sorted copy, so that the sums run in the order the trials
        // were drawn and the trials stay in that order.
        double sum = 0.0;
        for (auto it = first; it != last; ++it) {
            sum += *it;
        }
        const double mean_b = sum / static_cast<double>(m);
        double ss = 0.0;
        for (auto it = first; it != last; ++it) {
            ss += (*it - mean_b) * (*it - mean_b);
        }
        batch_mean.push_back(mean_b);
        batch_sd.push_back(std::sqrt(ss / static_cast<double>(m - 1)));
        std::copy(first, last, sorted_batch.begin());
        std::sort(sorted_batch.begin(), sorted_batch.end());
        batch_low.push_back(sorted_batch[batch_ix.r - 1]);
        batch_high.push_back(sorted_batch[batch_ix.r + batch_ix.q - 1]);
        batch_centred.push_back(centred_quantile(sorted_batch, batch_ix.q));
        const CoverageInterval short_b = shortest_of(sorted_batch, batch_ix.q);
        batch_short_low.push_back(short_b.low);
        batch_short_high.push_back(short_b.high);

        if (h < 2) {
            continue;
        }
        // 7.9.4 e)–f): δ from u(y) of all h·M trials, pooled from the batches (equal sizes):
        // SS = Σ [(M − 1)·s_b² + M·(ȳ_b − ȳ)²].
        const double grand = average(batch_mean);
        double pooled = 0.0;
        for (std::size_t b = 0; b < h; ++b) {
            const double dm = batch_mean[b] - grand;
            pooled += static_cast<double>(m - 1) * batch_sd[b] * batch_sd[b] +
                      static_cast<double>(m) * dm * dm;
        }
        const double u_all = std::sqrt(pooled / static_cast<double>(h * m - 1));
        out.tolerance =
            options.tolerance_scale * numerical_tolerance(u_all, options.significant_digits);
        out.batches = h;
        // 7.9.4 g): stop when 2s ≤ δ for each of y, u(y), y_low and y_high, and for the
        // centred half-width that becomes U (issue 23.3).
        const double d = out.tolerance;
        if (2.0 * sd_of_average(batch_mean) <= d && 2.0 * sd_of_average(batch_sd) <= d &&
            2.0 * sd_of_average(batch_low) <= d && 2.0 * sd_of_average(batch_high) <= d &&
            2.0 * sd_of_average(batch_centred) <= d) {
            out.converged = true;
            out.shortest_converged = 2.0 * sd_of_average(batch_short_low) <= d &&
                                     2.0 * sd_of_average(batch_short_high) <= d;
            break;
        }
    }

    // 7.9.4 h): the results from all h·M trials, sorted (7.5).
    std::sort(trials.begin(), trials.end());
    const std::size_t n = trials.size();
    out.trials = n;
    double sum = 0.0;
    for (const double y : trials) {
        sum += y;
    }
    out.estimate = sum / static_cast<double>(n);
    double ss = 0.0;
    for (const double y : trials) {
        ss += (y - out.estimate) * (y - out.estimate);
    }
    out.standard_uncertainty = std::sqrt(ss / static_cast<double>(n - 1));

    const IntervalIndices ix = interval_indices(n, p);
    out.symmetric = {trials[ix.r - 1], trials[ix.r + ix.q - 1]};
    out.centred_half_width = centred_quantile(trials, ix.q);
    // 7.7.2: the shortest [y_(r), y_(r+q)] over r = 1 … M − q (the first when tied).
    out.shortest = shortest_of(trials, ix.q);
    return out;
}

GumValidation validate_gum(double y, const ExpandedUncertainty& gum, const MonteCarloResult& mc,
                           IntervalKind compared, int significant_digits) {
    if (!std::isfinite(y)) {
        throw std::invalid_argument("validate_gum: the GUM estimate y must be finite");
    }
    if (!std::isfinite(gum.uc) || !(gum.uc > 0.0)) {
        throw std::invalid_argument("validate_gum: the GUM u_c must be finite and positive");
    }
    if (!std::isfinite(gum.u_expanded) || gum.u_expanded < 0.0) {
        throw std::invalid_argument("validate_gum: the GUM U must be finite and >= 0");
    }
    GumValidation v;
    v.compared = compared;
    // 8.1.3: δ of the GUM's u(y); 8.1.4: d_low, d_high against the MC interval.
    v.tolerance = numerical_tolerance(gum.uc, significant_digits);
    const CoverageInterval& mc_interval =
        compared == IntervalKind::shortest ? mc.shortest : mc.symmetric;
    v.d_low = std::abs(y - gum.u_expanded - mc_interval.low);
    v.d_high = std::abs(y + gum.u_expanded - mc_interval.high);
    v.validated = mc.converged && v.d_low <= v.tolerance && v.d_high <= v.tolerance;
    return v;
}

}  // namespace gyrocal::metrology
