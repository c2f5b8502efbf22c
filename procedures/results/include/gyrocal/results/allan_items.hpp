#pragma once
// The supplementary rows of the Allan-deviation analysis (issue 27): the five noise terms of the
// IEEE Std 952 Annex C slope method, each a catalogue row marked supplementary (outside the
// specification), in the order Q, N, B, K, R. Their ids carry an "ADEV." prefix: K and R are
// already the scale factor and the repeatability of clause 5.

#include <array>

#include "gyrocal/results/catalogue.hpp"

namespace gyrocal::results {

inline constexpr ItemId kAdevQ{"ADEV.Q"};  // quantization noise, ″
inline constexpr ItemId kAdevN{"ADEV.N"};  // angle random walk, °/√h
inline constexpr ItemId kAdevB{"ADEV.B"};  // bias instability, °/h
inline constexpr ItemId kAdevK{"ADEV.K"};  // rate random walk, °/h/√h
inline constexpr ItemId kAdevR{"ADEV.R"};  // rate ramp, °/h²

const std::array<ItemDefinition, 5>& allan_rows();

}  // namespace gyrocal::results
