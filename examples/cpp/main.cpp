// main.cpp - ppj from an installed package, the two ways in for C++:
//   ppj/sample.hpp  header-only, one sample at a time from (seed, index): for a renderer's loop;
//   ppj/ppj.hpp     the library's backends (cpu, vulkan), a whole window into your buffer.
//
//   ppj_example [--algorithm pj-1|pmj02-1|sobol-1] [--seed S] [--offset K] [--count N] [--pair D] [--library]
//   ppj_example --version
//
// Prints one line per sample: index, x and y as uint32, x and y as float32 (%.9g, which reads
// back to the same float). --library makes the window with ppj::generate_into instead.
#include <array>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <ppj/ppj.hpp>
#include <ppj/sample.hpp>

namespace {

struct Options {
    std::string algorithm = "pj-1";
    std::uint64_t seed = 0;
    std::uint64_t offset = 0;
    std::uint64_t count = 8;
    std::uint32_t pair = 0;
    bool library = false;
};

std::uint64_t parse_number(const std::string& name, const std::string& text, std::uint64_t max) {
    std::size_t used = 0;
    unsigned long long value = 0;
    try {
        value = std::stoull(text, &used, 0);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != text.size() || text.empty() || text[0] == '-' || value > max) {
        throw std::invalid_argument(name + " must be an integer in 0.." + std::to_string(max) + "; got '" + text + "'");
    }
    return value;
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                throw std::invalid_argument(a + " needs a value");
            }
            return argv[++i];
        };
        if (a == "--algorithm") {
            o.algorithm = value();
            if (o.algorithm != "pj-1" && o.algorithm != "pmj02-1" && o.algorithm != "sobol-1") {
                throw std::invalid_argument("--algorithm must be pj-1, pmj02-1 or sobol-1; got '" + o.algorithm + "'");
            }
        } else if (a == "--seed") {
            o.seed = parse_number(a, value(), ~std::uint64_t{0});
        } else if (a == "--offset") {
            o.offset = parse_number(a, value(), ppj::kIndexSpace - 1);
        } else if (a == "--count") {
            o.count = parse_number(a, value(), std::uint64_t{1} << 24);
        } else if (a == "--pair") {
            o.pair = static_cast<std::uint32_t>(parse_number(a, value(), ppj::padding::kMaxPairs - 1));
        } else if (a == "--library") {
            o.library = true;
        } else {
            throw std::invalid_argument("unknown argument '" + a + "' (see the top of examples/cpp/main.cpp)");
        }
    }
    if (o.offset + o.count > ppj::kIndexSpace) {
        throw std::invalid_argument("--offset + --count must be at most 2^32 (the index space); got " +
                                    std::to_string(o.offset + o.count));
    }
    return o;
}

void print(std::uint64_t index, const ppj::Sample& s) {
    const std::array<float, 2> f = ppj::to_float32(s);
    std::printf("%" PRIu64 " %" PRIu32 " %" PRIu32 " %.9g %.9g\n", index, s[0], s[1], static_cast<double>(f[0]),
                static_cast<double>(f[1]));
}

// Header-only: a Sequence per seed (and pair), then one call per sample.
template <class Sequence>
void print_sequence(const Options& o) {
    const Sequence sequence(o.seed, o.pair);
    for (std::uint64_t i = o.offset; i < o.offset + o.count; ++i) {
        print(i, sequence(static_cast<std::uint32_t>(i)));
    }
}

// sobol-1: pair 2k + 1 with pair 2k is one 4D point (the lens with the pixel, say).
void print_inline(const Options& o) {
    if (o.algorithm == "pj-1") {
        print_sequence<ppj::pj1::Sequence>(o);
    } else if (o.algorithm == "pmj02-1") {
        print_sequence<ppj::pmj02::Sequence>(o);
    } else {
        print_sequence<ppj::sobol1::Sequence>(o);
    }
}

// The library: one call fills the caller's buffer (here uint32 rows) on the chosen backend;
// a padded pair D comes with pairs 0..D of each sample (rows (count, D + 1, 2)).
void print_library(const Options& o) {
    ppj::Request request;
    request.count = o.count;
    request.offset = o.offset;
    request.dtype = ppj::DType::uint32;
    request.algorithm = ppj::parse_algorithm(o.algorithm);
    request.dimensions = o.pair + 1;
    const std::uint64_t pairs = ppj::pairs_of(request);
    std::vector<std::uint32_t> xy(2 * o.count * pairs);
    ppj::generate_into("auto", &o.seed, 1, request, xy.data(), xy.size() * sizeof(std::uint32_t));
    for (std::uint64_t i = 0; i < o.count; ++i) {
        const std::uint64_t at = 2 * (i * pairs + o.pair);
        print(o.offset + i, {xy[at], xy[at + 1]});
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "--version") {
        std::printf("%s\n", ppj::kVersion);
        return 0;
    }
    try {
        const Options o = parse(argc, argv);
        if (o.library) {
            print_library(o);
        } else {
            print_inline(o);
        }
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "ppj_example: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ppj_example: %s\n", e.what());
        return 1;
    }
    return 0;
}
