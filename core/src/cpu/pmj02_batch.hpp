// pmj02_batch.hpp - the batch kernels of backend "cpu": many seeds of few samples each, with the
// seeds' rows laid end to end so that a vector never waits for a seed boundary.
//
// Included after pmj02_vector.hpp by each per-instruction-set pmj02 file; like that file it
// has no #include and no include guard. Besides pmj02_vector.hpp's operations V provides sub,
// mulhilo (32 x 32 -> 64 of each lane), permute (lane i takes lane index[i] of a table), first
// (lane 0), min (unsigned) and wrap (index -= count, seed += 1 in the lanes where index >= count).
//
// A lane's row is (seed, index in the seed); the pair is kept from block to block by adding W
// rows and one conditional wrap, which holds for any count (W = a * count + b, index + b < 2 *
// count). W rows span at most W seeds, so the keys of the lanes' seeds are one load from the
// per-seed arrays (made by the Philox kernel below, W seeds at a time) and a permute, not a
// gather (which is far slower on processors with the gather-data-sampling mitigation).

// pj1_philox4x32_10() at counter (c0, 0, 0, c3), one key per lane: words 0, 1 and 2.
PPJ_VEC_FN void philox(R lo, R hi, std::uint32_t c0, std::uint32_t c3, R& w0, R& w1, R& w2) {
    const R m0 = V::set1(0xD2511F53u);
    const R m1 = V::set1(0xCD9E8D57u);
    R x = V::set1(c0);
    R y = V::set1(0u);
    R z = V::set1(0u);
    R w = V::set1(c3);
    for (unsigned round = 0; round < 10; ++round) {
        if (round > 0) {
            lo = V::add(lo, V::set1(0x9E3779B9u));
            hi = V::add(hi, V::set1(0xBB67AE85u));
        }
        R hi0;
        R lo0;
        R hi1;
        R lo1;
        V::mulhilo(x, m0, hi0, lo0);
        V::mulhilo(z, m1, hi1, lo1);
        x = V::xor_(V::xor_(hi1, y), lo);
        y = lo1;
        z = V::xor_(V::xor_(hi0, w), hi);
        w = lo0;
    }
    w0 = x;
    w1 = y;
    w2 = z;
}

void philox_entry(const std::uint32_t* key_lo, const std::uint32_t* key_hi, std::size_t n, std::uint32_t c0,
                  std::uint32_t c3, std::uint32_t* w0, std::uint32_t* w1, std::uint32_t* w2) {
    std::size_t i = 0;
    for (; i + V::W <= n; i += V::W) {
        R a;
        R b;
        R c;
        philox(V::load(key_lo + i), V::load(key_hi + i), c0, c3, a, b, c);
        V::store(w0 + i, a);
        V::store(w1 + i, b);
        if (w2 != nullptr) {
            V::store(w2 + i, c);
        }
    }
    philox_scalar(key_lo + i, key_hi + i, n - i, c0, c3, w0 + i, w1 + i, w2 == nullptr ? nullptr : w2 + i);
}

// Each lane's row as (seed, index in the seed), W rows further on each next().
struct SeedRows {
    R seed;
    R index;
    R step_seed;
    R step_index;
    R count;
    SeedRows(std::uint64_t first_row, std::uint64_t n, R lanes)
        : step_seed(V::set1(static_cast<std::uint32_t>(V::W / n))),
          step_index(V::set1(static_cast<std::uint32_t>(V::W % n))),
          count(V::set1(static_cast<std::uint32_t>(n))) {
        alignas(64) std::uint32_t offsets[V::W];
        alignas(64) std::uint32_t seeds[V::W];
        alignas(64) std::uint32_t indices[V::W];
        V::store(offsets, lanes);
        for (unsigned lane = 0; lane < V::W; ++lane) {
            const std::uint64_t row = first_row + offsets[lane];
            seeds[lane] = static_cast<std::uint32_t>(row / n);
            indices[lane] = static_cast<std::uint32_t>(row % n);
        }
        seed = V::load(seeds);
        index = V::load(indices);
    }
    PPJ_VEC_FN void next() {
        index = V::add(index, step_index);
        seed = V::add(seed, step_seed);
        V::wrap(index, seed, count);
    }
};

