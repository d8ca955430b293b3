// cpu_vector.hpp - the vector kernels of backend "cpu", written once over a lane type V.
//
// Included by each per-instruction-set translation unit of pj-1 (pj1_avx2.cpp, pj1_avx512.cpp),
// inside its anonymous namespace, after V and Io<D> are defined there. It therefore has no
// #include and no include guard: everything it uses is included before the namespace.
//
// V provides, over W lanes of uint32 (R) and lane masks (M): set1, load, store, add, sub, xor_,
// and_, or_, srl, sll (runtime counts), srlv, sllv (per-lane counts), xor_or ((a ^ b) | c), xor_and (a ^ (b & c)),
// mulhilo (32 x 32 -> 64 of each lane by a constant), transpose4 (4 x 4 within each 128-bit
// part), transpose (W x W), unpacklo/unpackhi (per 128-bit part), eq, nonzero, select, mand,
// mor, mnot, any, all_zero; on 64-bit lanes: mul64 (the product of the low words), swap32 (of
// the halves), xor3_lo (a ^ b ^ c in the low halves, a in the high), unpacklo64/unpackhi64,
// xor_where_odd64 (a ^ b where bit 0 of r is set); kRows64 (which Philox layout the level kernel
// uses). Io<D> loads and stores W words of the output in dtype D, and
// load_cell/put_cell in the level kernel's coordinates (shifted right by Io<D>::kShift).

// The Philox4x32-10 keys of W lanes (one seed in every lane, or one seed per lane): the round
// keys, and round 1's product of word 0, which is the key itself (counter words 1..3 are 0).
struct Keys {
    R k0[10];
    R k1[10];
    R hi_r1;  // round 1: its word 0 is the key (counter words 1..3 are 0), so its product is too
    R lo_r1;
    // A different key in every lane: (key_x, key_y) = (seed mod 2^32, seed div 2^32). Out of line,
    // so the round keys stay in memory, read as operands: inlined into the level kernel, GCC keeps
    // them in registers and spills the Philox state instead (5% slower at 4^11).
    __attribute__((noinline)) Keys(R key_x, R key_y) {
        k0[0] = key_x;
        k1[0] = key_y;
        for (int r = 1; r < 10; ++r) {
            k0[r] = V::add(k0[r - 1], V::set1(0x9E3779B9u));
            k1[r] = V::add(k1[r - 1], V::set1(0xBB67AE85u));
        }
        V::mulhilo(key_x, V::set1(0xD2511F53u), hi_r1, lo_r1);
    }
    explicit Keys(pj1::uvec2 key) : Keys(V::set1(key.x), V::set1(key.y)) {}
};

// The Philox blocks of counters (ctr[j], 0, 0, 0), j < S, in every lane: words w[j][0..3]
// (structure of arrays). The S blocks are independent and computed round by round together, so
// the multiplies of one hide the latency of another.
template <int S>
PPJ_VEC_FN void philox(const Keys& k, const R* ctr, R (*w)[4]) {
    const R m0 = V::set1(0xD2511F53u);
    const R m1 = V::set1(0xCD9E8D57u);
    R c0[S];
    R c1[S];
    R c2[S];
    R c3[S];
#pragma GCC unroll 8
    for (int j = 0; j < S; ++j) {
        R hi0;
        R lo0;
        R hi1;
        R lo1;
        // Round 0: counter words 1..3 are 0.
        V::mulhilo(ctr[j], m0, hi0, lo0);
        c2[j] = V::xor_(hi0, k.k1[0]);
        c3[j] = lo0;
        // Round 1: word 0 is the key word, its product precomputed; word 1 is 0.
        V::mulhilo(c2[j], m1, hi1, lo1);
        c0[j] = V::xor_(hi1, k.k0[1]);
        c1[j] = lo1;
        c2[j] = V::xor3(k.hi_r1, c3[j], k.k1[1]);
        c3[j] = k.lo_r1;
    }
#pragma GCC unroll 8
    for (int r = 2; r < 10; ++r) {
#pragma GCC unroll 8
        for (int j = 0; j < S; ++j) {
            R hi0;
            R lo0;
            R hi1;
            R lo1;
            V::mulhilo(c0[j], m0, hi0, lo0);
            V::mulhilo(c2[j], m1, hi1, lo1);
            c0[j] = V::xor3(hi1, c1[j], k.k0[r]);
            c1[j] = lo1;
            c2[j] = V::xor3(hi0, c3[j], k.k1[r]);
            c3[j] = lo0;
        }
    }
#pragma GCC unroll 8
    for (int j = 0; j < S; ++j) {
        w[j][0] = c0[j];
        w[j][1] = c1[j];
        w[j][2] = c2[j];
        w[j][3] = c3[j];
    }
}

