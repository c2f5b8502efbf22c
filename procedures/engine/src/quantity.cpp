#include "gyrocal/engine/quantity.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace gyrocal::engine {

std::string describe(Dimension d) {
    if (d == kNumber) {
        return "a number";
    }
    if (d == kAngle) {
        return "an angle (deg, arcmin, arcsec)";
    }
    if (d == kTime) {
        return "a time (s, min, h)";
    }
    if (d == kRate) {
        return "an angular rate (deg/s, deg/h)";
    }
    if (d == kAcceleration) {
        return "an angular acceleration (deg/s^2)";
    }
    if (d == kTemperature) {
        return "a temperature (degC)";
    }
    if (d == kTemperatureRate) {
        return "a temperature change rate (degC/h)";
    }
    if (d == kPercent) {
        return "a percentage (%)";
    }
    std::string out = "a quantity of unit";
    const auto part = [&](const char* name, int e) {
        if (e != 0) {
            out += std::string{" "} + name + (e == 1 ? "" : "^" + std::to_string(e));
        }
    };
    part("deg", d.angle);
    part("s", d.time);
    part("degC", d.temperature);
    part("%", d.percent);
    return out;
}

namespace {

struct NamedUnit {
    std::string_view name;
    Unit unit;
};

constexpr std::array kUnits = {
    NamedUnit{"deg", {1.0, kAngle}},
    NamedUnit{"\u00b0", {1.0, kAngle}},
    NamedUnit{"arcmin", {1.0 / 60.0, kAngle}},
    NamedUnit{"\u2032", {1.0 / 60.0, kAngle}},
    NamedUnit{"arcsec", {1.0 / 3600.0, kAngle}},
    NamedUnit{"\u2033", {1.0 / 3600.0, kAngle}},
    NamedUnit{"rad", {180.0 / 3.14159265358979323846, kAngle}},
    NamedUnit{"s", {1.0, kTime}},
    NamedUnit{"ms", {1.0e-3, kTime}},
    NamedUnit{"min", {60.0, kTime}},
    NamedUnit{"h", {3600.0, kTime}},
    NamedUnit{"degC", {1.0, kTemperature}},
    NamedUnit{"\u00b0C", {1.0, kTemperature}},
    NamedUnit{"%", {1.0, kPercent}},
};

std::optional<Unit> simple_unit(std::string_view text) {
    int power = 1;
    if (const auto caret = text.find('^'); caret != std::string_view::npos) {
        const std::string_view exponent = text.substr(caret + 1);
        const auto [ptr, ec] =
            std::from_chars(exponent.data(), exponent.data() + exponent.size(), power);
        if (ec != std::errc{} || ptr != exponent.data() + exponent.size() || power < 1 ||
            power > 3) {
            return std::nullopt;
        }
        text = text.substr(0, caret);
    }
    for (const auto& u : kUnits) {
        if (u.name == text) {
            Unit out{1.0, kNumber};
            for (int i = 0; i < power; ++i) {
                out.scale *= u.unit.scale;
                out.dim = out.dim * u.unit.dim;
            }
            return out;
        }
    }
    return std::nullopt;
}

}  // namespace

std::optional<Unit> parse_unit(std::string_view text) {
    if (text.empty()) {
        return std::nullopt;
    }
    Unit out{1.0, kNumber};
    bool first = true;
    while (true) {
        const auto slash = text.find('/');
        const auto part = simple_unit(text.substr(0, slash));
        if (!part) {
            return std::nullopt;
        }
        if (first) {
            out = *part;
        } else {
            out.scale /= part->scale;
            out.dim = out.dim / part->dim;
        }
        first = false;
        if (slash == std::string_view::npos) {
            return out;
        }
        text = text.substr(slash + 1);
    }
}

std::string format_number(double v) {
    if (v == 0.0) {
        return "0";  // also for -0
    }
    std::array<char, 32> buf{};
    const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    return ec == std::errc{} ? std::string(buf.data(), ptr) : std::string{"?"};
}

std::string format_quantity(const Quantity& q) {
    const std::string n = format_number(q.value);
    if (q.dim == kNumber) {
        return n;
    }
    if (q.dim == kAngle) {
        return n + " deg";
    }
    if (q.dim == kTime) {
        return n + " s";
    }
    if (q.dim == kRate) {
        return n + " deg/s";
    }
    if (q.dim == kAcceleration) {
        return n + " deg/s^2";
    }
    if (q.dim == kTemperature) {
        return n + " degC";
    }
    if (q.dim == kTemperatureRate) {
        return n + " degC/s";
    }
    if (q.dim == kPercent) {
        return n + " %";
    }
    return n + " (" + describe(q.dim) + ")";
}

}  // namespace gyrocal::engine
