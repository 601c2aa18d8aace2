#include "core/sampling.h"

namespace mdlc {

// Constants from Kensler, "Correlated Multi-Jittered Sampling", Pixar TM 13-01 (2013).
uint32_t permute(uint32_t i, uint32_t l, uint32_t p) {
    if (l <= 1) return 0;
    uint32_t w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    // Each step is a bijection on the low bits selected by w, so walking the cycle until the
    // value falls below l yields a bijection of [0, l).
    do {
        i ^= p;
        i *= 0xe170893d;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3f;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1 | p >> 27;
        i *= 0x6935fa69;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3;
        i ^= (i & w) >> 2;
        i *= 0xc860a3df;
        i &= w;
        i ^= i >> 5;
    } while (i >= l);
    return (i + p) % l;
}

float hashFloat(uint32_t i, uint32_t p) {
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i *= 0xb36534e5;
    i ^= i >> 12;
    i ^= i >> 21;
    i *= 0x93fc4795;
    i ^= 0xdf6e307f;
    i ^= i >> 17;
    i *= 1 | p >> 18;
    return static_cast<float>(i >> 8) * 0x1p-24f;
}

vec2 cmj2D(uint32_t s, uint32_t n, uint32_t p) {
    auto m = static_cast<uint32_t>(std::sqrt(static_cast<float>(n)));
    if (m == 0) m = 1;
    uint32_t rows = (n + m - 1) / m;
    s = permute(s, n, p * 0x51633e2du);
    uint32_t sx = permute(s % m, m, p * 0x68bc21ebu);
    uint32_t sy = permute(s / m, rows, p * 0x02e5be93u);
    float jx = hashFloat(s, p * 0x967a889bu);
    float jy = hashFloat(s, p * 0x368cc8b7u);
    vec2 r((static_cast<float>(sx) + (static_cast<float>(sy) + jx) / rows) / m,
           (static_cast<float>(s) + jy) / n);
    return glm::min(r, vec2(0x1.fffffep-1f));
}

float stratified1D(uint32_t s, uint32_t n, uint32_t p) {
    uint32_t k = permute(s, n, p * 0x8d1a5a2bu);
    float v = (static_cast<float>(k) + hashFloat(s, p * 0x2a5c5e3fu)) / static_cast<float>(n);
    return std::min(v, 0x1.fffffep-1f);
}

}  // namespace mdlc
