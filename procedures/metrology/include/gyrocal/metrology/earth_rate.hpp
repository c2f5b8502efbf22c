#pragma once
// The Earth's rotation as the gyro sees it (SPEC "Physical constants"). The raw pulse count of
// an optical gyro measures rotation in inertial space, so a count taken while the table turns
// θ also holds the Earth's rotation about the sensitive axis over the run.

#include <optional>
#include <string_view>

#include "gyrocal/api/units.hpp"

namespace gyrocal::metrology {

// Sidereal rotation rate of the Earth, Ωe = 7.292115×10⁻⁵ rad/s (15.041 °/h).
inline constexpr double kEarthRateRadPerS = 7.292115e-5;
inline constexpr AngularRate kEarthRate = AngularRate::rad_per_s(kEarthRateRadPerS);

// Where the turntable's rotation axis (≈ the gyro's sensitive axis) points (clause 7.7).
enum class Pointing { up, north, south, east, west };

std::string_view to_string(Pointing pointing);
std::optional<Pointing> parse_pointing(std::string_view text);

// Component of the Earth rate along an axis pointing `pointing` at geodetic latitude φ
// (north positive, degrees). Up: Ωe·sin φ; north: Ωe·cos φ; south: −Ωe·cos φ; east/west: 0.
// Sign convention: positive rotation is right-handed about the pointing direction (for an
// axis pointing up, counter-clockwise seen from above), the same sense as a positive table
// angle. Precondition: −90 ≤ φ ≤ 90.
AngularRate earth_rate_along(Pointing pointing, double latitude_deg);

}  // namespace gyrocal::metrology
