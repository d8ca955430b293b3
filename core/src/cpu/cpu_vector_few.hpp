// cpu_vector_few.hpp - the vector kernels of backend "cpu" for requests of few samples: many
// seeds in the vector lanes, and the first samples of a prefix.
//
// Included by cpu_simd.cpp right after cpu_vector.hpp and cpu_vector_index.hpp, in the same region
// and namespace (it uses Keys, philox and window_samples from there); like them, no #include and
// no include guard.

// ---- many seeds, few samples --------------------------------------------------------------
//
// W seeds at once, one per lane (each lane its own key), for requests of at most
// kSeedLanesMaxCount samples: the level loop of the published listing runs on vectors whose
// lanes are the seeds, so even the first levels are vectorised. The rows are turned into
// memory order by W x W transposes (lane j of word q is word q of seed j) and written a vector
// at a time.

constexpr std::uint64_t kSeedLanesMaxCount = 64;

// Samples offset .. offset + count - 1 of every lane's seed, each from its ancestors (a window).
inline void seed_lanes_window(const Keys& k, std::uint64_t count, std::uint64_t offset, R* x, R* y) {
    R first[1][4];
    const R zero_counter[1] = {V::set1(0u)};
    philox<1>(k, zero_counter, first);
    std::uint64_t i = 0;
    for (; i + 2 <= count; i += 2) {
        const R index[2] = {V::set1(static_cast<std::uint32_t>(offset + i)),
                            V::set1(static_cast<std::uint32_t>(offset + i + 1))};
        window_samples<2>(k, first[0][0], first[0][1], index, x + i, y + i);
    }
    if (i < count) {
        const R index[1] = {V::set1(static_cast<std::uint32_t>(offset + i))};
        window_samples<1>(k, first[0][0], first[0][1], index, x + i, y + i);
    }
}

// The random words of samples 0 .. count - 1, four blocks at a time (sample 0 is block 0's first
// two words).
inline void seed_lanes_words(const Keys& k, std::uint64_t count, R* rx, R* ry) {
    const std::uint64_t blocks = (count + 1) / 2;
    for (std::uint64_t b = 0; b < blocks; b += 4) {
        R ctr[4];
        R w[4][4] = {};  // the blocks past the request stay unread
        for (int j = 0; j < 4; ++j) {
            ctr[j] = V::set1(static_cast<std::uint32_t>(b + static_cast<std::uint64_t>(j)));
        }
        // Only the blocks the request needs (count 1 or 2 needs one, not four).
        switch (std::min<std::uint64_t>(4, blocks - b)) {
            case 1:
                philox<1>(k, ctr, w);
                break;
            case 2:
                philox<2>(k, ctr, w);
                break;
            case 3:
                philox<3>(k, ctr, w);
                break;
            default:
                philox<4>(k, ctr, w);
                break;
        }
        for (std::uint64_t j = 0; j < 4 && 2 * (b + j) < count; ++j) {
            rx[2 * (b + j)] = w[j][0];
            ry[2 * (b + j)] = w[j][1];
            if (2 * (b + j) + 1 < count) {
                rx[2 * (b + j) + 1] = w[j][2];
                ry[2 * (b + j) + 1] = w[j][3];
            }
        }
    }
}

// The level loop of the published listing over samples 0 .. count - 1, from their random words.
inline void seed_lanes_levels(std::uint64_t count, const R* rx, const R* ry, R* x, R* y) {
    x[0] = rx[0];
    y[0] = ry[0];
    const R one = V::set1(1u);
    unsigned level = 0;
    for (std::uint64_t n = 1; n < count; n *= 4, ++level) {
        const unsigned bit = 31 - level;
        const R keep = V::set1(~0u << bit);
        const R sub = V::set1(1u << bit);
        const R jitter = V::set1(level + 1);
        const R coin_at = V::set1(bit);
        for (std::uint64_t p = 0; p < std::min(n, count - n); ++p) {
            const R cx = V::and_(x[p], keep);
            const R cy = V::and_(y[p], keep);
            x[n + p] = V::xor_or(cx, sub, V::srlv(rx[n + p], jitter));
            y[n + p] = V::xor_or(cy, sub, V::srlv(ry[n + p], jitter));
            const std::uint64_t i2 = 2 * n + p;
            if (i2 >= count) {
                continue;
            }
            // coin = 1: kind 2 keeps the x half and flips y, kind 3 the other way round.
            const R coin = V::sllv(V::and_(rx[i2], one), coin_at);
            const R fx = V::xor_(cx, coin);
            const R fy = V::xor_(cy, coin);
            x[i2] = V::xor_or(fx, sub, V::srlv(rx[i2], jitter));
            y[i2] = V::or_(fy, V::srlv(ry[i2], jitter));
            const std::uint64_t i3 = 3 * n + p;
            if (i3 < count) {
                x[i3] = V::or_(fx, V::srlv(rx[i3], jitter));
                y[i3] = V::xor_or(fy, sub, V::srlv(ry[i3], jitter));
            }
        }
    }
}

