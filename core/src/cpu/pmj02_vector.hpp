// pmj02_vector.hpp - the vector kernels of pmj02-1 and of padded pairs in backend "cpu", written
// once over a lane type V.
//
// Included by each per-instruction-set translation unit of pmj02-1 (pmj02_avx2.cpp, ...), inside
// its anonymous namespace, after V is defined there; like cpu_vector.hpp it has no
// #include and no include guard. V provides, over W lanes of uint32 (R): set1, load, add, xor_,
// and_, or_, xor_and (a ^ (b & m)), mullo, srli<n>, reverse (bit reversal of each lane),
// unpacklo/unpackhi (per 128-bit part), and put<D, Stream>(out, word, u) storing W coordinates
// as dtype D.
//
// The arithmetic is that of owen.glsl and pmj02.glsl (the same constants, the same steps), lane
// by lane; the tests hold every instruction set to the shared definition bit for bit.

// ppj_owen_hash() on W lanes (reversed domain), with the key's multiplier precomputed.
struct HashKey {
    R add;
    R mul;
    explicit HashKey(std::uint32_t key) : add(V::set1(key)), mul(V::set1((key >> 16) | 1u)) {}
    HashKey(R key, R multiplier) : add(key), mul(multiplier) {}
};

PPJ_VEC_FN R owen_hash(R v, const HashKey& k) {
    v = V::xor_(v, V::mullo(v, V::set1(0x3d20adeau)));
    v = V::add(v, k.add);
    v = V::mullo(v, k.mul);
    v = V::xor_(v, V::mullo(v, V::set1(0x05526c56u)));
    v = V::xor_(v, V::mullo(v, V::set1(0x53a22864u)));
    return v;
}

// pmj02_sobol1_reversed() on W lanes: the superset-sum ladder.
PPJ_VEC_FN R sobol1_reversed(R v) {
    v = V::xor_and(v, V::template srli<1>(v), V::set1(0x55555555u));
    v = V::xor_and(v, V::template srli<2>(v), V::set1(0x33333333u));
    v = V::xor_and(v, V::template srli<4>(v), V::set1(0x0F0F0F0Fu));
    v = V::xor_and(v, V::template srli<8>(v), V::set1(0x00FF00FFu));
    v = V::xor_and(v, V::template srli<16>(v), V::set1(0x0000FFFFu));
    return v;
}

struct SampleKeys {
    HashKey x;
    HashKey y;
    explicit SampleKeys(glm::uvec2 key) : x(key.x), y(key.y) {}
};

// pmj02_sample() on W lanes of indices.
PPJ_VEC_FN void sample(const SampleKeys& k, R index, R& x, R& y) {
    x = V::reverse(owen_hash(index, k.x));
    y = V::reverse(owen_hash(sobol1_reversed(index), k.y));
}

// ppj_owen_scramble() on W lanes (natural domain).
PPJ_VEC_FN R owen_scramble(R u, const HashKey& k) {
    return V::reverse(owen_hash(V::reverse(u), k));
}

// Lane offsets such that unpacklo/unpackhi of (x, y) give the rows in memory order: in 128-bit
// part a, lanes 2a, 2a + 1, W/2 + 2a, W/2 + 2a + 1.
PPJ_VEC_FN R row_lane_offsets() {
    alignas(64) std::uint32_t offsets[V::W];
    for (unsigned lane = 0; lane < V::W; ++lane) {
        const unsigned a = lane / 4;
        const unsigned b = lane % 4;
        offsets[lane] = b < 2 ? 2 * a + b : V::W / 2 + 2 * a + (b - 2);
    }
    return V::load(offsets);
}

PPJ_VEC_FN R natural_lane_offsets() {
    alignas(64) std::uint32_t offsets[V::W];
    for (unsigned lane = 0; lane < V::W; ++lane) {
        offsets[lane] = lane;
    }
    return V::load(offsets);
}

// ---- plain pmj02-1: rows r in [begin, end) of `out` are samples offset + r ------------------

// block(row, stream) for each whole vector of rows from r below end, with non-temporal stores
// (std::true_type) when Stream is asked and the stores are aligned; returns the first row left.
template <bool Stream, typename Block>
PPJ_VEC_FN std::uint64_t vector_rows(std::uint64_t r, std::uint64_t end, bool aligned, const Block& block) {
    if (Stream && aligned) {
        for (; r + V::W <= end; r += V::W) {
            block(r, std::true_type{});
        }
        _mm_sfence();  // non-temporal stores are weakly ordered: visible before the call returns
    } else {
        for (; r + V::W <= end; r += V::W) {
            block(r, std::false_type{});
        }
    }
    return r;
}

