#pragma once
// The procedure engine's limits (issue 14; README "`gyrocal validate` and procedure files"):
// a hostile or careless procedure is refused at file:line:column with the limit stated, before
// it can overflow the stack or spend the machine's memory and time. The limits on any YAML
// the project reads (file size, nesting, alias expansion) are in gyrocal/api/yaml_reader.hpp.

#include <cstddef>

namespace gyrocal::engine {

// Nesting of '(' and unary '-' in one expression. Each level is four frames of the recursive
// descent (expr → term → unary → primary); the shipped procedures use none.
inline constexpr int kMaxExpressionDepth = 64;
// Characters of one expression, 8 times the longest shipped, "$max_time_margin + $stop /
// $rate" (32). Parsing is linear in it; the limit keeps messages and depth in proportion.
inline constexpr std::size_t kMaxExpressionLength = 256;
}  // namespace gyrocal::engine