// Word q of seed j (q = 2i + dimension) is lane j of x[i] or y[i]; its place in `out` is
// j * words + q. Whole vectors of words by transposes, the tail word by word.
template <DType D>
void seed_lanes_store(std::uint64_t count, const R* x, const R* y, void* out) {
    const std::uint64_t words = 2 * count;
    std::uint64_t q = 0;
    for (; q + V::W <= words; q += V::W) {
        R t[V::W];
        for (unsigned c = 0; c < V::W; c += 2) {
            t[c] = x[(q + c) / 2];
            t[c + 1] = y[(q + c) / 2];
        }
        V::transpose(t);
        for (unsigned j = 0; j < V::W; ++j) {
            Io<D>::store(out, j * words + q, t[j]);
        }
    }
    if (q < words) {
        alignas(64) std::uint32_t xs[kSeedLanesMaxCount][V::W];
        alignas(64) std::uint32_t ys[kSeedLanesMaxCount][V::W];
        for (std::uint64_t i = q / 2; i < count; ++i) {
            V::store(xs[i], x[i]);
            V::store(ys[i], y[i]);
        }
        for (unsigned j = 0; j < V::W; ++j) {
            for (std::uint64_t i = q / 2; i < count; ++i) {
                scalar::store_row<D>(out, j * count + i, pj1::uvec2(xs[i][j], ys[i][j]));
            }
        }
    }
}

template <DType D>
void seeds_vec(const std::uint64_t* seeds, std::uint64_t count, std::uint64_t offset, bool windowed, void* out) {
    if (count == 0 || count > kSeedLanesMaxCount) {
        return;
    }
    alignas(64) std::uint32_t key_words[2][V::W];
    for (unsigned j = 0; j < V::W; ++j) {
        key_words[0][j] = static_cast<std::uint32_t>(seeds[j]);
        key_words[1][j] = static_cast<std::uint32_t>(seeds[j] >> 32);
    }
    const Keys k(V::load(key_words[0]), V::load(key_words[1]));
    R x[kSeedLanesMaxCount];
    R y[kSeedLanesMaxCount];
    if (windowed) {
        seed_lanes_window(k, count, offset, x, y);
    } else {
        R rx[kSeedLanesMaxCount];
        R ry[kSeedLanesMaxCount];
        seed_lanes_words(k, count, rx, ry);
        seed_lanes_levels(count, rx, ry, x, y);
    }
    seed_lanes_store<D>(count, x, y, out);
}

// ---- the first samples of a prefix ----------------------------------------------------------
//
// Samples [0, count) of one seed, count <= kFirstMaxCount: the Philox blocks W at a time (block
// b in lane b % W of vector b / W), the level loop of the published listing on scalars, the rows
// out a vector at a time. A small request's first samples cost several times less this way than
// each from its ancestors (the index kernel).

constexpr std::uint64_t kFirstMaxCount = 64;

