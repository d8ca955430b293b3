// expected.cpp - the lines examples/cpp and examples/glsl must print, made without the per-sample
// API: by the specification backend, cpu-reference (the published loop for pj-1, Sobol' by its
// direction numbers for pmj02-1 and sobol-1, padded pairs from a request with dimensions pair + 1), in
// uint32 and float32 output as ppj.generate(..., backend="cpu-reference") returns them.
//
//   ppj_embedding_expected --algorithm pj-1|pmj02-1|sobol-1 --seed S --offset K --count N --pair D
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "ppj/ppj.hpp"

int main(int argc, char** argv) {
    std::string algorithm = "pj-1";
    std::uint64_t seed = 0;
    std::uint64_t offset = 0;
    std::uint64_t count = 8;
    unsigned pair = 0;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        const std::string v = argv[i + 1];
        if (a == "--algorithm") {
            algorithm = v;
        } else if (a == "--seed") {
            seed = std::stoull(v, nullptr, 0);
        } else if (a == "--offset") {
            offset = std::stoull(v, nullptr, 0);
        } else if (a == "--count") {
            count = std::stoull(v, nullptr, 0);
        } else if (a == "--pair") {
            pair = static_cast<unsigned>(std::stoul(v, nullptr, 0));
        } else {
            std::fprintf(stderr, "ppj_embedding_expected: unknown argument '%s'\n", a.c_str());
            return 2;
        }
    }
    if ((algorithm != "pj-1" && algorithm != "pmj02-1" && algorithm != "sobol-1") || pair >= 64 ||
        offset + count > ppj::kIndexSpace) {
        std::fprintf(stderr, "ppj_embedding_expected: bad arguments\n");
        return 2;
    }
    // Pairs 0..pair of every sample from the specification backend, then pair `pair` of each.
    ppj::Request request;
    request.count = count;
    request.offset = offset;
    request.algorithm = ppj::parse_algorithm(algorithm);
    request.dimensions = pair + 1;
    const std::uint64_t pairs = pair + 1;
    std::vector<std::uint32_t> all(2 * count * pairs);
    std::vector<float> all_f32(2 * count * pairs);
    request.dtype = ppj::DType::uint32;
    ppj::generate_into("cpu-reference", &seed, 1, request, all.data(), all.size() * sizeof(std::uint32_t));
    request.dtype = ppj::DType::float32;
    ppj::generate_into("cpu-reference", &seed, 1, request, all_f32.data(), all_f32.size() * sizeof(float));
    std::vector<std::uint32_t> xy(2 * count);
    std::vector<float> f32(2 * count);
    for (std::uint64_t i = 0; i < count; ++i) {
        for (unsigned c = 0; c < 2; ++c) {
            xy[2 * i + c] = all[2 * (i * pairs + pair) + c];
            f32[2 * i + c] = all_f32[2 * (i * pairs + pair) + c];
            // The float32 rule, independently of the library's conversion.
            if (f32[2 * i + c] != std::ldexp(static_cast<float>(xy[2 * i + c] >> 8), -24)) {
                std::fprintf(stderr, "ppj_embedding_expected: float32 output breaks its rule at %" PRIu64 "\n",
                             offset + i);
                return 1;
            }
        }
    }
    for (std::uint64_t i = 0; i < count; ++i) {
        std::printf("%" PRIu64 " %" PRIu32 " %" PRIu32 " %.9g %.9g\n", offset + i, xy[2 * i], xy[2 * i + 1],
                    static_cast<double>(f32[2 * i]), static_cast<double>(f32[2 * i + 1]));
    }
    return 0;
}