// The Philox blocks of counters (ctr[j], 0, 0, 0), j < S, one block in every 64-bit lane (the
// counter in its low word), as rows: in each 64-bit lane, w[j][0] = words 0, 1 and w[j][1] =
// words 2, 3. A 64-bit lane holds a word in its low half and the full product of its multiply:
// a and b words 0 and 2; pa and pb the products of the round before, M0 * word 0 (its low half
// is word 3) and M1 * word 2 (its low half is word 1). A high half is otherwise junk that no
// multiply reads, so a round is two multiplies, two swaps and two three-way xors.
template <int S>
PPJ_VEC_FN void philox_rows(const Keys& k, const R* ctr, R (*w)[2]) {
    const R m0 = V::set1(0xD2511F53u);
    const R m1 = V::set1(0xCD9E8D57u);
    const R b2 = V::xor_(k.hi_r1, k.k1[1]);
    R a[S];
    R b[S];
    R pa[S];
    R pb[S];
#pragma GCC unroll 8
    for (int j = 0; j < S; ++j) {
        // Round 0 (counter words 1..3 are 0), then round 1 (word 0 the key, its product precomputed).
        pa[j] = V::mul64(ctr[j], m0);
        pb[j] = V::mul64(V::xor_(V::swap32(pa[j]), k.k1[0]), m1);
        a[j] = V::xor_(V::swap32(pb[j]), k.k0[1]);
        b[j] = V::xor_(pa[j], b2);
        pa[j] = k.lo_r1;
    }
#pragma GCC unroll 8
    for (int r = 2; r < 9; ++r) {
#pragma GCC unroll 8
        for (int j = 0; j < S; ++j) {
            const R na = V::mul64(a[j], m0);
            const R nb = V::mul64(b[j], m1);
            a[j] = V::xor3(V::swap32(nb), pb[j], k.k0[r]);
            b[j] = V::xor3(V::swap32(na), pa[j], k.k1[r]);
            pa[j] = na;
            pb[j] = nb;
        }
    }
#pragma GCC unroll 8
    for (int j = 0; j < S; ++j) {
        // Round 9: the swapped product's high half is the new word 1 (3), its low half takes the xors.
        w[j][0] = V::xor3_lo(V::swap32(V::mul64(b[j], m1)), pb[j], k.k0[9]);
        w[j][1] = V::xor3_lo(V::swap32(V::mul64(a[j], m0)), pa[j], k.k1[9]);
    }
}

// ---- level kernel -------------------------------------------------------------------------
//
// A group is 2W consecutive parents [s, s + 2W) (s even). Their children of one kind are 2W
// consecutive samples, W Philox blocks (block b serves samples 2b and 2b + 1), which become
// vectors b = 0..3 of rows in memory order: vector b holds, in 128-bit part a, the four words
// (x, y of the even sample, x, y of the odd one) of block P * b + a, P = W / 4, so it is stored
// at word W * b of the group. The parents are loaded in the same layout, so every child is one
// lane-wise expression of its parent's word, its random word and its coin.
//
// V::kRows64 (AVX-512): philox_rows, two vectors of W / 2 blocks per kind; a block's row is one
// 64-bit lane of w[0] and the same lane of w[1], so the 64-bit unpacks within each 128-bit part
// make the rows: lane l of vector h takes block W / 2 * h + P * (l % 2) + l / 2 (vector
// b = 2h + l % 2). Otherwise (AVX2: its 16 registers do not hold the twice larger state of the
// 64-bit layout) philox, one vector of W blocks per kind, and a 4 x 4 transpose within each
// 128-bit part: lane 4a + b takes block P * b + a.

