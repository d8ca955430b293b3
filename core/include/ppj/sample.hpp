// sample.hpp - ppj samples one at a time, inline, for a renderer's or an integrator's own loops.
//
// Header-only: no library to link, no allocation, no backend, no state beyond a few words per
// sequence. Sample `index` of the sequence `seed` is a pure function of (algorithm, seed, index),
// and these functions return the same bits as every backend (ppj::generate_into with that
// Request::algorithm, ppj.generate in Python, dtype uint32); pair `pair` is pair `pair` of the
// output with dimensions > pair. The index space is exactly uint32 (0 <= index < 2^32), so an
// index needs no check.
//
// Cost per sample: pj-1 makes a sample from its ancestors, one or two Philox4x32-10 blocks per
// nonzero base-4 digit of the index (about log4(index) steps, at most 16); pmj02-1 is two hashes
// and two bit reversals whatever the index, but its keys cost one Philox block per sequence,
// so keep a Sequence per seed rather than calling pmj02::sample(seed, ...) in a loop. A padded
// pair (pair >= 1) adds one Owen scramble of the index per sample and one Philox block per
// Sequence. sobol-1's even pairs cost what pmj02-1's do; an odd pair 2k + 1 (Sobol' dimensions
// 2 and 3 of domain k) costs a 32-step unrolled product more, and reads the index of its domain
// (that of pair 2k). bench/README.md has the measured figures (methods inline-pj1, inline-pmj02).
//
//   ppj::pj1::Sequence pixel(seed);            // or ppj::pmj02::Sequence, ppj::sobol1::Sequence, (seed, pair)
//   for (std::uint32_t i = 0; i < spp; ++i) {
//       const std::array<float, 2> u = ppj::to_float32(pixel(i));
//       ...
//   }
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <type_traits>

#include "glsl.hpp"
#include "ppj.hpp"

namespace ppj {

// One sample: uint32 fixed-point coordinates (x, y), value = u / 2^32.
using Sample = std::array<std::uint32_t, 2>;

namespace padding {
// Most pairs an output may have: pairs 0..kMaxPairs - 1 (Request::dimensions = 1..kMaxPairs).
inline constexpr std::uint32_t kMaxPairs = kMaxDimensions;
}  // namespace padding

// float32 = (u >> 8) * 2^-24 (exact, never 1.0); float64 = u * 2^-32 (exact): the dtypes' rules.
inline float to_float32(std::uint32_t u) noexcept {
    return floats::ppj_float32(u);
}
inline double to_float64(std::uint32_t u) noexcept {
    return floats::ppj_float64(u);
}
inline std::array<float, 2> to_float32(const Sample& s) noexcept {
    const glm::vec2 v = floats::ppj_float32(glm::uvec2(s[0], s[1]));
    return {v.x, v.y};
}
inline std::array<double, 2> to_float64(const Sample& s) noexcept {
    const glm::dvec2 v = floats::ppj_float64(glm::uvec2(s[0], s[1]));
    return {v.x, v.y};
}

namespace detail {
// The words of padded pair `words_of` of the sequence `seed` (padding.glsl) for the output's
// pair `pair`; throws for pair >= kMaxPairs.
inline glm::uvec4 pair_words(std::uint64_t seed, std::uint32_t pair, std::uint32_t words_of) {
    if (pair >= padding::kMaxPairs) {
        throw InvalidArgument("pair must be in 0.." + std::to_string(padding::kMaxPairs - 1) + " (an output has 1.." +
                              std::to_string(padding::kMaxPairs) + " pairs); got " + std::to_string(pair));
    }
    return padding::ppj_padding_pair(static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                                     words_of);
}

// What a traits struct says of a pair: by default a pair reads its own padded words and its key
// is made from their two seed words alone (`key(lo, hi)`). A traits struct whose pairs differ in
// more than their words (sobol-1: two pairs per domain) has `words_pair(pair)`, the padded pair
// whose words it reads, and `pair_key(lo, hi, pair)`.
template <class Traits, class = void>
struct PairRule {
    static std::uint32_t words_pair(std::uint32_t pair) noexcept { return pair; }
    static auto key(glm::uint lo, glm::uint hi, std::uint32_t /*pair*/) noexcept { return Traits::key(lo, hi); }
};
template <class Traits>
struct PairRule<Traits, std::void_t<decltype(Traits::pair_key(0u, 0u, 0u))>> {
    static std::uint32_t words_pair(std::uint32_t pair) noexcept { return Traits::words_pair(pair); }
    static auto key(glm::uint lo, glm::uint hi, std::uint32_t pair) noexcept { return Traits::pair_key(lo, hi, pair); }
};
}  // namespace detail

// The per-sample sequence, written once over the algorithm. An algorithm is a traits struct
// with the Algorithm it is, a scramble key made from the pair's two seed words
// (`key(uint, uint)`, one Philox block or none; or `words_pair` and `pair_key`, see
// detail::PairRule) and a sample made from the key and the padded index (`sample(key, uint) ->
// uvec2`). A new algorithm adds one such struct, its namespace's
// `using Sequence = BasicSequence<Traits>;` and its case in ppj::sample(Algorithm, ...).
template <class Traits>
class BasicSequence {
    using Rule = detail::PairRule<Traits>;

