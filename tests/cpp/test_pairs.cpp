// test_pairs.cpp - the interface of pmj02-1 and padded dimensions: algorithm names, the
// dimensions range, output sizes, bad input with clear messages, the `auto` choice; and the
// padded output of backend "cpu" decorrelated where padding by a new seed alone is not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "padding.hpp"
#include "pairs_util.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using test::request_of;

template <typename F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const InvalidArgument& e) {
        return e.what();
    }
    return "";
}

TEST(Algorithms, NamesAndParsing) {
    ASSERT_EQ(std::size(kAlgorithms), 3u);
    EXPECT_STREQ(algorithm_name(kAlgorithms[0]), "pj-1");
    EXPECT_STREQ(algorithm_name(kAlgorithms[1]), "pmj02-1");
    EXPECT_STREQ(algorithm_name(kAlgorithms[2]), "sobol-1");
    EXPECT_STREQ(kAlgorithm, "pj-1");
    for (Algorithm a : kAlgorithms) {
        EXPECT_EQ(parse_algorithm(algorithm_name(a)), a);
    }
    EXPECT_EQ(Request{}.algorithm, Algorithm::pj1);
    EXPECT_EQ(Request{}.dimensions, 0u);
}

TEST(Algorithms, UnknownAlgorithmNamesTheAllowedOnes) {
    for (const char* bad : {"pmj02", "pj-2", "", "PJ-1", "sobol", "sobol-2"}) {
        const std::string message = error_of([&] { parse_algorithm(bad); });
        EXPECT_NE(message.find("algorithm"), std::string::npos) << message;
        EXPECT_NE(message.find("pj-1, pmj02-1, sobol-1"), std::string::npos) << message;
        EXPECT_NE(message.find(std::string("'") + bad + "'"), std::string::npos) << message;
    }
}

TEST(Dimensions, CheckNamesTheRange) {
    EXPECT_EQ(check_dimensions(1), 1u);
    EXPECT_EQ(check_dimensions(64), 64u);
    for (long long bad : {0LL, 65LL, -1LL, 1LL << 40}) {
        const std::string message = error_of([&] { check_dimensions(bad); });
        EXPECT_NE(message.find("dimensions must be in 1..64"), std::string::npos) << message;
        EXPECT_NE(message.find(std::to_string(bad)), std::string::npos) << message;
    }
}

TEST(Dimensions, ValidateRefusesMoreThan64Pairs) {
    Request r = request_of(Algorithm::pmj02, 4, 0, 65);
    const std::string message = error_of([&] { validate(r, 1); });
    EXPECT_NE(message.find("dimensions must be in 1..64"), std::string::npos) << message;
    EXPECT_NE(message.find("65"), std::string::npos) << message;
    EXPECT_THROW(generate_u32("cpu", 0, r), InvalidArgument);
    r.dimensions = 64;
    EXPECT_NO_THROW(validate(r, 1));
}

TEST(Dimensions, OutputBytesCountEveryPair) {
    for (DType dtype : {DType::uint32, DType::float32, DType::float64}) {
        for (std::uint32_t d : {0u, 1u, 2u, 64u}) {
            const Request r = request_of(Algorithm::pj1, 1000, 0, d, dtype);
            EXPECT_EQ(output_bytes(r, 3), 3u * 1000 * (d == 0 ? 1 : d) * 2 * dtype_size(dtype));
        }
    }
    // The largest request's size still overflows cleanly.
    const Request huge = request_of(Algorithm::pmj02, kIndexSpace, 0, 64, DType::float64);
    EXPECT_THROW(output_bytes(huge, std::size_t{1} << 30), InvalidArgument);
}

TEST(Dimensions, OutputOfTheWrongSizeForThePairsIsRefused) {
    const Request r = request_of(Algorithm::pmj02, 10, 0, 3, DType::float32);
    std::vector<float> plain_size(10 * 2);
    const std::uint64_t seed = 0;
    const std::string message =
        error_of([&] { generate_into("cpu", &seed, 1, r, plain_size.data(), plain_size.size() * sizeof(float)); });
    EXPECT_NE(message.find("output buffer must hold 240 bytes"), std::string::npos) << message;
    std::vector<float> right(10 * 3 * 2);
    EXPECT_NO_THROW(generate_into("cpu", &seed, 1, r, right.data(), right.size() * sizeof(float)));
}