// The block of every lane (of every 64-bit lane, in its low word, for kRows64) of vector h.
PPJ_VEC_FN R level_lane_blocks(unsigned h) {
    alignas(64) std::uint32_t offsets[V::W];
    constexpr unsigned parts = V::W / 4;
    for (unsigned lane = 0; lane < V::W; ++lane) {
        const unsigned l = lane / 2;
        offsets[lane] = !V::kRows64     ? parts * (lane % 4) + lane / 4
                        : lane % 2 == 0 ? V::W / 2 * h + parts * (l % 2) + l / 2
                                        : 0;
    }
    return V::load(offsets);
}

struct LaneBlocks {
    R h[2];
    LaneBlocks() : h{level_lane_blocks(0), level_lane_blocks(1)} {}
};

// The W blocks of each group whose first sample is first[j] (even), as rows: r[j][0..3].
template <int S>
PPJ_VEC_FN void level_randoms(const Keys& k, const LaneBlocks& lanes, const std::uint64_t* first, R (*r)[4]) {
    if constexpr (V::kRows64) {
        R ctr[2 * S];
        R w[2 * S][2];
#pragma GCC unroll 8
        for (int j = 0; j < S; ++j) {
            const R base = V::set1(static_cast<std::uint32_t>(first[j] >> 1));
            ctr[2 * j] = V::add(base, lanes.h[0]);
            ctr[2 * j + 1] = V::add(base, lanes.h[1]);
        }
        philox_rows<2 * S>(k, ctr, w);
#pragma GCC unroll 8
        for (int j = 0; j < S; ++j) {
            for (int h = 0; h < 2; ++h) {
                r[j][2 * h] = V::unpacklo64(w[2 * j + h][0], w[2 * j + h][1]);
                r[j][2 * h + 1] = V::unpackhi64(w[2 * j + h][0], w[2 * j + h][1]);
            }
        }
    } else {
        R ctr[S];
#pragma GCC unroll 8
        for (int j = 0; j < S; ++j) {
            ctr[j] = V::add(V::set1(static_cast<std::uint32_t>(first[j] >> 1)), lanes.h[0]);
        }
        philox<S>(k, ctr, r);
#pragma GCC unroll 8
        for (int j = 0; j < S; ++j) {
            V::transpose4(r[j][0], r[j][1], r[j][2], r[j][3]);
        }
    }
}

// The constants of one level in the level kernel's coordinates (shifted right by Io<D>::kShift).
struct LevelConstants {
    R keep;    // the cell and the sub-quadrant bit of the parent
    R sub;     // the sub-quadrant bit
    R jitter;  // the shift of the random words
    R flip_x;  // kind 2 after the coin: x flips (y for kind 3)
    R flip_y;
    LevelConstants(unsigned level, unsigned shift) {
        const unsigned bit = 31 - level;
        keep = V::set1((~0u << bit) >> shift);
        sub = V::set1((1u << bit) >> shift);
        jitter = V::set1(level + 1 + shift);
        flip_x = V::unpacklo(sub, V::set1(0u));
        flip_y = V::unpacklo(V::set1(0u), sub);
    }
};

// The children of kinds 1..Kinds of the 2W parents [s, s + 2W) (s even), each child one
// ternary-logic instruction, (cell ^ flips) | jitter. Stream = true: non-temporal stores (every
// store address must be aligned to the vector size).
template <DType D, bool Stream, int Kinds>
PPJ_VEC_FN void level_group(const Keys& k, const LaneBlocks& lanes, const LevelConstants& c, std::uint64_t n,
                            std::uint64_t s, void* out) {
    R r[Kinds][4];
    const std::uint64_t first[3] = {n + s, 2 * n + s, 3 * n + s};
    level_randoms<Kinds>(k, lanes, first, r);
    // The parents after the blocks: the 64-bit Philox layout needs every register.
    R cell[4];
    for (int b = 0; b < 4; ++b) {
        cell[b] = V::and_(Io<D>::load_cell(out, 2 * s + b * V::W), c.keep);
    }
    for (int b = 0; b < 4; ++b) {
        Io<D>::template put_cell<Stream>(out, 2 * first[0] + b * V::W,
                                         V::xor_or(cell[b], c.sub, V::srlv(r[0][b], c.jitter)));
    }
    if constexpr (Kinds >= 2) {
        for (int b = 0; b < 4; ++b) {
            // cell ^ coin: the sub-quadrant bit flips in both words of a sample whose x word is odd.
            const R flipped = V::xor_where_odd64(cell[b], c.sub, r[1][b]);
            Io<D>::template put_cell<Stream>(out, 2 * first[1] + b * V::W,
                                             V::xor_or(flipped, c.flip_x, V::srlv(r[1][b], c.jitter)));
            if constexpr (Kinds == 3) {
                Io<D>::template put_cell<Stream>(out, 2 * first[2] + b * V::W,
                                                 V::xor_or(flipped, c.flip_y, V::srlv(r[2][b], c.jitter)));
            }
        }
    }
}

