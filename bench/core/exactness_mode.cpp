// exactness_mode.cpp - ppj_core_bench --exactness: stratification failures at the prefixes 4^k
// (cells of the 2^k x 2^k grid not holding exactly one sample) for pj-1 on each backend and the
// published loop in double and float32, and the (0,2k,2)-net test for pmj02-1.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "internal.hpp"
#include "json.hpp"
#include "machine.hpp"
#include "modes.hpp"
#include "paper_pj.hpp"

namespace ppj::bench {

namespace {

constexpr std::uint64_t kMinLevel = 8;

struct CellCount {
    std::uint64_t empty = 0;
    std::uint64_t duplicated = 0;  // cells holding two or more samples
    std::uint64_t outside = 0;     // samples outside [0, 1)^2
    std::uint64_t failures() const { return empty + duplicated; }
};

// One more sample in a cell (counts stop at 255: two already make a duplicate).
void hit(std::uint8_t& h) {
    if (h < 255) {
        ++h;
    }
}

// The empty and the duplicated cells of `hits`, added to c.
void tally(const std::vector<std::uint8_t>& hits, CellCount& c) {
    for (const auto h : hits) {
        c.empty += h == 0;
        c.duplicated += h >= 2;
    }
}

// Cells of the 2^level grid in the first 4^level samples; cell_of(i, &cx, &cy) gives the cell of
// sample i (false when it is outside the square).
template <typename CellOf>
CellCount count_cells(std::uint64_t level, CellOf cell_of) {
    const std::uint64_t side = std::uint64_t{1} << level;
    const std::uint64_t n = side * side;
    std::vector<std::uint8_t> hits(n, 0);
    CellCount c;
    for (std::uint64_t i = 0; i < n; ++i) {
        std::uint64_t cx = 0;
        std::uint64_t cy = 0;
        if (!cell_of(i, &cx, &cy) || cx >= side || cy >= side) {
            ++c.outside;
            continue;
        }
        hit(hits[cy * side + cx]);
    }
    tally(hits, c);
    return c;
}

template <typename Real>
bool real_cell(const Real* xy, std::uint64_t i, std::uint64_t level, std::uint64_t* cx, std::uint64_t* cy) {
    // The cell the way a float program finds it: floor(x * 2^level), in the coordinate type.
    const Real scale = static_cast<Real>(std::uint64_t{1} << level);
    const Real x = xy[2 * i] * scale;
    const Real y = xy[2 * i + 1] * scale;
    if (!(x >= 0) || !(y >= 0)) {
        return false;
    }
    *cx = static_cast<std::uint64_t>(std::floor(x));
    *cy = static_cast<std::uint64_t>(std::floor(y));
    return true;
}

// Elementary intervals of area 2^-m, of every shape 2^a x 2^(m-a), not holding exactly one of the
// first 2^m samples, summed over the m + 1 shapes: a (0,m,2)-net has none. coord(i, bits, axis)
// gives floor(coordinate * 2^bits) of sample i (false when it is outside [0, 1)).
template <typename Coord>
CellCount count_net(std::uint64_t m, Coord coord) {
    const std::uint64_t n = std::uint64_t{1} << m;
    std::vector<std::uint8_t> hits(n);
    CellCount c;
    for (std::uint64_t a = 0; a <= m; ++a) {
        std::fill(hits.begin(), hits.end(), 0);
        for (std::uint64_t i = 0; i < n; ++i) {
            std::uint64_t cx = 0;
            std::uint64_t cy = 0;
            if (!coord(i, a, 0, &cx) || !coord(i, m - a, 1, &cy) || cx >> a != 0 || cy >> (m - a) != 0) {
                ++c.outside;
                continue;
            }
            hit(hits[(cx << (m - a)) | cy]);
        }
        tally(hits, c);
    }
    return c;
}

// One row of the table: a backend's (or the published loop's) output checked at every level.
struct Subject {
    std::string name;
    std::string what;
    std::function<std::vector<CellCount>(std::uint64_t seed)> run;
    std::string reason;
};

// The counts at levels kMinLevel..max_level, cell_count_at(k) each.
template <typename At>
std::vector<CellCount> levels_of(std::uint64_t max_level, At&& cell_count_at) {
    std::vector<CellCount> out;
    for (std::uint64_t k = kMinLevel; k <= max_level; ++k) {
        out.push_back(cell_count_at(k));
    }
    return out;
}

std::string unavailable_reason(const std::string& backend) {
    try {
        ppj::backend(backend);
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

std::vector<std::uint32_t> generated(const std::string& backend, std::uint64_t seed, const ppj::Request& r) {
    std::vector<std::uint32_t> xy(static_cast<std::size_t>(r.count) * 2);
    ppj::generate_into(backend, &seed, 1, r, xy.data(), xy.size() * sizeof(std::uint32_t));
    return xy;
}

// pj-1 on one backend and kernel, uint32 (cell = top k bits) or float32 (floor(x * 2^k)).
Subject pj1_subject(const std::string& backend, ppj::Kernel kernel, ppj::DType dtype, std::uint64_t max_level) {
    Subject s;
    s.name = "pj-1 " + backend + (backend == "vulkan" ? std::string("-") + ppj::kernel_name(kernel) : "") + " " +
             ppj::dtype_name(dtype);
    s.what = "backend " + backend + ", kernel " + ppj::kernel_name(kernel) + ", " + ppj::dtype_name(dtype) +
             " output; cell = top k bits (uint32) or floor(x * 2^k) (float32)";
    s.reason = unavailable_reason(backend);
    s.run = [backend, kernel, dtype, max_level](std::uint64_t seed) {
        const std::uint64_t count = std::uint64_t{1} << (2 * max_level);
        const auto xy = generated(backend, seed, ppj::request_of(ppj::Algorithm::pj1, count, 0, 0, dtype, kernel));
        const auto* f = reinterpret_cast<const float*>(xy.data());
        return levels_of(max_level, [&](std::uint64_t k) {
            if (dtype == ppj::DType::uint32) {
                return count_cells(k, [&](std::uint64_t i, std::uint64_t* cx, std::uint64_t* cy) {
                    *cx = xy[2 * i] >> (32 - k);
                    *cy = xy[2 * i + 1] >> (32 - k);
                    return true;
                });
            }
            return count_cells(
                k, [&](std::uint64_t i, std::uint64_t* cx, std::uint64_t* cy) { return real_cell(f, i, k, cx, cy); });
        });
    };
    return s;
}

// The net test at 4^k = 2^(2k) samples (the 2^k x 2^k grid is one of its shapes) of pmj02-1, or
// of pj-1, which is no net (its failures are information).
Subject net_subject(const std::string& backend, ppj::DType dtype, bool pmj02, std::uint64_t max_level) {
    Subject s;
    s.name = pmj02 ? "pmj02-1 " + backend + " " + ppj::dtype_name(dtype) + " (net)"
                   : "(net test of pj-1 " + backend + " " + ppj::dtype_name(dtype) + ")";
    s.what = std::string(pmj02 ? "pmj02-1" : "pj-1, not a net") + ", backend " + backend + ", " +
             ppj::dtype_name(dtype) +
             " output; elementary intervals of every shape 2^a x 2^(2k-a) not holding exactly one of the first "
             "4^k samples, summed over the 2k + 1 shapes; interval = top bits (uint32) or floor(x * 2^a) "
             "(float32)";
    s.reason = unavailable_reason(backend);
    s.run = [backend, dtype, pmj02, max_level](std::uint64_t seed) {
        const std::uint64_t count = std::uint64_t{1} << (2 * max_level);
        const auto algorithm = pmj02 ? ppj::Algorithm::pmj02 : ppj::Algorithm::pj1;
        const auto xy = generated(backend, seed, ppj::request_of(algorithm, count, 0, 0, dtype));
        const auto* f = reinterpret_cast<const float*>(xy.data());
        return levels_of(max_level, [&](std::uint64_t k) {
            return count_net(2 * k, [&](std::uint64_t i, std::uint64_t bits, int axis, std::uint64_t* cell) {
                if (dtype == ppj::DType::uint32) {
                    *cell = bits == 0 ? 0 : xy[2 * i + axis] >> (32 - bits);
                    return true;
                }
                const float v = f[2 * i + axis] * static_cast<float>(std::uint64_t{1} << bits);
                if (!(v >= 0)) {
                    return false;
                }
                *cell = static_cast<std::uint64_t>(std::floor(v));
                return true;
            });
        });
    };
    return s;
}

// The published loop in `Real` coordinates (double: as published; float: a naive float32 port).
template <typename Real>
Subject paper_subject(const std::string& name, const std::string& what, std::uint64_t max_level) {
    Subject s;
    s.name = name;
    s.what = what;
    s.run = [max_level](std::uint64_t seed) {
        const std::uint64_t count = std::uint64_t{1} << (2 * max_level);
        std::vector<Real> xy(static_cast<std::size_t>(count) * 2);
        ppj::bench::paper_pj<Real>(count, static_cast<long>(seed), xy.data());
        return levels_of(max_level, [&](std::uint64_t k) {
            return count_cells(k, [&](std::uint64_t i, std::uint64_t* cx, std::uint64_t* cy) {
                return real_cell(xy.data(), i, k, cx, cy);
            });
        });
    };
    return s;
}

std::vector<Subject> subjects_of(std::uint64_t max_level) {
    std::vector<Subject> subjects;
    const std::pair<const char*, ppj::Kernel> pj1_methods[] = {{"cpu-reference", ppj::Kernel::level},
                                                               {"cpu", ppj::Kernel::automatic},
                                                               {"vulkan", ppj::Kernel::level},
                                                               {"vulkan", ppj::Kernel::index}};
    for (const auto& [backend, kernel] : pj1_methods) {
        for (const ppj::DType dtype : {ppj::DType::uint32, ppj::DType::float32}) {
            if (std::string(backend) != "cpu-reference" || dtype != ppj::DType::float32) {
                subjects.push_back(pj1_subject(backend, kernel, dtype, max_level));
            }
        }
    }
    const std::pair<const char*, ppj::DType> net_methods[] = {
        {"cpu-reference", ppj::DType::uint32}, {"cpu", ppj::DType::uint32},     {"cpu", ppj::DType::float32},
        {"vulkan", ppj::DType::uint32},        {"vulkan", ppj::DType::float32}, {"cpu", ppj::DType::uint32}};
    for (const auto& pm : net_methods) {
        const bool pmj02 = &pm != &net_methods[std::size(net_methods) - 1];  // the last: pj-1
        subjects.push_back(net_subject(pm.first, pm.second, pmj02, max_level));
    }
    subjects.push_back(paper_subject<double>(
        "paper-cpu-pj double", "the published PJ loop, double coordinates, drand48; cell = floor(x * 2^k) in double",
        max_level));
    subjects.push_back(paper_subject<float>("naive float32 PJ",
                                            "the same loop in float32 (float coordinates, drand48 rounded to float, "
                                            "cell = floor(x * n) in float), as a GPU texture-based port computes it",
                                            max_level));
    return subjects;
}

void print_heading(const Options& o) {
    std::printf(
        "Stratification at the prefixes 4^k: cells of the 2^k x 2^k grid not holding exactly one sample\n"
        "(failures = empty + duplicated cells), summed over %llu seeds (seeds %llu..%llu); pmj02-1 (net):\n"
        "elementary intervals of every shape 2^a x 2^(2k-a), summed over the 2k + 1 shapes\n\n",
        static_cast<unsigned long long>(o.seeds), static_cast<unsigned long long>(o.seed),
        static_cast<unsigned long long>(o.seed + o.seeds - 1));
    std::printf("%-36s", "method");
    for (std::uint64_t k = kMinLevel; k <= o.max_level; ++k) {
        std::printf(" %16s", ("4^" + std::to_string(k) + " fail/dup").c_str());
    }
    std::printf("\n");
}

// Level k summed over the seeds, as JSON; its table cell printed. True when it fails a subject
// that must pass (pj-1 stratified, pmj02-1 a net).
bool report_level(const Options& o, const Subject& s, const std::vector<std::vector<CellCount>>& per_seed,
                  std::uint64_t k, Json& levels) {
    const std::size_t li = static_cast<std::size_t>(k - kMinLevel);
    CellCount sum;
    Json failures = Json::array();
    Json duplicated = Json::array();
    for (const auto& ps : per_seed) {
        sum.empty += ps[li].empty;
        sum.duplicated += ps[li].duplicated;
        sum.outside += ps[li].outside;
        failures.push(std::to_string(ps[li].failures()));
        duplicated.push(std::to_string(ps[li].duplicated));
    }
    levels.push(Json::object()
                    .integer("level", k)
                    .integer("count", std::uint64_t{1} << (2 * k))
                    .integer("failures", sum.failures())
                    .integer("empty", sum.empty)
                    .integer("duplicated", sum.duplicated)
                    .integer("outside", sum.outside)
                    .num("duplicated_per_seed", static_cast<double>(sum.duplicated) / static_cast<double>(o.seeds))
                    .add("failures_by_seed", failures.text())
                    .add("duplicated_by_seed", duplicated.text())
                    .text());
    const std::string cell = std::to_string(sum.failures()) + "/" + std::to_string(sum.duplicated);
    std::printf(" %16s", cell.c_str());
    const bool must_pass = s.name.rfind("pj-1", 0) == 0 || s.name.rfind("pmj02-1", 0) == 0;
    return must_pass && (sum.failures() != 0 || sum.outside != 0);
}

// One subject over the seeds: its table row and its JSON. True when it fails where it must pass.
bool report_subject(const Options& o, const Subject& s, Json& list) {
    Json js = Json::object();
    js.str("name", s.name).str("what", s.what);
    if (!s.reason.empty()) {
        list.push(js.boolean("available", false).str("reason", s.reason).text());
        std::printf("%-36s unavailable: %s\n", s.name.c_str(), s.reason.c_str());
        return false;
    }
    std::vector<std::vector<CellCount>> per_seed;
    for (std::uint64_t j = 0; j < o.seeds; ++j) {
        per_seed.push_back(s.run(o.seed + j));
    }
    js.boolean("available", true);
    Json levels = Json::array();
    std::printf("%-36s", s.name.c_str());
    bool failed = false;
    for (std::uint64_t k = kMinLevel; k <= o.max_level; ++k) {
        failed = report_level(o, s, per_seed, k, levels) || failed;
    }
    std::printf("\n");
    std::fflush(stdout);
    list.push(js.add("levels", levels.text()).text());
    return failed;
}

}  // namespace

int exactness_mode(const Options& o) {
    const std::vector<Subject> subjects = subjects_of(o.max_level);
    print_heading(o);
    Json list = Json::array();
    bool failed = false;
    for (const auto& s : subjects) {
        failed = report_subject(o, s, list) || failed;
    }
    if (!o.json_path.empty()) {
        const std::string text = Json::object()
                                     .str("benchmark", "ppj_core_bench --exactness")
                                     .str("algorithm", ppj::kAlgorithm)
                                     .str("date", utc_now())
                                     .add("machine", machine_json())
                                     .integer("first_seed", o.seed)
                                     .integer("seeds", o.seeds)
                                     .add("subjects", list.text())
                                     .text();
        if (!write_document(o.json_path, text)) {
            return 1;
        }
    }
    if (failed) {
        std::printf(
            "\nERROR: pj-1 output is not stratified at some prefix 4^k, or pmj02-1 output is not a net; "
            "exit status 3\n");
        return 3;
    }
    return 0;
}

}  // namespace ppj::bench
