// sobol_vector.hpp - the vector kernel of sobol-1's odd pairs (Sobol' dimensions 2 and 3 of a
// domain) in backend "cpu", written once over a lane type V.
//
// Included by pmj02_simd.cpp after pmj02_vector.hpp, in each vector region; like that file it has
// no #include and no include guard. Besides pmj02_vector.hpp's operations it uses V::permute and
// V::first (pmj02_batch.hpp's).
//
// The W lanes of a vector are the W indices of one aligned block (the rows' first index a
// multiple of W): the index shuffle maps an aligned block onto an aligned block, so the lanes'
// shuffled indices share all bits above the low log2(W) ones. Dimensions 2 and 3 are then one
// table walk for the shared high part (on scalar registers, sobol_kernels.hpp) and one permute
// of a W-entry table for the low bits: a few operations per vector, where the definition's
// unrolled product over the 32 index bits costs about five per bit and lane.

// Dimensions 2 and 3 of the W lanes' indices j (one aligned block of W, shuffled or not), bit-reversed.
struct Sobol23Lanes {
    const Sobol23Tables* tables;
    R low2;  // lane l: rev(x2(l)), l < W
    R low3;
    Sobol23Lanes() : tables(&sobol23_tables()) {
        alignas(64) std::uint32_t a[V::W];
        alignas(64) std::uint32_t b[V::W];
        for (unsigned l = 0; l < V::W; ++l) {
            const glm::uvec2 r = sobol::sobol1_dims23_reversed(l);
            a[l] = r.x;
            b[l] = r.y;
        }
        low2 = V::load(a);
        low3 = V::load(b);
    }
    PPJ_VEC_FN void of(R j, R& r2, R& r3) const {
        const std::uint64_t high = sobol23_of(*tables, V::first(j) & ~(V::W - 1u));
        r2 = V::xor_(V::set1(static_cast<std::uint32_t>(high)), V::permute(low2, j));
        r3 = V::xor_(V::set1(static_cast<std::uint32_t>(high >> 32)), V::permute(low3, j));
    }
};

void sobol_odd_rows_entry(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first,
                          std::uint64_t n, std::uint32_t* out, std::size_t stride) {
    // Rows up to the first aligned index one at a time.
    std::uint64_t r = std::min<std::uint64_t>(n, (V::W - first % V::W) % V::W);
    sobol_odd_rows_scalar(key, shuffle_key, shuffled, first, r, out, stride);
    if (r + V::W <= n) {
        const Sobol23Lanes dims;
        const HashKey kz(key.x);
        const HashKey kw(key.y);
        const HashKey shuffle(shuffle_key);
        const R lanes = row_lane_offsets();
        alignas(64) std::uint32_t rows[2 * V::W];
        for (; r + V::W <= n; r += V::W) {
            R index = V::add(V::set1(static_cast<std::uint32_t>(first + r)), lanes);
            if (shuffled) {
                index = owen_scramble(index, shuffle);
            }
            R r2;
            R r3;
            dims.of(index, r2, r3);
            const R x = V::reverse(owen_hash(r2, kz));
            const R y = V::reverse(owen_hash(r3, kw));
            V::store(rows, V::unpacklo(x, y));
            V::store(rows + V::W, V::unpackhi(x, y));
            for (unsigned l = 0; l < V::W; ++l) {
                std::memcpy(out + (r + l) * stride, rows + 2 * l, 8);
            }
        }
    }
    sobol_odd_rows_scalar(key, shuffle_key, shuffled, first + r, n - r, out + r * stride, stride);
}
