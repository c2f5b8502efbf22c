#pragma once
// Quantities of the procedure language: a number with the dimension of its unit, so that a
// rate is never read where a time is meant (DESIGN "Procedures": units are written in the file
// and checked). Values are kept in the station's base units: deg, s, degC and %.

#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace gyrocal::engine {

// Exponents of the base units deg, s, degC and %.
struct Dimension {
    int angle = 0;
    int time = 0;
    int temperature = 0;
    int percent = 0;

    friend constexpr bool operator==(Dimension, Dimension) = default;
    friend constexpr Dimension operator*(Dimension a, Dimension b) {
        return {a.angle + b.angle, a.time + b.time, a.temperature + b.temperature,
                a.percent + b.percent};
    }
    friend constexpr Dimension operator/(Dimension a, Dimension b) {
        return {a.angle - b.angle, a.time - b.time, a.temperature - b.temperature,
                a.percent - b.percent};
    }
};

inline constexpr Dimension kNumber{};
inline constexpr Dimension kAngle{1, 0, 0, 0};
inline constexpr Dimension kTime{0, 1, 0, 0};
inline constexpr Dimension kRate{1, -1, 0, 0};
inline constexpr Dimension kAcceleration{1, -2, 0, 0};
inline constexpr Dimension kTemperature{0, 0, 1, 0};
inline constexpr Dimension kTemperatureRate{0, -1, 1, 0};
inline constexpr Dimension kPercent{0, 0, 0, 1};

// "an angular rate (deg/s)", "a time (s, min, h)", "a number", …: for messages.
std::string describe(Dimension d);

struct Quantity {
    double value = 0.0;  // in base units: deg, s, degC, %
    Dimension dim;
    bool has_unit = false;  // false for a bare number (no unit anywhere in the expression)
};

// A unit: its factor to the base units and its dimension. Accepts deg (°), arcmin (′),
// arcsec (″), rad, s, ms, min, h, degC (°C), %, and quotients and powers of them: deg/s,
// deg/h, deg/s^2, degC/h.
struct Unit {
    double scale = 1.0;
    Dimension dim;
};
std::optional<Unit> parse_unit(std::string_view text);

// A value of the language: a quantity, or a word (a pointing, an item, "max").
using Value = std::variant<Quantity, std::string>;

// The value in its base unit: "60 deg/s", "2.5 s", "30 deg", "12" for a number.
std::string format_quantity(const Quantity& q);
// The number in the base unit in shortest round-trip form ("90", "0.5").
std::string format_number(double v);

}  // namespace gyrocal::engine
