// Issue 27: the Allan-deviation analysis as JSON (allan_json.hpp has the shape).

#include "gyrocal/report/allan_json.hpp"

#include <optional>

namespace gyrocal::report {

namespace {

using metrology::NoiseCoefficient;

template <class Field>
nlohmann::ordered_json noise_object(const metrology::AllanNoiseTerms& n, Field field) {
    auto value = [&](const std::optional<NoiseCoefficient>& c) -> nlohmann::ordered_json {
        return c ? nlohmann::ordered_json(field(*c)) : nlohmann::ordered_json(nullptr);
    };
    return {{"quantization_arcsec", value(n.quantization_arcsec)},
            {"arw_deg_sqrt_h", value(n.arw_deg_sqrt_h)},
            {"bias_instability_deg_h", value(n.bias_instability_deg_h)},
            {"rrw_deg_h_sqrt_h", value(n.rrw_deg_h_sqrt_h)},
            {"rate_ramp_deg_h2", value(n.rate_ramp_deg_h2)}};
}

}  // namespace

nlohmann::ordered_json allan_json(const metrology::AllanAnalysis& analysis) {
    nlohmann::ordered_json tau = nlohmann::ordered_json::array();
    nlohmann::ordered_json adev = nlohmann::ordered_json::array();
    nlohmann::ordered_json low = nlohmann::ordered_json::array();
    nlohmann::ordered_json high = nlohmann::ordered_json::array();
    nlohmann::ordered_json terms = nlohmann::ordered_json::array();
    for (const auto& p : analysis.points) {
        tau.push_back(p.tau_s);
        adev.push_back(p.adev_deg_h);
        low.push_back(p.ci68_low_deg_h);
        high.push_back(p.ci68_high_deg_h);
        terms.push_back(p.n_terms);
    }
    nlohmann::ordered_json j;
    j["tau_s"] = std::move(tau);
    j["adev_deg_h"] = std::move(adev);
    j["ci68_low_deg_h"] = std::move(low);
    j["ci68_high_deg_h"] = std::move(high);
    j["n_terms"] = std::move(terms);
    j["noise"] = noise_object(analysis.noise, [](const NoiseCoefficient& c) { return c.value; });
    j["noise_u"] = noise_object(analysis.noise, [](const NoiseCoefficient& c) { return c.u; });
    return j;
}

}  // namespace gyrocal::report
