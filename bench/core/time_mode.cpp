// time_mode.cpp - the timing mode of ppj_core_bench: every (count, run) pass times each method
// once, in an order that rotates from run to run, so slow drifts of a shared machine fall on all
// methods alike; each timed call follows one untimed call of the same method. Before the runs,
// each method's output is checked against cpu-reference's and its calls per run calibrated.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "modes.hpp"
#include "time_report.hpp"

namespace ppj::bench {

namespace {

// "progress DONE TOTAL" lines on stderr when asked for.
struct Progress {
    bool on = false;
    std::uint64_t total = 0;
    std::uint64_t done = 0;

    void tick() {
        ++done;
        if (on) {
            std::fprintf(stderr, "progress %llu %llu\n", static_cast<unsigned long long>(done),
                         static_cast<unsigned long long>(total));
            std::fflush(stderr);
        }
    }
};

// cpu-reference's output for a method's algorithm and dimensions at one count, each made once.
class References {
  public:
    References(const Options& o, std::uint64_t count) : o_(o), count_(count) {}

    const std::vector<unsigned char>& of(const Method& m) {
        std::vector<unsigned char>& ref = made_[{algorithm_of(m), m.dimensions}];
        if (ref.empty()) {
            const ppj::Request r =
                ppj::request_of(algorithm_of(m), count_, 0, m.dimensions, o_.dtype, ppj::Kernel::level);
            ref.resize(ppj::output_bytes(r, 1));
            ppj::generate_into("cpu-reference", &o_.seed, 1, r, ref.data(), ref.size());
        }
        return ref;
    }

  private:
    const Options& o_;
    std::uint64_t count_;
    std::map<std::pair<ppj::Algorithm, std::uint32_t>, std::vector<unsigned char>> made_;
};

// One method at count c before its runs: a warm-up call, the check against cpu-reference, the
// calibration of calls per run. False when its output differs from cpu-reference's.
bool prepare(const Options& o, const Method& m, const Buffers& buffers, std::uint64_t c, References& references,
             Point& p) {
    try {
        m.run(buffers.of(m), c, o.seed);  // warm-up
        if (o.verify && (m.pj1 || m.pmj02) &&
            std::memcmp(buffers.of(m), references.of(m).data(), references.of(m).size()) != 0) {
            p.error = "output differs from cpu-reference";
            std::fprintf(stderr, "ppj_core_bench: %s at count %llu differs from cpu-reference\n", m.name.c_str(),
                         static_cast<unsigned long long>(c));
            return false;
        }
        const auto t = Clock::now();
        m.run(buffers.of(m), c, o.seed);
        p.reps = calibrate(ms_since(t), o.target_ms);
        if (o.e2e) {
            const double e2e_one = time_e2e(m, static_cast<std::size_t>(c) * m.bytes_per_sample, c, o.seed, 1);
            p.e2e_reps = calibrate(e2e_one, o.target_ms);
        }
    } catch (const std::exception& e) {
        p.error = e.what();
    }
    return true;
}

// One timed run of one method at count c (after its untimed call).
void time_once(const Options& o, const Method& m, const Buffers& buffers, std::uint64_t c, Point& p) {
    try {
        // One untimed call first: the timed ones then find the caches as a loop of this method's
        // own calls leaves them, not as the previous method did (a memset after a method that
        // streamed 64 MiB to memory is about 3x slower than after itself).
        m.run(buffers.of(m), c, o.seed);
        p.in_place.push_back(time_in_place(m, buffers.of(m), c, o.seed, p.reps));
        if (o.e2e) {
            p.e2e.push_back(time_e2e(m, static_cast<std::size_t>(c) * m.bytes_per_sample, c, o.seed, p.e2e_reps));
        }
    } catch (const std::exception& e) {
        p.error = e.what();
    }
}

// Every method at count c: prepared, then o.runs rotating passes. False when one differs.
bool run_count(const Options& o, const std::vector<Method>& methods, const Buffers& buffers, std::uint64_t c,
               Points& points, Progress& progress) {
    References references(o, c);
    bool all_equal = true;
    for (const auto& m : methods) {
        Point& p = points[{m.name, c}];
        p.method = m.name;
        p.count = c;
        if (m.available) {
            all_equal = prepare(o, m, buffers, c, references, p) && all_equal;
        }
    }
    for (std::uint64_t run = 0; run < o.runs; ++run) {
        for (std::size_t k = 0; k < methods.size(); ++k) {
            const Method& m = methods[(k + run) % methods.size()];
            Point& p = points[{m.name, c}];
            if (m.available && p.error.empty()) {
                time_once(o, m, buffers, c, p);
            }
        }
        progress.tick();
    }
    return all_equal;
}

}  // namespace

int time_mode(const Options& o) {
    const std::vector<Method> methods = make_methods(o);
    const Buffers buffers(methods, *std::max_element(o.counts.begin(), o.counts.end()));
    Progress progress;
    progress.on = o.progress;
    progress.total = o.counts.size() * o.runs + (o.one_time ? one_time_children(3) : 0);
    print_header(o, methods, buffers);

    Points points;
    bool all_equal = true;
    for (const auto c : o.counts) {
        all_equal = run_count(o, methods, buffers, c, points, progress) && all_equal;
    }
    OneTime one_time;
    const bool want_vulkan =
        std::any_of(methods.begin(), methods.end(), [](const Method& m) { return m.name.rfind("vulkan", 0) == 0; });
    if (o.one_time && want_vulkan) {
        one_time = measure_one_time(3, [&progress] { progress.tick(); });
    }
    if (o.progress && progress.done != progress.total) {
        progress.done = progress.total - 1;
        progress.tick();
    }
    print_tables(o, methods, points, one_time);
    if (!all_equal) {
        std::printf("\nERROR: some method's output differs from cpu-reference (see stderr); exit status 3\n");
    }
    if (!o.json_path.empty() && !write_time_json(o, methods, points, buffers, o.verify && all_equal, one_time)) {
        return 1;
    }
    return all_equal ? 0 : 3;
}

}  // namespace ppj::bench