template <int S>
PPJ_VEC_FN void first_blocks(const Keys& k, std::uint32_t (*words)[kFirstMaxCount / 2]) {
    if constexpr (S * V::W <= kFirstMaxCount / 2) {
        alignas(64) std::uint32_t lane_index[V::W];
        for (unsigned lane = 0; lane < V::W; ++lane) {
            lane_index[lane] = lane;
        }
        const R lanes = V::load(lane_index);
        R ctr[S];
        R w[S][4];
        for (int j = 0; j < S; ++j) {
            ctr[j] = V::add(V::set1(static_cast<std::uint32_t>(j) * V::W), lanes);
        }
        philox<S>(k, ctr, w);
        for (int j = 0; j < S; ++j) {
            for (int q = 0; q < 4; ++q) {
                V::store(&words[q][j * V::W], w[j][q]);
            }
        }
    }
}

template <DType D>
void first_vec(pj1::uvec2 key, std::uint64_t count, void* out) {
    if (count == 0 || count > kFirstMaxCount) {
        return;
    }
    const Keys k(key);
    // words[q][b]: word q of block b; sample i takes words 2 (i & 1) and 2 (i & 1) + 1 of block i / 2.
    alignas(64) std::uint32_t words[4][kFirstMaxCount / 2];
    switch ((count + 2 * V::W - 1) / (2 * V::W)) {
        case 1:
            first_blocks<1>(k, words);
            break;
        case 2:
            first_blocks<2>(k, words);
            break;
        case 3:
            first_blocks<3>(k, words);
            break;
        default:
            first_blocks<4>(k, words);
            break;
    }
    alignas(64) std::uint32_t xy[2 * kFirstMaxCount];
    const auto random = [&](std::uint64_t i, unsigned dimension) { return words[2 * (i & 1) + dimension][i >> 1]; };
    xy[0] = random(0, 0);
    xy[1] = random(0, 1);
    unsigned level = 0;
    for (std::uint64_t n = 1; n < count; n *= 4, ++level) {
        const unsigned bit = 31 - level;
        const std::uint32_t keep = ~0u << bit;
        const std::uint32_t sub = 1u << bit;
        const unsigned jitter = level + 1;
        for (std::uint64_t p = 0; p < std::min(n, count - n); ++p) {
            const std::uint32_t cx = xy[2 * p] & keep;
            const std::uint32_t cy = xy[2 * p + 1] & keep;
            const std::uint64_t i1 = n + p;
            xy[2 * i1] = (cx ^ sub) | (random(i1, 0) >> jitter);
            xy[2 * i1 + 1] = (cy ^ sub) | (random(i1, 1) >> jitter);
            const std::uint64_t i2 = 2 * n + p;
            if (i2 >= count) {
                continue;
            }
            const std::uint32_t coin = (random(i2, 0) & 1u) << bit;
            xy[2 * i2] = (cx ^ sub ^ coin) | (random(i2, 0) >> jitter);
            xy[2 * i2 + 1] = (cy ^ coin) | (random(i2, 1) >> jitter);
            const std::uint64_t i3 = 3 * n + p;
            if (i3 < count) {
                xy[2 * i3] = (cx ^ coin) | (random(i3, 0) >> jitter);
                xy[2 * i3 + 1] = (cy ^ sub ^ coin) | (random(i3, 1) >> jitter);
            }
        }
    }
    std::uint64_t w = 0;
    for (; w + V::W <= 2 * count; w += V::W) {
        Io<D>::store(out, w, V::load(xy + w));
    }
    for (; w < 2 * count; ++w) {
        scalar::store_word<D>(out, w, xy[w]);
    }
}

void first_entry(pj1::uvec2 key, std::uint64_t count, DType dtype, void* out) {
    switch (dtype) {
        case DType::uint32:
            return first_vec<DType::uint32>(key, count, out);
        case DType::float32:
            return first_vec<DType::float32>(key, count, out);
        case DType::float64:
            return first_vec<DType::float64>(key, count, out);
    }
}

void seeds_entry(const std::uint64_t* seeds, std::uint64_t count, std::uint64_t offset, bool windowed, DType dtype,
                 void* out) {
    switch (dtype) {
        case DType::uint32:
            return seeds_vec<DType::uint32>(seeds, count, offset, windowed, out);
        case DType::float32:
            return seeds_vec<DType::float32>(seeds, count, offset, windowed, out);
        case DType::float64:
            return seeds_vec<DType::float64>(seeds, count, offset, windowed, out);
    }
}
