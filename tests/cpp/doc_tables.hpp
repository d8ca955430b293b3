// doc_tables.hpp - any table of docs/ALGORITHM.md between "<!-- NAME:begin -->" and
// "<!-- NAME:end -->", as rows of cells (the header and the |---| line left out). The pj-1
// vectors keep their own reader in test_util.hpp; this one serves the later tables.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ppj::test {

inline std::string trim(const std::string& text) {
    const auto first = text.find_first_not_of(" \t");
    if (first == std::string::npos) {
        return "";
    }
    return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

// The body rows of table `name`; throws if the markers are missing or a row has the wrong width.
inline std::vector<std::vector<std::string>> load_doc_table(const std::string& name, std::size_t columns) {
    std::ifstream in(std::string(PPJ_SOURCE_DIR) + "/docs/ALGORITHM.md");
    if (!in) {
        throw std::runtime_error("cannot open docs/ALGORITHM.md");
    }
    const std::string begin = "<!-- " + name + ":begin -->";
    const std::string end = "<!-- " + name + ":end -->";
    std::vector<std::vector<std::string>> rows;
    std::string line;
    bool inside = false;
    bool header = true;
    bool closed = false;
    while (std::getline(in, line)) {
        if (line.find(begin) != std::string::npos) {
            inside = true;
            continue;
        }
        if (inside && line.find(end) != std::string::npos) {
            closed = true;
            break;
        }
        if (!inside || line.empty() || line[0] != '|') {
            continue;
        }
        if (header || line.find("---") != std::string::npos) {
            header = false;
            continue;
        }
        std::vector<std::string> cells;
        std::stringstream row(line.substr(1));
        std::string cell;
        while (std::getline(row, cell, '|')) {
            cells.push_back(trim(cell));
        }
        if (cells.size() != columns) {
            throw std::runtime_error("table " + name + ": a row without " + std::to_string(columns) +
                                     " cells: " + line);
        }
        rows.push_back(cells);
    }
    if (!closed) {
        throw std::runtime_error("docs/ALGORITHM.md: no table between the markers " + begin + " and " + end);
    }
    return rows;
}

// A cell as a number, decimal or 0x hex.
inline std::uint64_t number(const std::string& cell) {
    return std::stoull(cell, nullptr, 0);
}

}  // namespace ppj::test