// The lanes' seeds as the first lane's (the smallest) and each lane's offset from it (< W).
struct LaneSeeds {
    std::uint32_t first;
    R offset;
    PPJ_VEC_FN explicit LaneSeeds(R seed) : first(V::first(seed)), offset(V::sub(seed, V::set1(first))) {}
};

// ppj_owen_hash() keys of a lane each: keys[seed of the lane] (keys readable W words past first).
PPJ_VEC_FN HashKey lane_key(const std::uint32_t* keys, const LaneSeeds& s) {
    const R key = V::permute(V::load(keys + s.first), s.offset);
    return HashKey(key, V::or_(V::template srli<16>(key), V::set1(1u)));
}

// ---- plain pmj02-1: row s * count + r of `out` is sample offset + r of seed s -----------------

template <DType D, bool Stream>
void seeds_vec(const std::uint32_t* kx, const std::uint32_t* ky, std::uint64_t seeds, std::uint64_t offset,
               std::uint64_t count, void* out) {
    constexpr std::uint64_t row_bytes = 2 * (D == DType::float64 ? 8 : 4);
    constexpr std::uint64_t vector_bytes = V::W * 4;
    const std::uint64_t end = seeds * count;
    const auto scalar_row = [&](std::uint64_t row) {
        const std::uint64_t s = row / count;
        const glm::uint index = static_cast<glm::uint>(offset + row % count);
        tail::pmj02_row(D, glm::uvec2(kx[s], ky[s]), index, row, out);
    };
    const auto at = [out](std::uint64_t row) { return reinterpret_cast<std::uintptr_t>(out) + row * row_bytes; };
    std::uint64_t r = 0;
    for (; r < end && at(r) % vector_bytes != 0 && r < V::W; ++r) {
        scalar_row(r);
    }
    const bool aligned = at(r) % vector_bytes == 0;
    const R first = V::set1(static_cast<std::uint32_t>(offset));
    SeedRows rows(r, count, row_lane_offsets());
    const auto block = [&](std::uint64_t row, auto stream) {
        const R index = V::add(first, rows.index);
        const LaneSeeds seed(rows.seed);
        const R x = V::reverse(owen_hash(index, lane_key(kx, seed)));
        const R y = V::reverse(owen_hash(sobol1_reversed(index), lane_key(ky, seed)));
        V::template put<D, decltype(stream)::value>(out, 2 * row, V::unpacklo(x, y));
        V::template put<D, decltype(stream)::value>(out, 2 * row + V::W, V::unpackhi(x, y));
        rows.next();
    };
    r = vector_rows<Stream>(r, end, aligned, block);
    for (; r < end; ++r) {
        scalar_row(r);
    }
}

void seeds_entry(const std::uint32_t* kx, const std::uint32_t* ky, std::uint64_t seeds, std::uint64_t offset,
                 std::uint64_t count, DType dtype, bool stream, void* out) {
    switch (dtype) {
        case DType::uint32:
            return stream ? seeds_vec<DType::uint32, true>(kx, ky, seeds, offset, count, out)
                          : seeds_vec<DType::uint32, false>(kx, ky, seeds, offset, count, out);
        case DType::float32:
            return stream ? seeds_vec<DType::float32, true>(kx, ky, seeds, offset, count, out)
                          : seeds_vec<DType::float32, false>(kx, ky, seeds, offset, count, out);
        case DType::float64:
            return stream ? seeds_vec<DType::float64, true>(kx, ky, seeds, offset, count, out)
                          : seeds_vec<DType::float64, false>(kx, ky, seeds, offset, count, out);
    }
}

// ---- uint32 coordinates into the output dtype ---------------------------------------------

