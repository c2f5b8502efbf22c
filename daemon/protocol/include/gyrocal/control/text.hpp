#pragma once
// The control API's limits on the names a client sends; the check itself (printable UTF-8,
// bounded) and printable() live in the base library (api/text.hpp), so that the token store
// checks names without linking the control protocol.

#include <cstddef>

#include "gyrocal/api/text.hpp"

namespace gyrocal::control {

// Longest name the control API accepts (operator, instrument model and serial, station,
// session id, prompt id): a line of a certificate, not a document.
inline constexpr std::size_t kMaxNameBytes = 256;
// Longest procedure path ("clause7/full"): PATH_MAX.
inline constexpr std::size_t kMaxPathBytes = 4096;

using gyrocal::printable;
using gyrocal::text_problem;

}  // namespace gyrocal::control
