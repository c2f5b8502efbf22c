#include "gyrocal/sim/gyro_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

namespace gyrocal::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kEarthRateDegH = 7.292115e-5 / kDeg * 3600.0;  // Ωe = 15.041 °/h
constexpr double kNoiseStepS = 0.01;
constexpr double kMaxSubstepDeg = 1.0;

// The flicker terms' correlation times, 15.6 ms · 4^j (15.6 ms to 18.6 h), and their common σ. A
// sum of one-sided Lorentzians 4σ²T/(1 + (2πfT)²) spaced by ln 4 in ln T is σ²/(f·ln 4); IEEE Std
// 952 C.2's S_Ω(f) = B²/(2πf) is on the scale where white rate noise N² gives σ²(τ) = N²/τ, half
// the one-sided PSD, so σ² = B²·ln 4/π. Its Allan floor, worked out from each term's closed form
// σ²T²/τ²·(2τ/T − 3 + 4e^(−τ/T) − e^(−2τ/T)), is 0.664·B within 1 % from τ = 0.5 s to 3000 s
// and 0.643·B at 0.16 s (IEEE's 0.664·B). The shortest term is 1.6 grid steps: issue 27's
// records resolve N below a floor of B from a fraction of a second (terms from 0.25 s left the
// floor 5 % low at 1.6 s, and the N line's fit, which takes the floor out, came out low).
double flicker_tau_s(std::size_t j) {
    return 0.015625 * std::pow(4.0, static_cast<double>(j));
}
double flicker_sigma_deg_s(const GyroNoise& n) {
    return n.bias_instability_deg_h / 3600.0 * std::sqrt(std::log(4.0) / std::numbers::pi);
}

struct Vec3 {
    double e = 0.0;
    double n = 0.0;
    double u = 0.0;
    double dot(const Vec3& o) const { return e * o.e + n * o.n + u * o.u; }
};

// The pointing axis â and two unit vectors û, v̂ with û × v̂ = â, in east-north-up.
struct AxisFrame {
    Vec3 a;
    Vec3 u;
    Vec3 v;
};