// The level kernel for parents [begin, end) of `level`, children below `count`. Vector groups
// of 2W parents start at parents = phase (mod the rows of one vector store), so that their stores
// are aligned; the parents before that and the kinds a group's parents lack (count cuts them)
// are made one at a time.
//
// The coordinates are computed shifted right by Io<D>::kShift (8 for float32, whose 24 bits are
// then converted without a shift; the cell bits of a level <= 15 are all above bit 15).
template <DType D, bool Stream>
void children_vec(pj1::uvec2 key, unsigned level, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
                  std::uint64_t phase, void* out) {
    constexpr std::uint64_t G = 2 * V::W;
    const std::uint64_t n = std::uint64_t{1} << (2 * level);
    // Parents whose child of kind t (t * N + s) is inside the request.
    std::uint64_t limit[4] = {0, 0, 0, 0};
    for (std::uint64_t t = 1; t <= 3; ++t) {
        limit[t] = count > t * n ? std::min(n, count - t * n) : 0;
    }
    end = std::min(end, limit[1]);
    std::uint64_t s = begin;
    constexpr std::uint64_t rows_per_vector = V::W * 4 / (2 * sizeof(typename Io<D>::Word));
    const std::uint64_t head = std::min(end, s + (phase + rows_per_vector - s % rows_per_vector) % rows_per_vector);
    for (; s < head; ++s) {
        tail::parent_children(D, key, level, n, s, count, 1, out);
    }
    if (n >= G && s + G <= end) {
        const Keys k(key);
        const LaneBlocks lanes;
        const LevelConstants c(level, Io<D>::kShift);
        for (; s + G <= std::min(end, limit[3]); s += G) {
            level_group<D, Stream, 3>(k, lanes, c, n, s, out);
        }
        for (; s + G <= std::min(end, limit[2]); s += G) {
            level_group<D, Stream, 2>(k, lanes, c, n, s, out);
            for (std::uint64_t p = s; p < std::min(s + G, limit[3]); ++p) {
                tail::parent_children(D, key, level, n, p, count, 3, out);
            }
        }
        for (; s + G <= end; s += G) {
            level_group<D, Stream, 1>(k, lanes, c, n, s, out);
            for (std::uint64_t p = s; p < std::min(s + G, limit[2]); ++p) {
                tail::parent_children(D, key, level, n, p, count, 2, out);
            }
        }
    }
    for (; s < end; ++s) {
        tail::parent_children(D, key, level, n, s, count, 1, out);
    }
    if (Stream) {
        // Non-temporal stores are weakly ordered: make them visible before another thread reads
        // these rows.
        _mm_sfence();
    }
}

// Requests whose output is larger than this are written, at their last level, with
// non-temporal stores: they do not stay in the cache anyway. The levels before are read back as
// parents of the next one, and a smaller output stays in the cache for the caller, so they
// take ordinary stores (on the shared 2-vCPU development machine a 32 MiB buffer written with
// ordinary stores stays in its cache, 64 MiB no longer does).
constexpr std::uint64_t kStreamBytes = std::uint64_t{PPJ_CPU_STREAM_BYTES};