template <DType D, bool Stream>
void window_vec(glm::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, void* out) {
    constexpr std::uint64_t row_bytes = 2 * (D == DType::float64 ? 8 : 4);
    constexpr std::uint64_t vector_bytes = V::W * 4;
    std::uint64_t r = begin;
    // Scalar rows until the vector stores are aligned (streamed stores must be; plain ones gain).
    const auto at = [out](std::uint64_t row) { return reinterpret_cast<std::uintptr_t>(out) + row * row_bytes; };
    for (; r < end && at(r) % vector_bytes != 0 && r < begin + V::W; ++r) {
        tail::pmj02_row(D, key, offset + r, r, out);
    }
    const bool aligned = at(r) % vector_bytes == 0;
    const SampleKeys k(key);
    const R lanes = row_lane_offsets();
    const auto block = [&](std::uint64_t row, auto stream) {
        R x;
        R y;
        sample(k, V::add(V::set1(static_cast<std::uint32_t>(offset + row)), lanes), x, y);
        V::template put<D, decltype(stream)::value>(out, 2 * row, V::unpacklo(x, y));
        V::template put<D, decltype(stream)::value>(out, 2 * row + V::W, V::unpackhi(x, y));
    };
    r = vector_rows<Stream>(r, end, aligned, block);
    for (; r < end; ++r) {
        tail::pmj02_row(D, key, offset + r, r, out);
    }
}

void window_entry(glm::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                  bool stream, void* out) {
    switch (dtype) {
        case DType::uint32:
            return stream ? window_vec<DType::uint32, true>(key, offset, begin, end, out)
                          : window_vec<DType::uint32, false>(key, offset, begin, end, out);
        case DType::float32:
            return stream ? window_vec<DType::float32, true>(key, offset, begin, end, out)
                          : window_vec<DType::float32, false>(key, offset, begin, end, out);
        case DType::float64:
            return stream ? window_vec<DType::float64, true>(key, offset, begin, end, out)
                          : window_vec<DType::float64, false>(key, offset, begin, end, out);
    }
}

// ---- one padded pair of pmj02-1: uint32 (x, y) at out[r * stride] for samples first + r -------

void pair_rows_entry(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first, std::uint64_t n,
                     std::uint32_t* out, std::size_t stride) {
    const glm::uvec4 pair(0u, 0u, shuffle_key, shuffled ? 1u : 0u);
    std::uint64_t r = 0;
    if (n >= V::W) {
        const SampleKeys k(key);
        const HashKey shuffle(shuffle_key);
        const R lanes = row_lane_offsets();
        alignas(64) std::uint32_t rows[2 * V::W];
        for (; r + V::W <= n; r += V::W) {
            R index = V::add(V::set1(static_cast<std::uint32_t>(first + r)), lanes);
            if (shuffled) {
                index = owen_scramble(index, shuffle);
            }
            R x;
            R y;
            sample(k, index, x, y);
            V::store(rows, V::unpacklo(x, y));
            V::store(rows + V::W, V::unpackhi(x, y));
            for (unsigned j = 0; j < V::W; ++j) {
                std::memcpy(out + (r + j) * stride, rows + 2 * j, 8);
            }
        }
    }
    for (; r < n; ++r) {
        const glm::uvec2 p = tail::pmj02_pair(key, pair, first + r);
        out[r * stride] = p.x;
        out[r * stride + 1] = p.y;
    }
}

// ---- the index shuffle alone (the pj-1 pairs gather their samples by it) --------------------

void scrambled_entry(std::uint32_t key, std::uint64_t first, std::uint64_t n, std::uint32_t* index) {
    std::uint64_t r = 0;
    if (n >= V::W) {
        const HashKey k(key);
        const R lanes = natural_lane_offsets();
        for (; r + V::W <= n; r += V::W) {
            V::store(index + r, owen_scramble(V::add(V::set1(static_cast<std::uint32_t>(first + r)), lanes), k));
        }
    }
    for (; r < n; ++r) {
        index[r] = tail::owen_scramble(first + r, key);
    }
}

// ---- one padded pair of pmj02-1 at given indices (frames): (x, y) at out[r * stride] ----------

void pair_at_entry(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, const std::uint32_t* index,
                   std::uint64_t n, std::uint32_t* out, std::size_t stride) {
    const glm::uvec4 pair(0u, 0u, shuffle_key, shuffled ? 1u : 0u);
    std::uint64_t r = 0;
    if (n >= V::W) {
        const SampleKeys k(key);
        const HashKey shuffle(shuffle_key);
        alignas(64) std::uint32_t xs[V::W];
        alignas(64) std::uint32_t ys[V::W];
        for (; r + V::W <= n; r += V::W) {
            R at = V::load(index + r);
            if (shuffled) {
                at = owen_scramble(at, shuffle);
            }
            R x;
            R y;
            sample(k, at, x, y);
            V::store(xs, x);
            V::store(ys, y);
            for (unsigned j = 0; j < V::W; ++j) {
                out[(r + j) * stride] = xs[j];
                out[(r + j) * stride + 1] = ys[j];
            }
        }
    }
    for (; r < n; ++r) {
        const glm::uvec2 p = tail::pmj02_pair(key, pair, index[r]);
        out[r * stride] = p.x;
        out[r * stride + 1] = p.y;
    }
}
