#pragma once
// Angle and angular-rate values with their unit in the type, so that a degree is never mistaken
// for an arcsecond (the specification mixes °, ″, °/s and °/h in one table).

#include <chrono>
#include <compare>
#include <numbers>

namespace gyrocal {

inline constexpr double kArcsecPerDeg = 3600.0;
inline constexpr double kSecondsPerHour = 3600.0;

// A plane angle. Stored in degrees, the unit the turntable and the specification use.
class Angle {
  public:
    constexpr Angle() = default;
    static constexpr Angle degrees(double deg) { return Angle{deg}; }
    static constexpr Angle arcseconds(double arcsec) { return Angle{arcsec / kArcsecPerDeg}; }
    static constexpr Angle radians(double rad) { return Angle{rad * 180.0 / std::numbers::pi}; }

    constexpr double deg() const { return deg_; }
    constexpr double arcsec() const { return deg_ * kArcsecPerDeg; }
    constexpr double rad() const { return deg_ * std::numbers::pi / 180.0; }

    constexpr Angle operator-() const { return Angle{-deg_}; }
    constexpr Angle& operator+=(Angle other) {
        deg_ += other.deg_;
        return *this;
    }
    constexpr Angle& operator-=(Angle other) {
        deg_ -= other.deg_;
        return *this;
    }
    friend constexpr Angle operator+(Angle a, Angle b) { return Angle{a.deg_ + b.deg_}; }
    friend constexpr Angle operator-(Angle a, Angle b) { return Angle{a.deg_ - b.deg_}; }
    friend constexpr Angle operator*(Angle a, double s) { return Angle{a.deg_ * s}; }
    friend constexpr Angle operator*(double s, Angle a) { return Angle{a.deg_ * s}; }
    friend constexpr Angle operator/(Angle a, double s) { return Angle{a.deg_ / s}; }
    friend constexpr double operator/(Angle a, Angle b) { return a.deg_ / b.deg_; }
    friend constexpr auto operator<=>(Angle, Angle) = default;

  private:
    constexpr explicit Angle(double deg) : deg_(deg) {}
    double deg_ = 0.0;
};

using Seconds = std::chrono::duration<double>;

// An angular rate. Stored in degrees per second, the turntable's unit; the gyro's bias and
// the Earth rate are usually quoted in degrees per hour.
class AngularRate {
  public:
    constexpr AngularRate() = default;
    static constexpr AngularRate deg_per_s(double v) { return AngularRate{v}; }
    static constexpr AngularRate deg_per_h(double v) { return AngularRate{v / kSecondsPerHour}; }
    static constexpr AngularRate rad_per_s(double v) {
        return AngularRate{v * 180.0 / std::numbers::pi};
    }

    constexpr double deg_s() const { return deg_s_; }
    constexpr double deg_h() const { return deg_s_ * kSecondsPerHour; }
    constexpr double rad_s() const { return deg_s_ * std::numbers::pi / 180.0; }

    constexpr AngularRate operator-() const { return AngularRate{-deg_s_}; }
    friend constexpr AngularRate operator+(AngularRate a, AngularRate b) {
        return AngularRate{a.deg_s_ + b.deg_s_};
    }
    friend constexpr AngularRate operator-(AngularRate a, AngularRate b) {
        return AngularRate{a.deg_s_ - b.deg_s_};
    }
    friend constexpr AngularRate operator*(AngularRate a, double s) {
        return AngularRate{a.deg_s_ * s};
    }
    friend constexpr AngularRate operator*(double s, AngularRate a) {
        return AngularRate{a.deg_s_ * s};
    }
    // Angle turned at this rate over a duration.
    template <class Rep, class Period>
    friend constexpr Angle operator*(AngularRate r, std::chrono::duration<Rep, Period> d) {
        return Angle::degrees(r.deg_s_ * std::chrono::duration_cast<Seconds>(d).count());
    }
    // Time to turn an angle at this rate.
    friend constexpr Seconds operator/(Angle a, AngularRate r) {
        return Seconds{a.deg() / r.deg_s_};
    }
    friend constexpr auto operator<=>(AngularRate, AngularRate) = default;

  private:
    constexpr explicit AngularRate(double deg_s) : deg_s_(deg_s) {}
    double deg_s_ = 0.0;
};

}  // namespace gyrocal
