#pragma once
// Unwraps the gyro's free-running pulse counter, which wraps at 2^16 or 2^32, into a
// monotonic-in-spirit int64, so a run that crosses a wrap still counts Cᵢ (clause 7.1) right.

#include <cstdint>

namespace gyrocal::protocol {

// Assumes successive readings differ by less than half the counter's range: a difference of
// exactly half the range counts as backwards. One per counter; not thread-safe.
class CounterUnwrapper {
  public:
    // bits: 16 or 32; anything else throws std::invalid_argument.
    explicit CounterUnwrapper(int bits);

    // The first call (and the first after reset()) returns raw sign-extended from `bits`
    // (0xFFFF with 16 bits is -1); every later call adds the wrapped difference from the
    // previous raw value. Bits of raw above `bits` are ignored.
    std::int64_t unwrap(std::uint32_t raw);
    void reset();

    int bits() const { return bits_; }

  private:
    int bits_;
    std::uint32_t mask_;
    bool started_ = false;
    std::uint32_t last_raw_ = 0;
    std::int64_t value_ = 0;
};

}  // namespace gyrocal::protocol
