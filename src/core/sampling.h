#pragma once
// Deterministic random numbers and stratified sample patterns.
//
// Every random stream is derived from (seed, purpose, indices...) by hashing, never from a
// shared generator, so results do not depend on thread count or scheduling.

#include <cmath>
#include <cstdint>

#include "core/math.h"

namespace mdlc {

/// SplitMix64 finaliser: a strong 64-bit mix.
inline uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

/// Hash of a seed and up to four stream coordinates.
inline uint64_t streamSeed(uint64_t seed, uint64_t a, uint64_t b = 0, uint64_t c = 0,
                           uint64_t d = 0) {
    uint64_t h = mix64(seed);
    h = mix64(h ^ a);
    h = mix64(h ^ b);
    h = mix64(h ^ c);
    return mix64(h ^ d);
}

/// Stream purposes, so that different uses of one seed never share a stream.
enum class Stream : uint64_t {
    Pixel = 1,
    AreaLights = 2,
    LightTree = 3,
    Environment = 4,
    Indirect = 5,
    // 6 was the gather tree's representatives, which the tree no longer draws.
    PairReps = 7,   ///< MDLC: the representatives (gather and light) of the cut's pairs
    Frame = 8,      ///< the batch renderer: frame F's seed, streamSeed(seed, Frame, F)
    FreshReps = 9,  ///< lightcuts: the fresh representatives of --fresh-estimates
};

/// PCG32 (O'Neill 2014): small, fast, statistically good.
class Rng {
  public:
    explicit Rng(uint64_t seed, uint64_t stream = 0x14057b7ef767814full) {
        inc_ = (stream << 1u) | 1u;
        state_ = 0;
        next();
        state_ += seed;
        next();
    }
    uint32_t next() {
        uint64_t old = state_;
        state_ = old * 6364136223846793005ull + inc_;
        auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
        auto rot = static_cast<uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
    }
    /// Uniform in [0, 1).
    float uniform() { return static_cast<float>(next() >> 8) * 0x1p-24f; }
    /// Uniform integer in [0, n).
    uint32_t below(uint32_t n) { return static_cast<uint32_t>((uint64_t(next()) * n) >> 32); }

  private:
    uint64_t state_, inc_;
};

/// Kensler's hashed permutation: a bijection of [0, l) chosen by p (cycle walking).
uint32_t permute(uint32_t i, uint32_t l, uint32_t p);
/// Hashed uniform float in [0, 1) of (i, p).
float hashFloat(uint32_t i, uint32_t p);

/// Correlated multi-jittered sample s of n in [0,1)² (Kensler 2013, "Correlated Multi-Jittered
/// Sampling"): stratified in 2D and in each 1D projection for any n; p selects the pattern.
vec2 cmj2D(uint32_t s, uint32_t n, uint32_t p);
/// Stratified 1D sample s of n: (π(s) + jitter) / n.
float stratified1D(uint32_t s, uint32_t n, uint32_t p);

/// Uniform point on a triangle from a unit-square sample: barycentrics (b1, b2) of the second
/// and third vertex (area-preserving square-root map, Shirley & Chiu style).
inline vec2 squareToTriangle(const vec2& u) {
    float su = std::sqrt(u.x);
    return {su * (1.f - u.y), su * u.y};
}

}  // namespace mdlc
