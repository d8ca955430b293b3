// points_mode.cpp - ppj_core_bench --points: the published loop's samples (double, or a naive
// float32 port) as raw little-endian float64 (x, y) pairs, for the accuracy benchmark.
#include <algorithm>
#include <cstdio>
#include <vector>

#include "modes.hpp"
#include "paper_pj.hpp"

namespace ppj::bench {

int points_mode(const Options& o) {
    std::FILE* out = stdout;
    if (!o.out_path.empty()) {
        out = std::fopen(o.out_path.c_str(), "wb");
        if (out == nullptr) {
            std::fprintf(stderr, "ppj_core_bench: cannot open %s\n", o.out_path.c_str());
            return 1;
        }
    }
    std::vector<double> xy(static_cast<std::size_t>(o.count) * 2);
    std::vector<float> xyf;
    for (std::uint64_t j = 0; j < o.seeds; ++j) {
        const long seed = static_cast<long>(o.seed + j);
        if (o.mode_arg == "paper-cpu-pj") {
            ppj::bench::paper_pj<double>(o.count, seed, xy.data());
        } else {
            xyf.resize(xy.size());
            ppj::bench::paper_pj<float>(o.count, seed, xyf.data());
            std::copy(xyf.begin(), xyf.end(), xy.begin());
        }
        if (std::fwrite(xy.data(), sizeof(double), xy.size(), out) != xy.size()) {
            std::fprintf(stderr, "ppj_core_bench: write failed\n");
            return 1;
        }
    }
    if (out != stdout) {
        std::fclose(out);
    } else {
        std::fflush(stdout);
    }
    return 0;
}

}  // namespace ppj::bench
