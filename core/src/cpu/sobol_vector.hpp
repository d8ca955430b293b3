// sobol_vector.hpp - the vector kernel of sobol-1's odd pairs (Sobol' dimensions 2 and 3 of a
// domain) in backend "cpu", written once over a lane type V.
//
// Included by pmj02_simd.cpp after pmj02_vector.hpp, in each vector region; like that file it has
// no #include and no include guard. Besides pmj02_vector.hpp's operations it uses V::permute and
// V::first (pmj02_batch.hpp's).
//
// Two kernels: the odd pair alone, into staging rows (any dimensions: pairs.cpp's padded rows),
// and dimensions = 2 (one domain) written straight into the output dtype, the four coordinates
// of 8 rows transposed by two levels of 32-bit unpacks.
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
            const glm::uvec2 r = sobol1::sobol1_dims23_reversed(l);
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

// ---- dimensions = 2: rows (x0, y0, x1, y1) straight into the output ----------------------------

// Lane offsets such that two levels of unpacklo/unpackhi of (x0, x1) and (y0, y1) give the rows
// in memory order: the output vector q (0..3) holds lane 4p + q of every 128-bit part p, as row
// q P + p (P = W / 4 rows per vector).
PPJ_VEC_FN R row4_lane_offsets() {
    alignas(64) std::uint32_t offsets[V::W];
    for (unsigned lane = 0; lane < V::W; ++lane) {
        offsets[lane] = (lane % 4) * (V::W / 4) + lane / 4;
    }
    return V::load(offsets);
}

template <DType D, bool Stream>
void sobol_window_vec(glm::uvec4 keys, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, void* out) {
    constexpr std::uint64_t row_bytes = 4 * (D == DType::float64 ? 8 : 4);
    constexpr std::uint64_t vector_bytes = V::W * 4;
    // Rows one at a time up to the first index that starts an aligned block of W.
    std::uint64_t r = std::min(end, begin + (V::W - (offset + begin) % V::W) % V::W);
    sobol_window_scalar_d<D>(keys, offset, begin, r, out);
    const bool aligned = (reinterpret_cast<std::uintptr_t>(out) + r * row_bytes) % vector_bytes == 0;
    const HashKey k0(keys.x);
    const HashKey k1(keys.y);
    const HashKey k2(keys.z);
    const HashKey k3(keys.w);
    const Sobol23Lanes dims;
    const R lanes = row4_lane_offsets();
    const auto block = [&](std::uint64_t row, auto stream) {
        constexpr bool S = decltype(stream)::value;
        const R index = V::add(V::set1(static_cast<std::uint32_t>(offset + row)), lanes);
        R r2;
        R r3;
        dims.of(index, r2, r3);
        const R x0 = V::reverse(owen_hash(index, k0));
        const R y0 = V::reverse(owen_hash(sobol1_reversed(index), k1));
        const R x1 = V::reverse(owen_hash(r2, k2));
        const R y1 = V::reverse(owen_hash(r3, k3));
        const R a = V::unpacklo(x0, x1);
        const R b = V::unpacklo(y0, y1);
        const R c = V::unpackhi(x0, x1);
        const R d = V::unpackhi(y0, y1);
        V::template put<D, S>(out, 4 * row, V::unpacklo(a, b));
        V::template put<D, S>(out, 4 * row + V::W, V::unpackhi(a, b));
        V::template put<D, S>(out, 4 * row + 2 * V::W, V::unpacklo(c, d));
        V::template put<D, S>(out, 4 * row + 3 * V::W, V::unpackhi(c, d));
    };
    r = vector_rows<Stream>(r, end, aligned, block);
    sobol_window_scalar_d<D>(keys, offset, r, end, out);
}

void sobol_window_entry(glm::uvec4 keys, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                        bool stream, void* out) {
    switch (dtype) {
        case DType::uint32:
            return stream ? sobol_window_vec<DType::uint32, true>(keys, offset, begin, end, out)
                          : sobol_window_vec<DType::uint32, false>(keys, offset, begin, end, out);
        case DType::float32:
            return stream ? sobol_window_vec<DType::float32, true>(keys, offset, begin, end, out)
                          : sobol_window_vec<DType::float32, false>(keys, offset, begin, end, out);
        case DType::float64:
            return stream ? sobol_window_vec<DType::float64, true>(keys, offset, begin, end, out)
                          : sobol_window_vec<DType::float64, false>(keys, offset, begin, end, out);
    }
}
