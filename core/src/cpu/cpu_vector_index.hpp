// cpu_vector_index.hpp - the index kernel of backend "cpu": any window of indices, each sample
// walked from sample 0 through the nonzero base-4 digits of its index (pj1_sample).
//
// Included by pj1_avx2.cpp and pj1_avx512.cpp right after cpu_vector.hpp, in the same namespace
// (it uses Keys and philox from there); like it, no #include and no include guard.

// ---- index kernel -------------------------------------------------------------------------
//
// W consecutive indices, one per lane. Groups start at multiples of W, so above level 1 every
// lane has the same digit and the work per level is uniform: the level is skipped where the
// digit is 0 and the sibling's block (the coin of a `3`) is made only where some lane needs it.
// The lanes are ordered so that interleaving x and y within each 128-bit part gives the rows in
// memory order.

PPJ_VEC_FN R window_lane_indices() {
    alignas(64) std::uint32_t offsets[V::W];
    for (unsigned lane = 0; lane < V::W; ++lane) {
        const unsigned a = lane / 4;
        const unsigned b = lane % 4;
        offsets[lane] = b < 2 ? 2 * a + b : V::W / 2 + 2 * a + (b - 2);
    }
    return V::load(offsets);
}

// The base-4 digit `level` of G vectors of indices: which child each lane steps to (0: none),
// where a step is taken and where it is a `3` (whose coin is its sibling's); and whether any
// lane has digits left, takes a step, needs a sibling's block.
template <int G>
struct LevelDigits {
    R which[G];
    M step[G];
    M is3[G];
    bool more = false;
    bool any_step = false;
    bool sibling = false;
    PPJ_VEC_FN LevelDigits(const R* index, unsigned level) {
        const R three = V::set1(3u);
        for (int g = 0; g < G; ++g) {
            const R digits = V::srl(index[g], 2 * level);
            more = more || !V::all_zero(digits);
            which[g] = V::and_(digits, three);
            step[g] = V::nonzero(which[g]);
            any_step = any_step || V::any(step[g]);
            is3[g] = V::mand(V::eq(which[g], three), step[g]);
            sibling = sibling || V::any(is3[g]);
        }
    }
};

// Vector g's step at `level`: the lanes that take one go to their child, from its random words
// (rx, ry) and the x word its coin comes from (its own, or its sibling's for a `3`).
template <int G>
PPJ_VEC_FN void child_step(const LevelDigits<G>& d, int g, unsigned level, R rx, R ry, R coin_word, R& x, R& y) {
    const unsigned bit = 31 - level;
    const R keep = V::set1(~0u << bit);
    const R sub = V::set1(1u << bit);
    const R zero = V::set1(0u);
    const M coin = V::nonzero(V::and_(coin_word, V::set1(1u)));
    const M is1 = V::eq(d.which[g], V::set1(1u));
    const M is2 = V::eq(d.which[g], V::set1(2u));
    const M is3 = d.is3[g];
    // Which halves flip: kind 1 both; kind 2 x when coin = 0, y when coin = 1; kind 3 the other
    // way round.
    const M flip_x = V::mor(is1, V::mor(V::mand(is2, V::mnot(coin)), V::mand(is3, coin)));
    const M flip_y = V::mor(is1, V::mor(V::mand(is2, coin), V::mand(is3, V::mnot(coin))));
    const R nx = V::or_(V::xor_(V::and_(x, keep), V::select(flip_x, sub, zero)), V::srl(rx, level + 1));
    const R ny = V::or_(V::xor_(V::and_(y, keep), V::select(flip_y, sub, zero)), V::srl(ry, level + 1));
    x = V::select(d.step[g], nx, x);
    y = V::select(d.step[g], ny, y);
}

