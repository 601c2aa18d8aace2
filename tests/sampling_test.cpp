// Sample patterns: permutations are bijections; CMJ is stratified in 2D and in 1D projections.

#include <gtest/gtest.h>

#include <set>

#include "core/sampling.h"

using namespace mdlc;

TEST(Sampling, PermuteIsBijection) {
    for (uint32_t l : {1u, 2u, 3u, 7u, 16u, 100u, 257u}) {
        for (uint32_t p : {0u, 1u, 12345u, 0xdeadbeefu}) {
            std::set<uint32_t> seen;
            for (uint32_t i = 0; i < l; ++i) {
                uint32_t v = permute(i, l, p);
                ASSERT_LT(v, l);
                seen.insert(v);
            }
            EXPECT_EQ(seen.size(), l);
        }
    }
}

TEST(Sampling, CmjIsStratified) {
    for (uint32_t n : {1u, 4u, 9u, 16u, 7u, 12u, 64u}) {
        std::set<uint32_t> xs, ys;
        for (uint32_t s = 0; s < n; ++s) {
            vec2 u = cmj2D(s, n, 99u);
            ASSERT_GE(u.x, 0.f);
            ASSERT_LT(u.x, 1.f);
            ASSERT_GE(u.y, 0.f);
            ASSERT_LT(u.y, 1.f);
            ys.insert(static_cast<uint32_t>(u.y * n));  // one sample per 1/n row
        }
        EXPECT_EQ(ys.size(), n);
        // 2D: for square n, one sample per √n×√n cell.
        auto m = static_cast<uint32_t>(std::sqrt(static_cast<float>(n)));
        if (m * m == n) {
            std::set<uint32_t> cells;
            for (uint32_t s = 0; s < n; ++s) {
                vec2 u = cmj2D(s, n, 5u);
                cells.insert(static_cast<uint32_t>(u.x * m) * m + static_cast<uint32_t>(u.y * m));
            }
            EXPECT_EQ(cells.size(), n);
        }
    }
}

TEST(Sampling, StreamsDiffer) {
    EXPECT_NE(streamSeed(1, 2, 3), streamSeed(1, 3, 2));
    EXPECT_NE(streamSeed(1, 2), streamSeed(2, 2));
    Rng a(5), b(5);
    for (int i = 0; i < 10; ++i) EXPECT_EQ(a.next(), b.next());
}
