// time_report.hpp - what the timing mode prints and writes: its tables and its JSON document.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "methods.hpp"
#include "one_time.hpp"
#include "options.hpp"
#include "timing.hpp"

namespace ppj::bench {

// The runs of every (method, count).
using Points = std::map<std::pair<std::string, std::uint64_t>, Point>;

// The buffer every method writes into (2 MiB pages), and the one of 4 KiB pages when a method
// asks for it.
struct Buffers {
    Buffers(const std::vector<Method>& methods, std::uint64_t max_count);
    unsigned char* of(const Method& m) const { return m.pages == ppj::memory::Pages::small ? small->data : main->data; }

    std::unique_ptr<Buffer> main;
    std::unique_ptr<Buffer> small;
};

// The lines before the runs: the version, each method (or why it is unavailable), the buffers.
void print_header(const Options& o, const std::vector<Method>& methods, const Buffers& buffers);

// The tables after the runs (median, minimum, end to end) and the one-time costs.
void print_tables(const Options& o, const std::vector<Method>& methods, const Points& points, const OneTime& one_time);

// The JSON document of the run at o.json_path; false when it cannot be written.
bool write_time_json(const Options& o, const std::vector<Method>& methods, const Points& points, const Buffers& buffers,
                     bool all_verified, const OneTime& one_time);

}  // namespace ppj::bench