// G independent vectors of indices at once (their Philox blocks interleave), any key per lane:
// the seeds-in-lanes kernel (cpu_vector_few.hpp) calls it with a different key in every lane.
template <int G>
PPJ_VEC_FN void window_samples(const Keys& k, R first_x, R first_y, const R* index, R* x, R* y) {
    R prefix[G];
    for (int g = 0; g < G; ++g) {
        x[g] = first_x;
        y[g] = first_y;
        prefix[g] = V::set1(0u);
    }
    const R one = V::set1(1u);
    for (unsigned level = 0; level < 16; ++level) {
        const LevelDigits<G> d(index, level);
        if (!d.more) {
            break;
        }
        if (!d.any_step) {
            continue;
        }
        const bool sibling = d.sibling;
        const R n = V::set1(1u << (2 * level));
        // Blocks 0..G-1: the samples' own random words; G..2G-1: the siblings' (the coin of a `3`
        // is the x word of its sibling 2N + s = prefix - N).
        R ctr[2 * G];
        R w[2 * G][4];
        for (int g = 0; g < G; ++g) {
            prefix[g] = V::add(prefix[g], V::sll(d.which[g], 2 * level));
            ctr[g] = V::srl(prefix[g], 1);
            ctr[G + g] = V::srl(V::sub(prefix[g], n), 1);
        }
        if (sibling) {
            philox<2 * G>(k, ctr, w);
        } else {
            philox<G>(k, ctr, w);
        }
        for (int g = 0; g < G; ++g) {
            const M odd = V::nonzero(V::and_(prefix[g], one));
            const R rx = V::select(odd, w[g][2], w[g][0]);
            const R ry = V::select(odd, w[g][3], w[g][1]);
            R coin_word = rx;
            if (sibling) {
                const M sibling_odd = V::nonzero(V::and_(V::sub(prefix[g], n), one));
                coin_word = V::select(d.is3[g], V::select(sibling_odd, w[G + g][2], w[G + g][0]), rx);
            }
            child_step(d, g, level, rx, ry, coin_word, x[g], y[g]);
        }
    }
}

// ---- index kernel, one key: each Philox block once ----------------------------------------
//
// Lanes 4a, 4a + 1 hold an even index and the next odd one (so do 4a + 2, 4a + 3): their
// prefixes differ in bit 0 only at every level, and so do their siblings' (prefix - N, N even
// above level 0), so both lanes take the same block, the even index words 0 and 1, the odd one
// 2 and 3. The blocks of two vectors of indices therefore fill one vector: in each 128-bit part
// a, the blocks of lanes 4a and 4a + 2 of the first vector, then of the second; unpacklo (hi) of
// its words 0 and 2 (1 and 3) is then the x (y) words of the first (second) vector, lane by
// lane. A single vector pairs its own blocks with its siblings' the same way.
//
// Levels 0 and 1 are not walked: after them a lane holds sample (index mod 16), one of 16 per
// key, made once per call.

// The index (minus the group's first) whose block lane 4a + e of a block vector makes: e = 0, 1
// from the first vector of indices, e = 2, 3 from the second (Second = W) or again the first
// (Second = 0, the single vector: there e = 2, 3 make the siblings' blocks).
template <unsigned Second>
PPJ_VEC_FN R window_block_lanes() {
    alignas(64) std::uint32_t offsets[V::W];
    for (unsigned lane = 0; lane < V::W; ++lane) {
        const unsigned a = lane / 4;
        const unsigned e = lane % 4;
        offsets[lane] = (e < 2 ? 0 : Second) + (e % 2 == 0 ? 2 * a : V::W / 2 + 2 * a);
    }
    return V::load(offsets);
}

struct WindowConstants {
    R start_x[16 / V::W];  // samples 0..15: vector t holds sample tW + window_lane_indices()
    R start_y[16 / V::W];
    R lanes;       // window_lane_indices
    R pair_lanes;  // window_block_lanes<W>
    R one_lanes;   // window_block_lanes<0>
    R upper;       // all ones in elements 2, 3 of every 128-bit part
    explicit WindowConstants(const Keys& k, pj1::uvec2 key)
        : lanes(window_lane_indices()), pair_lanes(window_block_lanes<V::W>()), one_lanes(window_block_lanes<0>()) {
        constexpr int T = 16 / V::W;
        R index[T];
        for (int t = 0; t < T; ++t) {
            index[t] = V::add(V::set1(t * V::W), lanes);
        }
        const pj1::uvec2 first = tail::pj1_first(key);
        window_samples<T>(k, V::set1(first.x), V::set1(first.y), index, start_x, start_y);
        alignas(64) std::uint32_t upper_words[V::W];
        for (unsigned lane = 0; lane < V::W; ++lane) {
            upper_words[lane] = lane % 4 < 2 ? 0u : ~0u;
        }
        upper = V::load(upper_words);
    }
};