AxisFrame frame(Pointing p) {
    switch (p) {
        case Pointing::up:
            return {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
        case Pointing::north:
            return {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}};
        case Pointing::south:
            return {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
        case Pointing::east:
            return {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        case Pointing::west:
            return {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}};
    }
    return {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
}

Vec3 earth_unit(double latitude_deg) {
    return {0.0, std::cos(latitude_deg * kDeg), std::sin(latitude_deg * kDeg)};
}

}  // namespace

GyroModel::GyroModel(const GyroParams& gyro, const SiteParams& site, std::uint64_t seed)
    : params_(gyro),
      site_(site),
      rng_(seed),
      k_true_(gyro.k_nominal * (1.0 + gyro.scale_factor_error_ppm * 1e-6)) {
    // The Gauss–Markov bias and the flicker terms start in their steady state, so there is no
    // artificial transient; the rate random walk starts at 0.
    const double sigma = params_.bias_instability_deg_h / 3600.0;
    gm_next_ = sigma * rng_.normal(Stream::bias, 0);
    for (std::size_t j = 0; j < kFlickerTerms; ++j) {
        flicker_next_[j] = flicker_sigma_deg_s(params_.noise) * rng_.normal(Stream::flicker, j);
        flicker_phi_[j] = std::exp(-kNoiseStepS / flicker_tau_s(j));
        flicker_drive_[j] =
            flicker_sigma_deg_s(params_.noise) * std::sqrt(1.0 - flicker_phi_[j] * flicker_phi_[j]);
    }
    b_next_ = gm_next_ + std::accumulate(flicker_next_.begin(), flicker_next_.end(), 0.0);
    b_k_ = b_next_;
    arw_next_ = 0.0;
    advance_noise(0.0);
    // Draw the first step ahead.
    draw_rate_noise(1);
    arw_next_ =
        params_.arw_deg_rt_h * std::sqrt(kNoiseStepS / 3600.0) * rng_.normal(Stream::arw, 1);
}

void GyroModel::draw_rate_noise(std::uint64_t k) {
    const double sigma = params_.bias_instability_deg_h / 3600.0;
    const double phi = std::exp(-kNoiseStepS / params_.bias_correlation_s);
    gm_next_ = phi * gm_next_ + sigma * std::sqrt(1.0 - phi * phi) * rng_.normal(Stream::bias, k);
    double sum = gm_next_;
    const GyroNoise& n = params_.noise;
    if (n.bias_instability_deg_h > 0.0) {
        for (std::size_t j = 0; j < kFlickerTerms; ++j) {
            flicker_next_[j] =
                flicker_phi_[j] * flicker_next_[j] +
                flicker_drive_[j] * rng_.normal(Stream::flicker, k * kFlickerTerms + j);
            sum += flicker_next_[j];
        }
    }
    if (n.rrw_deg_h_sqrt_h > 0.0) {
        // K °/h/√h is a rate step of K/3600 °/s per √h, K/(3600·60) °/s per √s.
        rrw_next_ += n.rrw_deg_h_sqrt_h / (3600.0 * 60.0) * std::sqrt(kNoiseStepS) *
                     rng_.normal(Stream::rrw, k);
        sum += rrw_next_;
    }
    b_next_ = sum;
}

void GyroModel::advance_noise(double t) {
    const double arw_step = params_.arw_deg_rt_h * std::sqrt(kNoiseStepS / 3600.0);
    while (static_cast<double>(k_ + 1) * kNoiseStepS <= t) {
        b_int_k_ += 0.5 * (b_k_ + b_next_) * kNoiseStepS;
        b_k_ = b_next_;
        arw_k_ = arw_next_;
        ++k_;
        draw_rate_noise(k_ + 1);
        arw_next_ = arw_k_ + arw_step * rng_.normal(Stream::arw, k_ + 1);
    }
}

double GyroModel::quantization_deg(double t) const {
    const double q = params_.noise.quantization_counts;
    if (!(q > 0.0)) {
        return 0.0;
    }
    // Per grid point, not interpolated: white in angle at the 10 ms grid's samples.
    const auto k = static_cast<std::uint64_t>(std::llround(std::max(0.0, t) / kNoiseStepS));
    return q * (rng_.uniform(Stream::quantization, k) - 0.5) / k_true_;
}

double GyroModel::noise_angle(double t) const {
    const double tk = static_cast<double>(k_) * kNoiseStepS;
    const double f = std::clamp((t - tk) / kNoiseStepS, 0.0, 1.0);
    const double b_t = b_k_ + f * (b_next_ - b_k_);
    return b_int_k_ + 0.5 * (b_k_ + b_t) * (t - tk) + arw_k_ + f * (arw_next_ - arw_k_);
}

double GyroModel::path_independent(double theta_deg) const {
    const double psi = params_.tilt_deg * kDeg;
    const double s2 = std::sin(psi) * std::sin(psi);
    const double x = (theta_deg - params_.tilt_azimuth_deg) * kDeg;
    const double tilt = -(s2 / 8.0) * std::sin(2.0 * x) / kDeg;
    const double nl =
        params_.nonlinearity_arcsec / 3600.0 * (1.0 - std::cos(theta_deg * kDeg)) / 2.0;
    return theta_deg + tilt + nl;
}

double GyroModel::earth_rate_sensed_deg_h(Pointing pointing, double table_angle_deg) const {
    if (!site_.earth_rotation) {
        return 0.0;
    }
    const AxisFrame f = frame(pointing);
    const Vec3 e = earth_unit(site_.latitude_deg);
    // Tilt of the sensitive axis off the rotation axis (turning with the table), plus the
    // axis wobble (once per turn, leaning the other way: a different phase).
    const double th = table_angle_deg * kDeg;
    const double psi = params_.tilt_deg * kDeg;
    const double w = params_.wobble_arcsec / 3600.0 * kDeg;
    const double az = params_.tilt_azimuth_deg * kDeg;
    const double tu = psi * std::cos(th + az) + w * std::cos(th + az + std::numbers::pi / 2.0);
    const double tv = psi * std::sin(th + az) + w * std::sin(th + az + std::numbers::pi / 2.0);
    const double tau2 = tu * tu + tv * tv;
    return kEarthRateDegH * (f.a.dot(e) * (1.0 - tau2 / 2.0) + tu * f.u.dot(e) + tv * f.v.dot(e));
}

double GyroModel::compensation_rate_deg_h(Pointing actual) const {
    const auto& c = params_.compensation;
    if (c.mode == EarthCompensation::Mode::none) {
        return 0.0;
    }
    const Pointing p = c.mode == EarthCompensation::Mode::tracking ? actual : c.pointing;
    return kEarthRateDegH * frame(p).a.dot(earth_unit(c.latitude_deg));
}

void GyroModel::integrate_segment(const TurntableModel::Segment& s, Pointing pointing) {
    const double dt = s.t1 - s.t0;
    if (!(dt > 0.0)) {
        return;
    }
    const double b0 = params_.bias_deg_h / 3600.0;
    comp_deg_ += compensation_rate_deg_h(pointing) / 3600.0 * dt;
    if (s.omega0 == 0.0 && s.accel == 0.0) {
        integral_deg_ += (earth_rate_sensed_deg_h(pointing, s.theta0) / 3600.0 + b0) * dt;
        return;
    }
    const double c = params_.rate_error_ppm_per_100dps * 1e-6 / 100.0;
    const auto rate = [&](double t) {
        const double w = s.omega_at(t);
        return earth_rate_sensed_deg_h(pointing, s.theta_at(t)) / 3600.0 + c * std::abs(w) * w;
    };
    // Split where ω changes sign (|ω|ω is smooth on each side) and into pieces of at most
    // kMaxSubstepDeg of table motion; Simpson's rule on each piece.
    std::array<double, 3> cuts{s.t0, s.t1, s.t1};
    if (s.accel != 0.0) {
        const double tz = s.t0 - s.omega0 / s.accel;
        if (tz > s.t0 && tz < s.t1) {
            cuts = {s.t0, tz, s.t1};
        }
    }
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
        const double a = cuts[i];
        const double b = cuts[i + 1];
        if (!(b > a)) {
            continue;
        }
        const double sweep = std::abs(s.theta_at(b) - s.theta_at(a));
        const auto n = static_cast<int>(std::max(1.0, std::ceil(sweep / kMaxSubstepDeg)));
        const double h = (b - a) / n;
        for (int j = 0; j < n; ++j) {
            const double x0 = a + j * h;
            integral_deg_ += h / 6.0 * (rate(x0) + 4.0 * rate(x0 + h / 2.0) + rate(x0 + h));
        }
    }
    integral_deg_ += b0 * dt;
}

