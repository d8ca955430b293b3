// paper_pj.hpp - progressive jittered sampling written the way the published listing reads.
//
// Christensen, Kensler and Kilpatrick, "Progressive Multi-Jittered Sample Sequences" (Computer
// Graphics Forum 37(4), 2018) give PJ as a loop over levels: for each old sample, find its cell
// and sub-quadrant by scaling its coordinates, then place three children with fresh uniform
// jitter from a sequential generator. The seed paper (Ko, Jung, Lee, "GPU-Based Parallel
// Progressive Jittered Sampling") measured that loop on the CPU as its baseline (Table 1).
//
// This is a benchmark baseline and a test subject, not a ppj backend: it uses the process-wide
// drand48 stream (so it is neither reproducible per index nor thread-safe), and its arithmetic
// is the coordinate type's. With Real = double it is the baseline the seed timed; with
// Real = float it is what a naive GPU port computes (float coordinates, a table of float random
// numbers, cell = floor(x * n)), which loses the stratification at large counts.
#pragma once

#include <cstdint>
#include <cstdlib>

namespace ppj::bench {

// One uniform number from drand48 in the coordinate type (a float table of random numbers
// holds drand48's doubles rounded to float, so 1.0f can occur).
template <typename Real>
inline Real paper_uniform() {
    return static_cast<Real>(drand48());
}

// A point jittered uniformly inside sub-quadrant (xhalf, yhalf) of cell (i, j) of the n x n grid.
template <typename Real>
inline void paper_point(int i, int j, int xhalf, int yhalf, Real n, Real* xy) {
    const Real half = static_cast<Real>(0.5);
    xy[0] = (static_cast<Real>(i) + half * (static_cast<Real>(xhalf) + paper_uniform<Real>())) / n;
    xy[1] = (static_cast<Real>(j) + half * (static_cast<Real>(yhalf) + paper_uniform<Real>())) / n;
}

// Samples [0, count) of PJ into xy (x0, y0, x1, y1, ...), with drand48 seeded by `seed`.
template <typename Real>
void paper_pj(std::uint64_t count, long seed, Real* xy) {
    if (count == 0) {
        return;
    }
    srand48(seed);
    xy[0] = paper_uniform<Real>();
    xy[1] = paper_uniform<Real>();
    int side = 1;  // the grid of level N = side^2 is side x side
    for (std::uint64_t n = 1; n < count; n *= 4, side *= 2) {
        const Real scale = static_cast<Real>(side);
        for (std::uint64_t s = 0; s < n; ++s) {
            const Real x = xy[2 * s];
            const Real y = xy[2 * s + 1];
            // The old sample's cell and its sub-quadrant in that cell.
            const int i = static_cast<int>(scale * x);
            const int j = static_cast<int>(scale * y);
            int xhalf = static_cast<int>(static_cast<Real>(2) * (scale * x - static_cast<Real>(i)));
            int yhalf = static_cast<int>(static_cast<Real>(2) * (scale * y - static_cast<Real>(j)));
            // N+s: the diagonally opposite sub-quadrant.
            xhalf = 1 - xhalf;
            yhalf = 1 - yhalf;
            if (n + s < count) {
                paper_point(i, j, xhalf, yhalf, scale, xy + 2 * (n + s));
            }
            // 2N+s: one of the two remaining ones, at random; 3N+s: the last one.
            if (drand48() < 0.5) {
                xhalf = 1 - xhalf;
            } else {
                yhalf = 1 - yhalf;
            }
            if (2 * n + s < count) {
                paper_point(i, j, xhalf, yhalf, scale, xy + 2 * (2 * n + s));
            }
            xhalf = 1 - xhalf;
            yhalf = 1 - yhalf;
            if (3 * n + s < count) {
                paper_point(i, j, xhalf, yhalf, scale, xy + 2 * (3 * n + s));
            }
        }
    }
}

}  // namespace ppj::bench