  public:
    using Key = decltype(Rule::key(0u, 0u, 0u));
    static constexpr Algorithm algorithm = Traits::algorithm;

    // The sequence of `seed`, or its padded pair `pair` (0 = the sequence itself, 0..63; a
    // padded pair costs one Philox block more); throws for pair >= padding::kMaxPairs.
    explicit BasicSequence(std::uint64_t seed, std::uint32_t pair = 0)
        : pair_(detail::pair_words(seed, pair, Rule::words_pair(pair))), key_(Rule::key(pair_.x, pair_.y, pair)) {}

    // Sample `index` of this sequence (of its pair).
    Sample operator()(std::uint32_t index) const {
        const glm::uvec2 xy = Traits::sample(key_, padding::ppj_padding_index(pair_, index));
        return {xy.x, xy.y};
    }

  private:
    glm::uvec4 pair_;
    Key key_;
};

namespace pj1 {

// pj-1: no key work for pair 0 (pj1_key only arranges the seed words); a sample is about
// log4(index) Philox steps from its ancestors.
struct Traits {
    static constexpr Algorithm algorithm = Algorithm::pj1;
    static uvec2 key(uint lo, uint hi) noexcept { return pj1_key(lo, hi); }
    static uvec2 sample(const uvec2& key, uint index) noexcept { return pj1_sample(key, index); }
};

// The sequence pj-1 of one seed, or its padded pair `pair` (0..63).
using Sequence = BasicSequence<Traits>;

// Sample `index` of pj-1 with seed `seed` (pair `pair` of the padded output).
inline Sample sample(std::uint64_t seed, std::uint32_t index, std::uint32_t pair = 0) {
    return Sequence(seed, pair)(index);
}

}  // namespace pj1

namespace pmj02 {

// pmj02-1: the scramble keys cost one Philox block per sequence; a sample is two hashes and
// two bit reversals whatever the index.
struct Traits {
    static constexpr Algorithm algorithm = Algorithm::pmj02;
    static uvec2 key(uint lo, uint hi) noexcept { return pmj02_key(lo, hi); }
    static uvec2 sample(const uvec2& key, uint index) noexcept { return pmj02_sample(key, index); }
};

// The sequence pmj02-1 of one seed, or its padded pair `pair` (0..63).
using Sequence = BasicSequence<Traits>;

// Sample `index` of pmj02-1 with seed `seed` (pair `pair`): recomputes the keys every call.
inline Sample sample(std::uint64_t seed, std::uint32_t index, std::uint32_t pair = 0) {
    return Sequence(seed, pair)(index);
}

}  // namespace pmj02

namespace sobol1 {

// sobol-1: pairs 2k and 2k + 1 are domain k, one point of Sobol' dimensions 0..3 at the index of
// padded pair 2k (sobol.glsl). A pair's key is its half of the domain's four scramble keys (one
// Philox block) and its parity: an even pair is pmj02-1's sample, an odd one dimensions 2 and 3.
struct Traits {
    struct PairKey {
        uvec2 key;
        uint pair;
    };
    static constexpr Algorithm algorithm = Algorithm::sobol1;
    static std::uint32_t words_pair(std::uint32_t pair) noexcept { return pair - pair % 2; }
    static PairKey pair_key(uint lo, uint hi, uint pair) noexcept {
        return {sobol1_pair_key(sobol1_keys(lo, hi), pair), pair};
    }
    static uvec2 sample(const PairKey& key, uint index) noexcept { return sobol1_sample(key.key, key.pair, index); }
};

// Pair `pair` (0..63) of sobol-1 of one seed; pair 0 is pmj02-1's sequence.
using Sequence = BasicSequence<Traits>;

// Sample `index` of sobol-1 with seed `seed` (pair `pair`): recomputes the keys every call.
inline Sample sample(std::uint64_t seed, std::uint32_t index, std::uint32_t pair = 0) {
    return Sequence(seed, pair)(index);
}

}  // namespace sobol1

// pj-1, the default algorithm: the same as pj1::sample.
inline Sample sample(std::uint64_t seed, std::uint32_t index, std::uint32_t pair = 0) {
    return pj1::sample(seed, index, pair);
}

// Sample `index` of `algorithm` (as Request::algorithm names it), pair `pair`.
inline Sample sample(Algorithm algorithm, std::uint64_t seed, std::uint32_t index, std::uint32_t pair = 0) {
    switch (algorithm) {
        case Algorithm::pmj02:
            return pmj02::sample(seed, index, pair);
        case Algorithm::sobol1:
            return sobol1::sample(seed, index, pair);
        case Algorithm::pj1:
            break;
    }
    return pj1::sample(seed, index, pair);
}

}  // namespace ppj