void GyroModel::advance(double t, const TurntableModel& table) {
    if (!started_) {
        started_ = true;
        theta_start_ = table.true_angle(t_);
        theta_now_ = theta_start_;
        pointing_now_ = table.pointing(t_);
    }
    if (!(t > t_)) {
        return;
    }
    const double change = table.pointing_change_time();
    for (auto s : table.segments(t_, t)) {
        // A re-pointing completes inside this piece: integrate the two parts apart.
        if (change > s.t0 && change < s.t1) {
            TurntableModel::Segment before = s;
            before.t1 = change;
            integrate_segment(before, table.pointing(s.t0));
            s.theta0 = s.theta_at(change);
            s.omega0 = s.omega_at(change);
            s.t0 = change;
        }
        integrate_segment(s, table.pointing(s.t0));
    }
    t_ = t;
    theta_now_ = table.true_angle(t);
    pointing_now_ = table.pointing(t);
    advance_noise(t);
}

double GyroModel::sensed_total_deg() const {
    return path_independent(theta_now_) - path_independent(theta_start_) + integral_deg_ +
           noise_angle(t_);
}

double GyroModel::bias_deg_h() const {
    const double tk = static_cast<double>(k_) * kNoiseStepS;
    const double f = std::clamp((t_ - tk) / kNoiseStepS, 0.0, 1.0);
    return params_.bias_deg_h + (b_k_ + f * (b_next_ - b_k_)) * 3600.0;
}

void GyroModel::zero() {
    zero_sensed_ = sensed_total_deg();
    zero_fine_ =
        static_cast<std::int64_t>(std::floor(k_true_ * params_.interpolation * zero_sensed_));
    zero_comp_ = comp_deg_;
}

GyroReading GyroModel::reading() const {
    GyroReading r;
    r.t = t_;
    const double sensed = sensed_total_deg() + quantization_deg(t_);
    const auto n = static_cast<double>(params_.interpolation);
    const auto fine = static_cast<std::int64_t>(std::floor(k_true_ * n * sensed));
    r.counts_total = static_cast<std::int64_t>(std::floor(k_true_ * sensed));
    const std::uint64_t modulus = 1ULL << static_cast<unsigned>(params_.counter_bits);
    const auto raw = static_cast<std::uint64_t>(static_cast<std::int64_t>(params_.counter_start) +
                                                counter_offset_ + r.counts_total);
    r.counter = static_cast<std::uint32_t>(raw & (modulus - 1U));
    r.angle_deg =
        static_cast<double>(fine - zero_fine_) / (n * params_.k_nominal) - (comp_deg_ - zero_comp_);
    r.sensed_deg = sensed - zero_sensed_;
    return r;
}

void GyroModel::set_counter_near_wrap(std::uint32_t counts_before_wrap) {
    const std::int64_t modulus = std::int64_t{1} << params_.counter_bits;
    const GyroReading r = reading();
    const std::int64_t current = static_cast<std::int64_t>(r.counter);
    const std::int64_t wanted = modulus - static_cast<std::int64_t>(counts_before_wrap);
    counter_offset_ += wanted - current;
}

}  // namespace gyrocal::sim
