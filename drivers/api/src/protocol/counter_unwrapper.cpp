#include "gyrocal/api/protocol/counter_unwrapper.hpp"

#include <stdexcept>
#include <string>

namespace gyrocal::protocol {

CounterUnwrapper::CounterUnwrapper(int bits) : bits_(bits) {
    if (bits != 16 && bits != 32) {
        throw std::invalid_argument("CounterUnwrapper: bits must be 16 or 32, got " +
                                    std::to_string(bits));
    }
    mask_ = bits == 32 ? 0xFFFFFFFFU : 0xFFFFU;
}

std::int64_t CounterUnwrapper::unwrap(std::uint32_t raw) {
    raw &= mask_;
    const std::int64_t range = std::int64_t{1} << bits_;
    const std::int64_t half = range / 2;
    if (!started_) {
        started_ = true;
        value_ = raw >= half ? std::int64_t{raw} - range : std::int64_t{raw};
    } else {
        // The difference modulo 2^bits, taken into [-half, half).
        std::int64_t diff = (std::int64_t{raw} - std::int64_t{last_raw_}) & (range - 1);
        if (diff >= half) {
            diff -= range;
        }
        value_ += diff;
    }
    last_raw_ = raw;
    return value_;
}

void CounterUnwrapper::reset() {
    started_ = false;
    last_raw_ = 0;
    value_ = 0;
}

}  // namespace gyrocal::protocol