// The G vectors of indices from `base` (a multiple of W), levels 2..15; G = 1, 2 or 4.
template <int G>
PPJ_VEC_FN void window_shared(const Keys& k, const WindowConstants& c, std::uint32_t base, R* x, R* y) {
    constexpr int B = G == 1 ? 1 : G / 2;  // vectors of blocks
    R index[G];
    for (int g = 0; g < G; ++g) {
        const std::uint32_t first = base + g * V::W;
        index[g] = V::add(V::set1(first), c.lanes);
        x[g] = c.start_x[(first / V::W) % (16 / V::W)];
        y[g] = c.start_y[(first / V::W) % (16 / V::W)];
    }
    R block_index[B];
    for (int h = 0; h < B; ++h) {
        block_index[h] = V::add(V::set1(base + 2 * h * V::W), G == 1 ? c.one_lanes : c.pair_lanes);
    }
    for (unsigned level = 2; level < 16; ++level) {
        const LevelDigits<G> d(index, level);
        if (!d.more) {
            break;
        }
        if (!d.any_step) {
            continue;
        }
        const bool sibling = d.sibling;
        // The counter of a block is prefix >> 1, prefix = index mod 4^(level + 1); a sibling's is
        // (prefix - N) >> 1 = (prefix >> 1) - N / 2.
        const R half_n = V::set1(1u << (2 * level - 1));
        R ctr[2 * B];
        R w[2 * B][4];
        for (int h = 0; h < B; ++h) {
            ctr[h] = V::srl(V::sll(block_index[h], 30 - 2 * level), 31 - 2 * level);
            ctr[B + h] = V::sub(ctr[h], half_n);
        }
        if constexpr (G == 1) {
            ctr[0] = V::sub(ctr[0], V::and_(half_n, c.upper));
            philox<1>(k, ctr, w);
        } else if (sibling) {
            philox<2 * B>(k, ctr, w);
        } else {
            philox<B>(k, ctr, w);
        }
        for (int g = 0; g < G; ++g) {
            const int h = g / 2;
            const bool lo = g % 2 == 0;
            const R rx = lo ? V::unpacklo(w[h][0], w[h][2]) : V::unpackhi(w[h][0], w[h][2]);
            const R ry = lo ? V::unpacklo(w[h][1], w[h][3]) : V::unpackhi(w[h][1], w[h][3]);
            R coin_word = rx;
            if (sibling) {
                const R* s = G == 1 ? w[0] : w[B + h];
                const R sibling_x = G == 1 || !lo ? V::unpackhi(s[0], s[2]) : V::unpacklo(s[0], s[2]);
                coin_word = V::select(d.is3[g], sibling_x, rx);
            }
            child_step(d, g, level, rx, ry, coin_word, x[g], y[g]);
        }
    }
}

template <DType D, int G>
PPJ_VEC_FN void window_group(const Keys& k, const WindowConstants& c, std::uint64_t offset, std::uint64_t i,
                             void* out) {
    R x[G];
    R y[G];
    window_shared<G>(k, c, static_cast<std::uint32_t>(offset + i), x, y);
    for (int g = 0; g < G; ++g) {
        Io<D>::store(out, 2 * (i + g * V::W), V::unpacklo(x[g], y[g]));
        Io<D>::store(out, 2 * (i + g * V::W) + V::W, V::unpackhi(x[g], y[g]));
    }
}

template <DType D>
void window_vec(pj1::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, void* out) {
    std::uint64_t i = begin;
    const std::uint64_t head = std::min(end, begin + (V::W - (offset + begin) % V::W) % V::W);
    for (; i < head; ++i) {
        tail::pj1_row(D, key, offset + i, i, out);
    }
    if (i + V::W <= end) {
        const Keys k(key);
        const WindowConstants c(k, key);
        for (; i + 4 * V::W <= end; i += 4 * V::W) {
            window_group<D, 4>(k, c, offset, i, out);
        }
        if (i + 2 * V::W <= end) {
            window_group<D, 2>(k, c, offset, i, out);
            i += 2 * V::W;
        }
        if (i + V::W <= end) {
            window_group<D, 1>(k, c, offset, i, out);
            i += V::W;
        }
    }
    for (; i < end; ++i) {
        tail::pj1_row(D, key, offset + i, i, out);
    }
}

void window_entry(pj1::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                  void* out) {
    switch (dtype) {
        case DType::uint32:
            return window_vec<DType::uint32>(key, offset, begin, end, out);
        case DType::float32:
            return window_vec<DType::float32>(key, offset, begin, end, out);
        case DType::float64:
            return window_vec<DType::float64>(key, offset, begin, end, out);
    }
}
