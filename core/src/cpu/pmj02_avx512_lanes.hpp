// pmj02_avx512_lanes.hpp - the 16-lane type V of the AVX-512 pmj02 kernels.
//
// Included by pmj02_avx512.cpp and pmj02_avx512_gfni.cpp, after each defines reverse_each_byte()
// (the bits of each byte reversed); no #include and no include guard, like pmj02_vector.hpp.

using R = __m512i;

struct V {
    static constexpr unsigned W = 16;
    static PPJ_VEC_FN R set1(std::uint32_t a) { return _mm512_set1_epi32(static_cast<int>(a)); }
    static PPJ_VEC_FN R load(const void* p) { return _mm512_loadu_si512(p); }
    static PPJ_VEC_FN void store(void* p, R v) { _mm512_storeu_si512(p, v); }
    static PPJ_VEC_FN R add(R a, R b) { return _mm512_add_epi32(a, b); }
    static PPJ_VEC_FN R xor_(R a, R b) { return _mm512_xor_si512(a, b); }
    static PPJ_VEC_FN R and_(R a, R b) { return _mm512_and_si512(a, b); }
    static PPJ_VEC_FN R or_(R a, R b) { return _mm512_or_si512(a, b); }
    // a ^ (b & m) in one instruction.
    static PPJ_VEC_FN R xor_and(R a, R b, R m) { return _mm512_ternarylogic_epi32(a, b, m, 0x78); }
    static PPJ_VEC_FN R mullo(R a, R b) { return _mm512_mullo_epi32(a, b); }
    template <int N>
    static PPJ_VEC_FN R srli(R a) {
        return _mm512_srli_epi32(a, N);
    }
    static PPJ_VEC_FN R reverse(R v) {
        const R swap = _mm512_set4_epi32(0x0c0d0e0f, 0x08090a0b, 0x04050607, 0x00010203);
        return _mm512_shuffle_epi8(reverse_each_byte(v), swap);
    }
    static PPJ_VEC_FN R unpacklo(R a, R b) { return _mm512_unpacklo_epi32(a, b); }
    static PPJ_VEC_FN R unpackhi(R a, R b) { return _mm512_unpackhi_epi32(a, b); }
    static PPJ_VEC_FN void mulhilo(R a, R m, R& hi, R& lo) {
        const R even = _mm512_mul_epu32(a, m);
        const R odd = _mm512_mul_epu32(_mm512_srli_epi64(a, 32), m);
        // lo: odd lanes take the low word of their product; hi: even lanes the high word of theirs.
        lo = _mm512_mask_shuffle_epi32(even, 0xAAAA, odd, _MM_PERM_CCAA);
        hi = _mm512_mask_shuffle_epi32(odd, 0x5555, even, _MM_PERM_DDBB);
    }
    static PPJ_VEC_FN R sub(R a, R b) { return _mm512_sub_epi32(a, b); }
    static PPJ_VEC_FN R permute(R table, R index) { return _mm512_permutexvar_epi32(index, table); }
    static PPJ_VEC_FN std::uint32_t first(R v) {
        return static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm512_castsi512_si128(v)));
    }
    static PPJ_VEC_FN R min(R a, R b) { return _mm512_min_epu32(a, b); }
    // Lanes with index >= count: index - count, seed + 1.
    static PPJ_VEC_FN void wrap(R& index, R& seed, R count) {
        const __mmask16 over = _mm512_cmpge_epu32_mask(index, count);
        index = _mm512_mask_sub_epi32(index, over, index, count);
        seed = _mm512_mask_add_epi32(seed, over, seed, _mm512_set1_epi32(1));
    }
    // W coordinates u as dtype D at word w of `out` (Stream: non-temporal, aligned addresses).
    template <DType D, bool Stream>
    static PPJ_VEC_FN void put(void* out, std::uint64_t w, R u) {
        if constexpr (D == DType::uint32) {
            std::uint32_t* p = static_cast<std::uint32_t*>(out) + w;
            Stream ? _mm512_stream_si512(reinterpret_cast<__m512i*>(p), u) : _mm512_storeu_si512(p, u);
        } else if constexpr (D == DType::float32) {
            const __m512 f = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_srli_epi32(u, 8)), _mm512_set1_ps(0x1p-24f));
            float* p = static_cast<float*>(out) + w;
            Stream ? _mm512_stream_ps(p, f) : _mm512_storeu_ps(p, f);
        } else {
            const __m512d scale = _mm512_set1_pd(0x1p-32);
            const __m512d a = _mm512_mul_pd(_mm512_cvtepu32_pd(_mm512_castsi512_si256(u)), scale);
            const __m512d b = _mm512_mul_pd(_mm512_cvtepu32_pd(_mm512_extracti64x4_epi64(u, 1)), scale);
            double* p = static_cast<double*>(out) + w;
            if (Stream) {
                _mm512_stream_pd(p, a);
                _mm512_stream_pd(p + 8, b);
            } else {
                _mm512_storeu_pd(p, a);
                _mm512_storeu_pd(p + 8, b);
            }
        }
    }
};
