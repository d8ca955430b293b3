// time_report.cpp - the timing mode's tables and JSON document (time_report.hpp).
#include "time_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "json.hpp"
#include "machine.hpp"

namespace ppj::bench {

namespace {

std::string fmt_ms(double ms) {
    if (!std::isfinite(ms)) {
        return "-";
    }
    char buf[32];
    if (ms < 0.001) {
        std::snprintf(buf, sizeof buf, "%.2g", ms);
    } else if (ms < 0.1) {
        std::snprintf(buf, sizeof buf, "%.4f", ms);
    } else if (ms < 10) {
        std::snprintf(buf, sizeof buf, "%.3f", ms);
    } else {
        std::snprintf(buf, sizeof buf, "%.2f", ms);
    }
    return buf;
}

std::string count_label(std::uint64_t count) {
    for (std::uint64_t k = 0; k <= 16; ++k) {
        if (count == (std::uint64_t{1} << (2 * k))) {
            return "4^" + std::to_string(k);
        }
    }
    return std::to_string(count);
}

// One cell of a table: the median or minimum of the runs, "n/a" or "error".
std::string cell_of(const Method& m, const Points& points, std::uint64_t c, bool e2e, bool use_min) {
    if (!m.available) {
        return "n/a";
    }
    const Point& p = points.at({m.name, c});
    if (!p.error.empty()) {
        return "error";
    }
    const Stats s = stats_of(e2e ? p.e2e : p.in_place);
    return fmt_ms(use_min ? s.min : s.median);
}

void print_table(const std::string& title, const std::vector<Method>& methods, const std::vector<std::uint64_t>& counts,
                 const Points& points, bool e2e, bool use_min) {
    std::printf("\n%s\n", title.c_str());
    std::printf("%-18s", "samples");
    for (const auto& m : methods) {
        std::printf(" %*s", std::max(13, static_cast<int>(m.name.size())), m.name.c_str());
    }
    std::printf("\n");
    for (const auto c : counts) {
        const std::string label = std::to_string(c) + " (" + count_label(c) + ")";
        std::printf("%-18s", label.c_str());
        for (const auto& m : methods) {
            const std::string cell = cell_of(m, points, c, e2e, use_min);
            std::printf(" %*s", std::max(13, static_cast<int>(m.name.size())), cell.c_str());
        }
        std::printf("\n");
    }
}

std::string methods_json(const std::vector<Method>& methods) {
    Json list = Json::array();
    for (const auto& m : methods) {
        list.push(Json::object()
                      .str("name", m.name)
                      .str("what", m.what)
                      .boolean("available", m.available)
                      .str("reason", m.reason)
                      .integer("bytes_per_sample", m.bytes_per_sample)
                      .str("algorithm", m.pmj02 ? "pmj02-1" : (m.pj1 ? "pj-1" : ""))
                      .integer("dimensions", m.dimensions)
                      .str("pages", m.pages == ppj::memory::Pages::small ? "4 KiB" : "2 MiB")
                      .text());
    }
    return list.text();
}

std::string result_json(const Options& o, const Point& p) {
    Json r = Json::object();
    r.str("method", p.method).integer("count", p.count);
    if (!p.error.empty()) {
        return r.str("error", p.error).text();
    }
    const Stats a = stats_of(p.in_place);
    const Stats b = stats_of(p.e2e);
    Json runs = Json::array();
    for (double v : a.all) {
        runs.push(json_number(v));
    }
    r.integer("runs", a.all.size())
        .integer("calls_per_run", p.reps)
        .num("median_ms", a.median)
        .num("min_ms", a.min)
        .add("runs_ms", runs.text())
        .num("ns_per_sample", a.median * 1e6 / static_cast<double>(p.count));
    if (o.e2e) {
        r.integer("e2e_calls_per_run", p.e2e_reps).num("e2e_median_ms", b.median).num("e2e_min_ms", b.min);
    }
    return r.text();
}

std::string results_json(const Options& o, const std::vector<Method>& methods, const Points& points) {
    Json results = Json::array();
    for (const auto& m : methods) {
        for (const auto c : o.counts) {
            if (m.available) {
                results.push(result_json(o, points.at({m.name, c})));
            }
        }
    }
    return results.text();
}

std::string buffers_json(const Buffers& buffers) {
    Json list = Json::array();
    list.push(buffers.main->json());
    if (buffers.small) {
        list.push(buffers.small->json());
    }
    return list.text();
}

}  // namespace

Buffers::Buffers(const std::vector<Method>& methods, std::uint64_t max_count) {
    std::size_t max_bps = 16;
    std::size_t small_bps = 0;
    for (const auto& m : methods) {
        max_bps = std::max(max_bps, m.bytes_per_sample);
        if (m.pages == ppj::memory::Pages::small) {
            small_bps = std::max(small_bps, m.bytes_per_sample);
        }
    }
    main = std::make_unique<Buffer>(static_cast<std::size_t>(max_count) * max_bps, ppj::memory::Pages::automatic);
    if (small_bps != 0) {  // the 4 KiB-page buffer only when a method writes into it
        small = std::make_unique<Buffer>(static_cast<std::size_t>(max_count) * small_bps, ppj::memory::Pages::small);
    }
}

void print_header(const Options& o, const std::vector<Method>& methods, const Buffers& buffers) {
    std::printf("ppj_core_bench: ppj %s, %s, dtype %s, %llu runs per point\n", ppj::kVersion, ppj::cpu_model().c_str(),
                ppj::dtype_name(o.dtype), static_cast<unsigned long long>(o.runs));
    for (const auto& m : methods) {
        std::printf("  %-19s %s%s\n", m.name.c_str(),
                    m.available ? "" : "UNAVAILABLE: ", m.available ? m.what.c_str() : m.reason.c_str());
    }
    for (const Buffer* b : {buffers.main.get(), buffers.small.get()}) {
        if (b != nullptr) {
            const std::string why = b->why_not_huge();
            std::printf("  buffer, %s pages: %zu MiB, %lld MiB of it in huge pages%s%s\n", b->page_name(),
                        b->size >> 20, b->huge_bytes < 0 ? -1 : b->huge_bytes >> 20, why.empty() ? "" : ": ",
                        why.c_str());
        }
    }
    std::fflush(stdout);
}

void print_tables(const Options& o, const std::vector<Method>& methods, const Points& points, const OneTime& one_time) {
    print_table("Time to generate, median ms per call (output into a preallocated, touched buffer)", methods, o.counts,
                points, false, false);
    print_table("Minimum ms per call (same runs)", methods, o.counts, points, false, true);
    if (o.e2e) {
        print_table(
            "End to end, median ms per call (a fresh buffer per call, allocated as the Python package "
            "does: allocation and page faults included)",
            methods, o.counts, points, true, false);
    }
    if (!one_time.lines.empty()) {
        std::printf("\nOne-time costs of the vulkan backend (medians of 3 child processes):\n");
        for (const auto& l : one_time.lines) {
            std::printf("%s\n", l.c_str());
        }
    }
}

bool write_time_json(const Options& o, const std::vector<Method>& methods, const Points& points, const Buffers& buffers,
                     bool all_verified, const OneTime& one_time) {
    Json counts = Json::array();
    for (const auto c : o.counts) {
        counts.push(std::to_string(c));
    }
    const std::string text = Json::object()
                                 .str("benchmark", "ppj_core_bench")
                                 .str("algorithm", ppj::kAlgorithm)
                                 .str("version", ppj::kVersion)
                                 .str("date", utc_now())
                                 .add("machine", machine_json())
                                 .add("backends", backends_json())
                                 .str("dtype", ppj::dtype_name(o.dtype))
                                 .integer("seed", o.seed)
                                 .integer("runs", o.runs)
                                 .num("target_ms_per_run", o.target_ms)
                                 .boolean("quick", o.quick)
                                 .str("buffer",
                                      "in-place figures write into one buffer allocated (2 MiB "
                                      "aligned, MADV_HUGEPAGE, as the Python package) and touched "
                                      "before timing, memset-4k into one of 4 KiB pages; e2e figures "
                                      "allocate a fresh buffer the same way per call")
                                 .add("buffers", buffers_json(buffers))
                                 .boolean("verified_equal_to_cpu_reference", all_verified)
                                 .add("counts", counts.text())
                                 .add("methods", methods_json(methods))
                                 .add("results", results_json(o, methods, points))
                                 .add("one_time", one_time.json)
                                 .text();
    return write_document(o.json_path, text);
}

}  // namespace ppj::bench
