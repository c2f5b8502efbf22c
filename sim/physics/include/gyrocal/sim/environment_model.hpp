#pragma once
// The laboratory (clause 6.2): temperature and humidity with a slow drift, a swing, and
// excursions injected on command. Deterministic: a function of time only.

#include <vector>

#include "gyrocal/sim/params.hpp"

namespace gyrocal::sim {

// A trapezoidal excursion: ramps by `delta` over `ramp_s`, holds for `hold_s`, ramps back.
struct Excursion {
    double start_s = 0.0;
    double delta = 0.0;
    double ramp_s = 60.0;
    double hold_s = 600.0;
    double at(double t) const;
};

class EnvironmentModel {
  public:
    explicit EnvironmentModel(const EnvironmentParams& params) : params_(params) {}

    double temperature_c(double t) const;
    double humidity_pct(double t) const;

    void add_temperature_excursion(const Excursion& e) { temperature_.push_back(e); }
    void add_humidity_excursion(const Excursion& e) { humidity_.push_back(e); }

    const EnvironmentParams& params() const { return params_; }

  private:
    EnvironmentParams params_;
    std::vector<Excursion> temperature_;
    std::vector<Excursion> humidity_;
};

}  // namespace gyrocal::sim