template <DType D>
void children_any(pj1::uvec2 key, unsigned level, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
                  void* out) {
    constexpr std::uint64_t row = 2 * sizeof(typename Io<D>::Word);
    constexpr std::uint64_t vector_bytes = V::W * 4;
    const std::uint64_t n = std::uint64_t{1} << (2 * level);
    const bool last_level = 4 * n >= count;
    const std::uint64_t misalign = reinterpret_cast<std::uintptr_t>(out) % vector_bytes;
    // The first aligned row, when there is one with an even parent index (groups start at even parents).
    const std::uint64_t lead = (vector_bytes - misalign) % vector_bytes;
    const bool alignable = lead % row == 0 && (lead / row) % 2 == 0 && n * row % vector_bytes == 0;
    if (last_level && count * row > kStreamBytes && alignable) {
        children_vec<D, true>(key, level, begin, end, count, lead / row, out);
    } else {
        children_vec<D, false>(key, level, begin, end, count, 0, out);
    }
}

// ---- level kernel for windows ---------------------------------------------------------------
//
// Children of one kind at `level` for parents [begin, end), in a window whose row r holds
// sample origin + r; every parent must be in the window (origin <= s). Kind by kind, so that
// each kind's range of parents can start anywhere; kind 3 makes kind 2's block again for its
// coin.
template <DType D>
void children_kind_vec(pj1::uvec2 key, unsigned level, unsigned kind, std::uint64_t begin, std::uint64_t end,
                       std::uint64_t origin, void* out) {
    constexpr std::uint64_t G = 2 * V::W;
    const std::uint64_t n = std::uint64_t{1} << (2 * level);
    std::uint64_t s = begin;
    if (s < end && s % 2 != 0) {
        tail::window_child(D, key, level, n, s++, kind, origin, out);
    }
    if (n >= G && s + G <= end) {
        const Keys k(key);
        const LaneBlocks lanes;
        const unsigned bit = 31 - level;
        const R keep = V::set1(~0u << bit);
        const R sub = V::set1(1u << bit);
        const R flip = kind == 2 ? V::unpacklo(sub, V::set1(0u)) : V::unpacklo(V::set1(0u), sub);
        const unsigned jitter = level + 1;
        for (; s + G <= end; s += G) {
            R cell[4];
            for (int b = 0; b < 4; ++b) {
                cell[b] = V::and_(Io<D>::load(out, 2 * (s - origin) + b * V::W), keep);
            }
            const std::uint64_t first = kind * n + s;
            R r[2][4];
            if (kind == 1) {
                level_randoms<1>(k, lanes, &first, r);
                for (int b = 0; b < 4; ++b) {
                    Io<D>::store(out, 2 * (first - origin) + b * V::W,
                                 V::or_(V::xor_(cell[b], sub), V::srl(r[0][b], jitter)));
                }
                continue;
            }
            const std::uint64_t firsts[2] = {first, 2 * n + s};
            level_randoms<2>(k, lanes, firsts, r);
            for (int b = 0; b < 4; ++b) {
                const R flipped = V::xor_where_odd64(cell[b], sub, r[1][b]);
                Io<D>::store(out, 2 * (first - origin) + b * V::W,
                             V::or_(V::xor_(flipped, flip), V::srl(r[0][b], jitter)));
            }
        }
    }
    for (; s < end; ++s) {
        tail::window_child(D, key, level, n, s, kind, origin, out);
    }
}

void children_window_entry(pj1::uvec2 key, unsigned level, unsigned kind, std::uint64_t begin, std::uint64_t end,
                           std::uint64_t origin, DType dtype, void* out) {
    switch (dtype) {
        case DType::uint32:
            return children_kind_vec<DType::uint32>(key, level, kind, begin, end, origin, out);
        case DType::float32:
            return children_kind_vec<DType::float32>(key, level, kind, begin, end, origin, out);
        case DType::float64:
            return children_kind_vec<DType::float64>(key, level, kind, begin, end, origin, out);
    }
}

// The table entry of this instruction set.
void children_entry(pj1::uvec2 key, unsigned level, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
                    DType dtype, void* out) {
    switch (dtype) {
        case DType::uint32:
            return children_any<DType::uint32>(key, level, begin, end, count, out);
        case DType::float32:
            return children_any<DType::float32>(key, level, begin, end, count, out);
        case DType::float64:
            return children_any<DType::float64>(key, level, begin, end, count, out);
    }
}
