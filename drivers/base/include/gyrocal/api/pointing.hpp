#pragma once
// Where the turntable's rotation axis (≈ the gyro's sensitive axis) points (clause 7.7).

#include <optional>
#include <string_view>

namespace gyrocal {

enum class Pointing { up, north, south, east, west };

std::string_view to_string(Pointing pointing);
std::optional<Pointing> parse_pointing(std::string_view text);

}  // namespace gyrocal