template <DType D, bool Stream>
void convert_vec(const std::uint32_t* raw, std::size_t values, void* out) {
    constexpr std::size_t value_bytes = D == DType::float64 ? 8 : 4;
    std::size_t i = 0;
    // Scalar values until the streamed stores are aligned.
    for (; Stream && i < values && (reinterpret_cast<std::uintptr_t>(out) + i * value_bytes) % (V::W * 4) != 0; ++i) {
        scalar::store_word<D>(out, i, raw[i]);
    }
    for (; i + V::W <= values; i += V::W) {
        V::template put<D, Stream>(out, i, V::load(raw + i));
    }
    if (Stream) {
        _mm_sfence();  // as in window_vec
    }
    for (; i < values; ++i) {
        scalar::store_word<D>(out, i, raw[i]);
    }
}

void convert_entry(const std::uint32_t* raw, std::size_t values, DType dtype, bool stream, void* out) {
    switch (dtype) {
        case DType::uint32:
            return stream ? convert_vec<DType::uint32, true>(raw, values, out)
                          : convert_vec<DType::uint32, false>(raw, values, out);
        case DType::float32:
            return stream ? convert_vec<DType::float32, true>(raw, values, out)
                          : convert_vec<DType::float32, false>(raw, values, out);
        case DType::float64:
            return stream ? convert_vec<DType::float64, true>(raw, values, out)
                          : convert_vec<DType::float64, false>(raw, values, out);
    }
}

// ---- padded pmj02-1: rows of `pairs` pairs, staged as uint32 then converted ----------------

void padded_seeds_entry(const std::uint32_t* kx, const std::uint32_t* ky, const std::uint32_t* shuffle,
                        std::size_t stride, std::uint64_t seeds, std::uint32_t pairs, std::uint64_t offset,
                        std::uint64_t count, DType dtype, bool stream, void* out) {
    // 32 KiB of staging, which stays in the first-level cache; whole vectors of rows.
    constexpr std::uint64_t kStageWords = 8192;
    alignas(64) std::uint32_t stage[kStageWords];
    const std::uint64_t words = 2 * std::uint64_t{pairs};
    const std::uint64_t block_rows = std::max<std::uint64_t>(V::W, kStageWords / words / V::W * V::W);
    const std::uint64_t end = seeds * count;
    const std::size_t row_bytes = static_cast<std::size_t>(words) * dtype_size(dtype);
    const R first = V::set1(static_cast<std::uint32_t>(offset));
    const R last_seed = V::set1(static_cast<std::uint32_t>(seeds - 1));
    SeedRows rows(0, count, row_lane_offsets());
    alignas(64) std::uint32_t xy[2 * V::W];
    for (std::uint64_t b = 0; b < end; b += block_rows) {
        const std::uint64_t n = std::min(block_rows, end - b);
        for (std::uint64_t r = 0; r < n; r += V::W) {
            const R index = V::add(first, rows.index);
            // The lanes past the last row read the last seed's keys; their rows are not written out.
            const LaneSeeds seed(V::min(rows.seed, last_seed));
            for (std::uint32_t d = 0; d < pairs; ++d) {
                const std::size_t at = d * stride;
                const R i = d == 0 ? index : owen_scramble(index, lane_key(shuffle + at, seed));
                const R x = V::reverse(owen_hash(i, lane_key(kx + at, seed)));
                const R y = V::reverse(owen_hash(sobol1_reversed(i), lane_key(ky + at, seed)));
                V::store(xy, V::unpacklo(x, y));
                V::store(xy + V::W, V::unpackhi(x, y));
                std::uint32_t* row = stage + r * words + 2 * d;
                for (unsigned j = 0; j < V::W; ++j) {
                    std::memcpy(row + j * words, xy + 2 * j, 8);
                }
            }
            rows.next();
        }
        convert_entry(stage, static_cast<std::size_t>(n * words), dtype, stream,
                      static_cast<unsigned char*>(out) + b * row_bytes);
    }
}
