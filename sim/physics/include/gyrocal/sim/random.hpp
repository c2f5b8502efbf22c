#pragma once
// Counter-based random numbers: the n-th draw of a named stream is a pure function of
// (seed, stream, n). Noise at a time step does not depend on how often, or in what pattern,
// the simulator was queried before it, and nothing depends on the standard library's
// distribution algorithms, which differ between implementations.

#include <cstdint>
#include <string_view>

namespace gyrocal::sim {

// splitmix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
constexpr std::uint64_t mix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31U);
}

// 64-bit FNV-1a (Fowler, Noll, Vo): a stable hash of a run key, to seed a run's noise.
constexpr std::uint64_t fnv1a64(std::string_view text) {
    std::uint64_t h = 0xCBF29CE484222325ULL;
    for (const char c : text) {
        h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ULL;
    }
    return h;
}

// Streams of independent draws.
enum class Stream : std::uint64_t {
    bias = 1,          // Gauss–Markov bias driving noise
    arw = 2,           // angle random walk
    positioning = 3,   // turntable positioning error per move
    rate = 4,          // turntable rate error per move
    flicker = 5,       // the bias instability's Gauss–Markov terms (sim.gyro.noise)
    rrw = 6,           // rate random walk
    quantization = 7,  // white angle error of the counts
};

class CounterRng {
  public:
    explicit constexpr CounterRng(std::uint64_t seed) : seed_(seed) {}

    std::uint64_t bits(Stream s, std::uint64_t n, std::uint64_t k = 0) const {
        return mix64(mix64(mix64(seed_ ^ static_cast<std::uint64_t>(s)) ^ n) ^ k);
    }
    // Uniform in [0, 1).
    double uniform(Stream s, std::uint64_t n, std::uint64_t k = 0) const;
    // Uniform in [−a, a].
    double symmetric(Stream s, std::uint64_t n, double a) const;
    // Standard normal (Box–Muller on two uniform draws).
    double normal(Stream s, std::uint64_t n) const;

  private:
    std::uint64_t seed_;
};

}  // namespace gyrocal::sim
