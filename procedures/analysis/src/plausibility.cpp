#include "plausibility.hpp"

#include <cmath>
#include <cstdio>

namespace gyrocal::analysis::detail {

namespace {

std::string figure(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

constexpr double kSixteenBitWrap = 65536.0;  // 2¹⁶ counts

// Every run agrees with N once whole 16-bit wraps are added back, and at least one run had
// lost one: the counts are a 16-bit counter's, read as a wider one.
bool wrapped_at_sixteen_bits(std::span<const KRunFigures> runs, double nominal, double tol) {
    bool any_wrap = false;
    for (const auto& r : runs) {
        if (r.inertial_deg == 0.0) {
            return false;
        }
        const double expected = nominal * r.inertial_deg;
        const double wraps = std::round((expected - r.counts) / kSixteenBitWrap);
        const double k_i = (r.counts + wraps * kSixteenBitWrap) / r.inertial_deg;
        if (std::abs(k_i - nominal) > tol * nominal) {
            return false;
        }
        any_wrap = any_wrap || wraps != 0.0;
    }
    return any_wrap;
}

}  // namespace

std::optional<std::string> implausible_k(double k, std::span<const KRunFigures> runs,
                                         const StationInputs& station) {
    const std::string k_text = "K = " + figure(k, 2) + " counts/°";
    if (station.counts_per_deg) {
        const double nominal = *station.counts_per_deg;
        const double tol = station.counts_per_deg_tolerance_percent / 100.0;
        if (std::abs(k - nominal) <= tol * nominal) {
            return std::nullopt;
        }
        const std::string declared = " is outside the station's gyro.counts_per_deg " +
                                     figure(nominal, 0) + " ± " +
                                     figure(station.counts_per_deg_tolerance_percent, 0) +
                                     " % (gyro.counts_per_deg_tolerance_percent), so it is "
                                     "refused. Likely cause: ";
        if (std::abs(k + nominal) <= tol * nominal) {
            return k_text + declared +
                   "the axis sign: the gyro counts against the table's positive rotation (its "
                   "mounting, the DAQ's count direction or turntable.positive_rotation)";
        }
        if (wrapped_at_sixteen_bits(runs, nominal, tol)) {
            const std::string width =
                station.counter_bits ? std::to_string(*station.counter_bits) + "-bit" : "wider";
            return k_text + declared +
                   "the counter width: the counts are a 16-bit counter's, read as a " + width +
                   " one (they agree with " + figure(nominal, 0) +
                   " counts/° once the lost wraps of 2^16 counts are added); set the gyro "
                   "driver's counter_bits: 16";
        }
        return k_text + declared +
               "a wrong counter width (the gyro driver's counter_bits), the axis sign, or a "
               "wrong gyro.counts_per_deg";
    }
    if (k < 0.0) {
        return k_text +
               " is negative, so it is refused. Likely cause: the axis sign (the gyro counts "
               "against the table's positive rotation: its mounting, the DAQ's count direction "
               "or turntable.positive_rotation), or a counter read wider than it is (the gyro "
               "driver's counter_bits); gyro.counts_per_deg lets the station say which";
    }
    if (station.counter_bits) {
        const double half_range = std::ldexp(1.0, *station.counter_bits - 1);
        for (const auto& r : runs) {
            if (std::abs(r.counts) >= half_range) {
                return k_text + ": a run counted " + figure(r.counts, 0) + " counts, beyond the ±" +
                       figure(half_range, 0) + " a " + std::to_string(*station.counter_bits) +
                       "-bit counter can count in one move, so it is refused. Likely cause: the "
                       "counter width (the gyro driver's counter_bits)";
            }
        }
    }
    return std::nullopt;
}

}  // namespace gyrocal::analysis::detail
