// test_util.hpp - shared helpers of the C++ tests: the test vectors of docs/ALGORITHM.md and
// the stratification checks.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppj/ppj.hpp"

namespace ppj::test {

inline constexpr std::uint64_t kMaxSeed = ~std::uint64_t{0};

struct Vector {
    std::uint64_t seed;
    std::uint64_t index;
    std::uint32_t x;
    std::uint32_t y;
};

// Rows of the table in docs/ALGORITHM.md between the markers "<!-- vectors:begin -->" and
// "<!-- vectors:end -->": | seed | index | x | y |, numbers in decimal or 0x hex.
inline std::vector<Vector> load_vectors() {
    std::ifstream in(std::string(PPJ_SOURCE_DIR) + "/docs/ALGORITHM.md");
    if (!in) {
        throw std::runtime_error("cannot open docs/ALGORITHM.md");
    }
    std::vector<Vector> vectors;
    std::string line;
    bool inside = false;
    while (std::getline(in, line)) {
        if (line.find("<!-- vectors:begin -->") != std::string::npos) {
            inside = true;
            continue;
        }
        if (line.find("<!-- vectors:end -->") != std::string::npos) {
            break;
        }
        if (!inside || line.empty() || line[0] != '|' || line.find("---") != std::string::npos ||
            line.find("seed") != std::string::npos) {
            continue;
        }
        std::vector<std::string> cells;
        std::stringstream row(line.substr(1));
        std::string cell;
        while (std::getline(row, cell, '|')) {
            cells.push_back(cell);
        }
        if (cells.size() < 4) {
            throw std::runtime_error("bad vector row: " + line);
        }
        auto number = [](const std::string& text) { return std::stoull(text, nullptr, 0); };
        vectors.push_back({number(cells[0]), number(cells[1]), static_cast<std::uint32_t>(number(cells[2])),
                           static_cast<std::uint32_t>(number(cells[3]))});
    }
    return vectors;
}

// Samples [first, first + count) of xy lie one per cell in the `cells` x `cells` grid, where
// `count` = cells^2: returns the number of cells that do not hold exactly one.
inline std::uint64_t stratification_failures(const std::uint32_t* xy, std::uint64_t count, unsigned log2_cells) {
    const std::uint64_t cells = std::uint64_t{1} << log2_cells;
    std::vector<std::uint8_t> hits(cells * cells, 0);
    for (std::uint64_t i = 0; i < count; ++i) {
        const std::uint64_t cx = log2_cells == 0 ? 0 : xy[2 * i] >> (32 - log2_cells);
        const std::uint64_t cy = log2_cells == 0 ? 0 : xy[2 * i + 1] >> (32 - log2_cells);
        std::uint8_t& h = hits[cy * cells + cx];
        if (h < 255) {
            ++h;
        }
    }
    std::uint64_t failures = 0;
    for (std::uint8_t h : hits) {
        failures += (h != 1);
    }
    return failures;
}

// Sub-quadrant (0..3: x bit + 2 * y bit) of a point within its cell of the 2^level grid.
inline unsigned sub_quadrant(std::uint32_t x, std::uint32_t y, unsigned level) {
    return ((x >> (31 - level)) & 1u) | (((y >> (31 - level)) & 1u) << 1);
}

}  // namespace ppj::test