TEST(Auto, NeverPicksACpuTypeVulkanDeviceForEitherAlgorithm) {
    for (Algorithm algorithm : kAlgorithms) {
        for (std::uint32_t d : {0u, 8u}) {
            const Request big = request_of(algorithm, std::uint64_t{1} << 24, 0, d);
            Backend& chosen = resolve("auto", big, 1);
            if (std::string(chosen.name()) == "vulkan") {
                EXPECT_EQ(chosen.device().find("llvmpipe"), std::string::npos);
            } else {
                EXPECT_STREQ(chosen.name(), "cpu");
            }
            EXPECT_STREQ(resolve("auto", request_of(algorithm, 16, 0, d), 1).name(), "cpu");
        }
    }
}

// The 4D product integrand x_a y_a x_b y_b (integral 1/16) over pairs a and b of N = 4096 rows
// of `xy` per seed: RMSE over the seeds as a multiple of random sampling's (the same integrand
// as test_pmj02.cpp's definition test, here on a backend's output).
double product_error_vs_random(const std::vector<std::vector<std::uint32_t>>& a,
                               const std::vector<std::vector<std::uint32_t>>& b) {
    double squared = 0;
    const std::size_t n = a[0].size() / 2;
    for (std::size_t s = 0; s < a.size(); ++s) {
        double sum = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double pa = std::ldexp(static_cast<double>(a[s][2 * i]) * a[s][2 * i + 1], -64);
            const double pb = std::ldexp(static_cast<double>(b[s][2 * i]) * b[s][2 * i + 1], -64);
            sum += pa * pb;
        }
        const double error = sum / static_cast<double>(n) - 1.0 / 16;
        squared += error * error;
    }
    const double random_rmse = std::sqrt((1.0 / 81 - 1.0 / 256) / static_cast<double>(n));
    return std::sqrt(squared / static_cast<double>(a.size())) / random_rmse;
}

TEST(Dimensions, CpuPairsAreDecorrelatedWhereANewSeedAloneIsNot) {
    const std::uint64_t n = 4096;
    const std::uint32_t pairs = 64;
    for (Algorithm algorithm : kAlgorithms) {
        for (auto [pa, pb] : {std::pair<std::uint32_t, std::uint32_t>{0, 1}, {5, 63}}) {
            std::vector<std::vector<std::uint32_t>> padded_a, padded_b, naive_a, naive_b;
            for (int s = 1; s <= 32; ++s) {
                const std::uint64_t seed = static_cast<std::uint64_t>(s) * 0x9e3779b97f4a7c15ull;
                const auto xy = generate_u32("cpu", seed, request_of(algorithm, n, 0, pairs));
                padded_a.push_back(test::pair_column(xy, pairs, pa));
                padded_b.push_back(test::pair_column(xy, pairs, pb));
                // Naive padding: the plain sequence of each pair's seed, paired by index.
                const auto seed_of = [&](std::uint32_t d) { return padding::pair_seed(padding::pair_of(seed, d)); };
                naive_a.push_back(generate_u32("cpu", seed_of(pa), request_of(algorithm, n)));
                naive_b.push_back(generate_u32("cpu", seed_of(pb), request_of(algorithm, n)));
            }
            const double padded = product_error_vs_random(padded_a, padded_b);
            const double naive = product_error_vs_random(naive_a, naive_b);
            std::printf("%-7s pairs %2u,%2u: RMSE / random: padded %.2f, new seed only %.2f\n",
                        algorithm_name(algorithm), pa, pb, padded, naive);
            EXPECT_LT(padded, 1.0) << algorithm_name(algorithm) << " pairs " << pa << ", " << pb;
            EXPECT_GT(naive, 3.0) << algorithm_name(algorithm) << " pairs " << pa << ", " << pb;
        }
    }
}

}  // namespace
}  // namespace ppj
