// core_bench.cpp - ppj_core_bench: the seed paper's Table 1 on this machine, and the exactness check.
//
//   ppj_core_bench [--quick] [--runs N] [--dtype D] [--methods A,B] [--json FILE] ...   time the methods
//   ppj_core_bench --exactness [--seeds N] [--json FILE]      stratification failures at 4^8..4^12
//   ppj_core_bench --points METHOD --count N [--seed S] [--seeds K]   raw float64 points on stdout
//
// Timing: every (count, run) pass times each method once, in an order that rotates from run to
// run, so slow drifts of a shared machine fall on all methods alike; each timed call follows one
// untimed call of the same method (the steady state of a loop of its calls); median and minimum
// over the runs are reported. Output goes into one buffer allocated and touched before any
// timing, as the Python package allocates its arrays (2 MiB aligned, huge-page advice:
// memory.hpp); memset-4k alone writes into a buffer of 4 KiB pages. A second, end-to-end figure
// allocates a fresh buffer per call the same way (allocation + first-touch page faults
// included, as a caller who asks for a new array pays). Small counts repeat the call inside one
// timed run (the per-call time is reported). One-time costs of the Vulkan backend are measured in
// child processes: instance + device creation, and backend creation with an empty shader cache
// (cold) and with a filled one (warm). See bench/README.md.
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#ifdef PPJ_BENCH_RAW_VULKAN
#include <vulkan/vulkan.h>

#include "validation.hpp"  // ppj::vulkan_setup_times(): the backend's own one-time cost breakdown
#endif

#include "cpu/cpu_kernels.hpp"
#include "cpu/cpu_model.hpp"  // ppj::cpu_model(), as backend "cpu" names its device
#include "cpu/thread_pool.hpp"
#include "inline_sample.hpp"
#include "memory.hpp"
#include "output.hpp"
#include "paper_pj.hpp"
#include "ppj/ppj.hpp"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// ---------------------------------------------------------------------------------------------
// Small JSON writer (objects, arrays, strings, numbers, booleans).

std::string json_string(const std::string& text) {
    std::string out = "\"";
    for (const char c : text) {
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\t':
                out += "\\t";
                break;
            default:
                if (static_cast<unsigned char>(c) < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
                    out += buf;
                } else {
                    out += c;
                }
        }
    }
    return out + "\"";
}

std::string json_number(double value) {
    if (!std::isfinite(value)) {
        return "null";
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", value);
    return buf;
}

// A JSON value built as text: Json::object().add("a", 1).add("b", "x").
class Json {
  public:
    static Json object() { return Json('{'); }
    static Json array() { return Json('['); }

    Json& add(const std::string& key, const std::string& raw_value) {
        separate();
        body_ += json_string(key) + ":" + raw_value;
        return *this;
    }
    Json& add(const std::string& key, const char* text) { return add(key, json_string(text)); }
    Json& str(const std::string& key, const std::string& text) { return add(key, json_string(text)); }
    Json& num(const std::string& key, double value) { return add(key, json_number(value)); }
    Json& integer(const std::string& key, std::uint64_t value) { return add(key, std::to_string(value)); }
    Json& boolean(const std::string& key, bool value) { return add(key, std::string(value ? "true" : "false")); }
    Json& push(const std::string& raw_value) {
        separate();
        body_ += raw_value;
        return *this;
    }
    std::string text() const { return std::string(1, open_) + body_ + (open_ == '{' ? "}" : "]"); }

  private:
    explicit Json(char open) : open_(open) {}
    void separate() {
        if (!body_.empty()) {
            body_ += ",";
        }
    }
    char open_;
    std::string body_;
};

// ---------------------------------------------------------------------------------------------
// Arguments.

[[noreturn]] void usage_error(const std::string& message) {
    throw ppj::InvalidArgument(message + " (see ppj_core_bench --help)");
}

std::uint64_t parse_uint(const std::string& name, const std::string& text, std::uint64_t lo, std::uint64_t hi) {
    std::uint64_t value = 0;
    std::size_t used = 0;
    bool ok = !text.empty() && text[0] != '-' && text[0] != '+';
    if (ok) {
        try {
            value = std::stoull(text, &used, 0);
        } catch (const std::exception&) {
            ok = false;
        }
    }
    if (!ok || used != text.size() || value < lo || value > hi) {
        usage_error(name + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + "; got '" +
                    text + "'");
    }
    return value;
}

double parse_positive(const std::string& name, const std::string& text, double hi) {
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end == nullptr || *end != '\0' || !(value > 0.0) || value > hi) {
        usage_error(name + " must be a number in (0, " + json_number(hi) + "]; got '" + text + "'");
    }
    return value;
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    std::string part;
    while (std::getline(in, part, sep)) {
        if (!part.empty()) {
            parts.push_back(part);
        }
    }
    return parts;
}

const char* kHelp = R"(ppj_core_bench - time the pj-1 and pmj02-1 backends against the published PJ loop and memset

Timing (default mode):
  --quick             counts 4^2..4^11, 7 runs (default: 4^2..4^12, 9 runs)
  --runs N            timed runs per (method, count), 1..1000 (the report wants >= 7)
  --min-level K       smallest count 4^K, 0..13 (default 2)
  --max-level K       largest count 4^K, 0..13 (default 12, or 11 with --quick)
  --counts A,B,...    explicit counts instead of 4^min..4^max, each 1..67108864
  --dtype D           output dtype of the backends and memset: float32 (default), float64, uint32
  --methods A,B,...   subset of: paper-cpu-pj, cpu-reference, cpu, cpu-1t, cpu-index,
                      vulkan-level, vulkan-index, cpu-reference-pmj02, cpu-pmj02, vulkan-pmj02,
                      cpu-d4, cpu-pmj02-d4, inline-pj1, inline-pmj02, memset, memset-4k,
                      memset-nt (default: all); *-pmj02: pmj02-1, *-d4: 4 padded pairs per
                      sample (the time is per sample of 4 pairs)
  --seed S            sequence seed, 0..2^64-1 (default 1)
  --target-ms T       repeat calls inside one timed run until it lasts about T ms (default 1)
  --no-e2e            skip the end-to-end (fresh buffer per call) figures
  --no-one-time       skip the Vulkan one-time costs (child processes)
  --no-verify         skip the check that every ppj method equals cpu-reference (same algorithm
                      and dimensions)
  --json FILE         write the results as JSON
  --progress          print "progress DONE TOTAL" lines on stderr (for a driver's progress bar)
  Exit status 3 when a method's output differs from cpu-reference's.

Exactness:
  --exactness         count cells of the 2^k x 2^k grid not holding exactly one sample in the
                      prefixes 4^k (k = 8..12, --max-level to change) for pj-1 (each available
                      backend, uint32 and float32 output), the double PJ listing and the same
                      listing in float32; for pmj02-1 (each available backend, uint32 and float32)
                      the (0,2k,2)-net test: elementary intervals of every shape 2^a x 2^(2k-a)
                      not holding exactly one of the first 4^k samples; --seeds N (1..64, default
                      4) sequences each; --json FILE.
                      Exit status 3 when any pj-1 prefix is not exactly stratified or any pmj02-1
                      prefix is not a net.

Points:
  --points METHOD     write samples as raw little-endian float64 (x, y) pairs to stdout (or --out
                      FILE); METHOD: paper-cpu-pj (double, drand48) or naive-float32-pj;
                      --count N (1..16777216), --seed S (first seed, default 1), --seeds K
                      (1..4096 consecutive seeds, default 1)
)";

struct Options {
    bool quick = false;
    std::uint64_t runs = 0;  // 0: the mode's default
    std::uint64_t min_level = 2;
    std::uint64_t max_level = 0;  // 0: the mode's default
    bool max_level_given = false;
    std::vector<std::uint64_t> counts;
    ppj::DType dtype = ppj::DType::float32;
    std::vector<std::string> methods;
    std::uint64_t seed = 1;
    std::uint64_t seeds = 0;
    std::uint64_t count = 0;
    double target_ms = 1.0;
    bool e2e = true;
    bool one_time = true;
    bool verify = true;
    bool progress = false;
    std::string json_path;
    std::string out_path;
    std::string mode = "time";  // time, exactness, points, one-time-child
    std::string mode_arg;
};

const std::vector<std::string>& all_methods() {
    static const std::vector<std::string> names = {
        "paper-cpu-pj", "cpu-reference",       "cpu",       "cpu-1t",       "cpu-index", "vulkan-level",
        "vulkan-index", "cpu-reference-pmj02", "cpu-pmj02", "vulkan-pmj02", "cpu-d4",    "cpu-pmj02-d4",
        "inline-pj1",   "inline-pmj02",        "memset",    "memset-4k",    "memset-nt"};
    return names;
}

Options parse(int argc, char** argv) {
    Options o;
    auto value = [&](int& i) -> std::string {
        if (i + 1 >= argc) {
            usage_error(std::string(argv[i]) + " needs a value");
        }
        return argv[++i];
    };
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(kHelp, stdout);
            std::exit(0);
        } else if (a == "--quick") {
            o.quick = true;
        } else if (a == "--runs") {
            o.runs = parse_uint("--runs", value(i), 1, 1000);
        } else if (a == "--min-level") {
            o.min_level = parse_uint("--min-level", value(i), 0, 13);
        } else if (a == "--max-level") {
            o.max_level = parse_uint("--max-level", value(i), 0, 13);
            o.max_level_given = true;
        } else if (a == "--counts") {
            for (const auto& c : split(value(i), ',')) {
                o.counts.push_back(parse_uint("--counts", c, 1, std::uint64_t{1} << 26));
            }
            if (o.counts.empty()) {
                usage_error("--counts needs at least one count");
            }
        } else if (a == "--dtype") {
            o.dtype = ppj::parse_dtype(value(i));
        } else if (a == "--methods") {
            for (const auto& m : split(value(i), ',')) {
                if (std::find(all_methods().begin(), all_methods().end(), m) == all_methods().end()) {
                    usage_error(
                        "--methods must be a comma list of paper-cpu-pj, cpu-reference, cpu, cpu-1t, "
                        "cpu-index, vulkan-level, vulkan-index, cpu-reference-pmj02, cpu-pmj02, vulkan-pmj02, "
                        "cpu-d4, cpu-pmj02-d4, inline-pj1, inline-pmj02, memset, memset-4k, memset-nt; got '" +
                        m + "'");
                }
                o.methods.push_back(m);
            }
            if (o.methods.empty()) {
                usage_error("--methods needs at least one method");
            }
        } else if (a == "--seed") {
            o.seed = parse_uint("--seed", value(i), 0, ~std::uint64_t{0});
        } else if (a == "--seeds") {
            o.seeds = parse_uint("--seeds", value(i), 1, 4096);
        } else if (a == "--count") {
            o.count = parse_uint("--count", value(i), 1, std::uint64_t{1} << 24);
        } else if (a == "--target-ms") {
            o.target_ms = parse_positive("--target-ms", value(i), 1000.0);
        } else if (a == "--no-e2e") {
            o.e2e = false;
        } else if (a == "--no-one-time") {
            o.one_time = false;
        } else if (a == "--no-verify") {
            o.verify = false;
        } else if (a == "--progress") {
            o.progress = true;
        } else if (a == "--json") {
            o.json_path = value(i);
        } else if (a == "--out") {
            o.out_path = value(i);
        } else if (a == "--exactness") {
            o.mode = "exactness";
        } else if (a == "--points") {
            o.mode = "points";
            o.mode_arg = value(i);
            if (o.mode_arg != "paper-cpu-pj" && o.mode_arg != "naive-float32-pj") {
                usage_error("--points must be paper-cpu-pj or naive-float32-pj; got '" + o.mode_arg + "'");
            }
        } else if (a == "--one-time-child") {
            o.mode = "one-time-child";
            o.mode_arg = value(i);
        } else {
            usage_error("unknown argument '" + a + "'");
        }
    }
    if (o.mode == "exactness") {
        if (!o.max_level_given) {
            o.max_level = 12;
        }
        if (o.seeds == 0) {
            o.seeds = 4;
        }
        if (o.seeds > 64) {
            usage_error("--seeds with --exactness must be in 1..64; got " + std::to_string(o.seeds));
        }
        if (o.max_level < 8) {
            usage_error("--max-level with --exactness must be in 8..13; got " + std::to_string(o.max_level));
        }
    } else if (o.mode == "points") {
        if (o.count == 0) {
            usage_error("--points needs --count N (1..16777216)");
        }
        if (o.seeds == 0) {
            o.seeds = 1;
        }
    } else {
        if (!o.max_level_given) {
            o.max_level = o.quick ? 11 : 12;
        }
        if (o.min_level > o.max_level) {
            usage_error("--min-level must be at most --max-level (" + std::to_string(o.max_level) + "); got " +
                        std::to_string(o.min_level));
        }
        if (o.runs == 0) {
            o.runs = o.quick ? 7 : 9;
        }
        if (o.counts.empty()) {
            for (std::uint64_t k = o.min_level; k <= o.max_level; ++k) {
                o.counts.push_back(std::uint64_t{1} << (2 * k));
            }
        }
        if (o.methods.empty()) {
            o.methods = all_methods();
        }
    }
    return o;
}

// ---------------------------------------------------------------------------------------------
// The machine.

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::string machine_json() {
    return Json::object()
        .str("cpu", ppj::cpu_model())
        .integer("hardware_threads", std::thread::hardware_concurrency())
        .text();
}

std::string backends_json() {
    Json list = Json::array();
    for (const auto& info : ppj::backends()) {
        list.push(Json::object()
                      .str("name", info.name)
                      .boolean("available", info.available)
                      .str("device", info.device)
                      .str("reason", info.reason)
                      .text());
    }
    return list.text();
}

// ---------------------------------------------------------------------------------------------
// Methods.

// A timed method: writes `count` samples of sequence `seed` into `out`.
struct Method {
    std::string name;
    std::string what;  // one line for the JSON and the README
    std::size_t bytes_per_sample = 0;
    bool available = true;
    bool pj1 = false;              // pj-1 output: must equal cpu-reference's (same dimensions)
    bool pmj02 = false;            // pmj02-1 output: the same
    std::uint32_t dimensions = 0;  // the Request's: 0 (plain rows) or padded pairs per sample
    // The pages of its buffers: huge (2 MiB, as the Python package allocates) or 4 KiB.
    ppj::memory::Pages pages = ppj::memory::Pages::automatic;
    std::string reason;
    std::function<void(void* out, std::uint64_t count, std::uint64_t seed)> run;
};

ppj::Request make_request(std::uint64_t count, ppj::DType dtype, ppj::Kernel kernel,
                          ppj::Algorithm algorithm = ppj::Algorithm::pj1, std::uint32_t dimensions = 0) {
    ppj::Request r;
    r.count = count;
    r.dtype = dtype;
    r.kernel = kernel;
    r.algorithm = algorithm;
    r.dimensions = dimensions;
    return r;
}

ppj::Algorithm algorithm_of(const Method& m) {
    return m.pmj02 ? ppj::Algorithm::pmj02 : ppj::Algorithm::pj1;
}

Method backend_method(const std::string& name, const std::string& backend, ppj::Kernel kernel, ppj::DType dtype,
                      const std::string& what, ppj::Algorithm algorithm = ppj::Algorithm::pj1,
                      std::uint32_t dimensions = 0) {
    Method m;
    m.name = name;
    m.what = what;
    m.pj1 = algorithm == ppj::Algorithm::pj1;
    m.pmj02 = algorithm == ppj::Algorithm::pmj02;
    m.dimensions = dimensions;
    m.bytes_per_sample = std::max<std::size_t>(1, dimensions) * 2 * ppj::dtype_size(dtype);
    try {
        ppj::Backend& b = ppj::backend(backend);
        m.what += " [" + b.device() + "]";
        m.run = [&b, kernel, dtype, algorithm, dimensions, bytes = m.bytes_per_sample](void* out, std::uint64_t count,
                                                                                       std::uint64_t seed) {
            const ppj::Request r = make_request(count, dtype, kernel, algorithm, dimensions);
            ppj::generate_into(b.name(), &seed, 1, r, out, static_cast<std::size_t>(count) * bytes);
        };
    } catch (const std::exception& e) {
        m.available = false;
        m.reason = e.what();
    }
    return m;
}

#if defined(__SSE2__)
// Fills `bytes` at `out` with `value`: 16-byte non-temporal stores for the aligned middle.
void stream_fill(void* out, std::size_t bytes, unsigned char value) {
    auto* p = static_cast<unsigned char*>(out);
    const std::size_t head = std::min(bytes, (16 - (reinterpret_cast<std::uintptr_t>(p) & 15)) & 15);
    std::memset(p, value, head);
    const __m128i v = _mm_set1_epi8(static_cast<char>(value));
    std::size_t i = head;
    for (; i + 16 <= bytes; i += 16) {
        _mm_stream_si128(reinterpret_cast<__m128i*>(p + i), v);
    }
    std::memset(p + i, value, bytes - i);
    _mm_sfence();
}
#endif

std::vector<Method> make_methods(const Options& o) {
    std::vector<Method> methods;
    for (const auto& name : o.methods) {
        if (name == "paper-cpu-pj") {
            Method m;
            m.name = name;
            m.what =
                "the published PJ loop as the seed paper timed it: double coordinates, drand48, one thread "
                "(writes 16 bytes per sample)";
            m.bytes_per_sample = 16;
            m.run = [](void* out, std::uint64_t count, std::uint64_t seed) {
                ppj::bench::paper_pj<double>(count, static_cast<long>(seed), static_cast<double*>(out));
            };
            methods.push_back(m);
        } else if (name == "cpu-reference") {
            methods.push_back(backend_method(name, "cpu-reference", ppj::Kernel::level, o.dtype,
                                             "backend cpu-reference (the specification loop)"));
        } else if (name == "cpu") {
            methods.push_back(backend_method(name, "cpu", ppj::Kernel::automatic, o.dtype, "backend cpu"));
        } else if (name == "cpu-1t") {
            // The cpu backend's kernels and code path with a pool of one thread: the figure per core.
            Method m;
            m.name = name;
            m.what = std::string("backend cpu on one thread [") + ppj::cpu::best_kernels().name + "]";
            m.pj1 = true;
            m.bytes_per_sample = 2 * ppj::dtype_size(o.dtype);
            m.run = [dtype = o.dtype](void* out, std::uint64_t count, std::uint64_t seed) {
                static ppj::ThreadPool one_thread(1);
                ppj::cpu::generate(ppj::cpu::best_kernels(), one_thread, &seed, 1,
                                   make_request(count, dtype, ppj::Kernel::automatic), out);
            };
            methods.push_back(m);
        } else if (name == "cpu-index") {
            methods.push_back(backend_method(name, "cpu", ppj::Kernel::index, o.dtype, "backend cpu, index kernel"));
        } else if (name == "vulkan-level") {
            methods.push_back(backend_method(name, "vulkan", ppj::Kernel::level, o.dtype,
                                             "backend vulkan, level kernel (the seed paper's method)"));
        } else if (name == "vulkan-index") {
            methods.push_back(
                backend_method(name, "vulkan", ppj::Kernel::index, o.dtype, "backend vulkan, index kernel"));
        } else if (name == "cpu-reference-pmj02") {
            methods.push_back(backend_method(name, "cpu-reference", ppj::Kernel::automatic, o.dtype,
                                             "pmj02-1, backend cpu-reference (the readable loops)",
                                             ppj::Algorithm::pmj02));
        } else if (name == "cpu-pmj02") {
            methods.push_back(backend_method(name, "cpu", ppj::Kernel::automatic, o.dtype, "pmj02-1, backend cpu",
                                             ppj::Algorithm::pmj02));
        } else if (name == "vulkan-pmj02") {
            methods.push_back(backend_method(name, "vulkan", ppj::Kernel::automatic, o.dtype, "pmj02-1, backend vulkan",
                                             ppj::Algorithm::pmj02));
        } else if (name == "cpu-d4" || name == "cpu-pmj02-d4") {
            const bool pmj02 = name == "cpu-pmj02-d4";
            methods.push_back(backend_method(
                name, "cpu", ppj::Kernel::automatic, o.dtype,
                std::string(pmj02 ? "pmj02-1" : "pj-1") + ", 4 padded pairs per sample (dimensions=4), backend cpu",
                pmj02 ? ppj::Algorithm::pmj02 : ppj::Algorithm::pj1, 4));
        } else if (name == "inline-pj1" || name == "inline-pmj02") {
            // ppj/sample.hpp as a renderer calls it: one sample at a time, one thread.
            const bool pj1 = name == "inline-pj1";
            Method m;
            m.name = name;
            m.what = pj1 ? "ppj/sample.hpp inline, ppj::pj1::Sequence(seed)(i) per sample, one thread"
                         : "ppj/sample.hpp inline, ppj::pmj02::Sequence(seed)(i) per sample (pmj02-1), one thread";
            m.pj1 = pj1;
            m.pmj02 = !pj1;
            m.bytes_per_sample = 2 * ppj::dtype_size(o.dtype);
            m.run = [pj1, dtype = o.dtype](void* out, std::uint64_t count, std::uint64_t seed) {
                (pj1 ? ppj::bench::inline_pj1 : ppj::bench::inline_pmj02)(out, count, seed, dtype);
            };
            methods.push_back(m);
        } else if (name == "memset" || name == "memset-4k") {
            Method m;
            m.name = name;
            m.what = name == "memset" ? "memset of the same bytes into the same buffer (the floor; 2 MiB pages)"
                                      : "memset of the same bytes into a buffer of 4 KiB pages (MADV_NOHUGEPAGE)";
            m.pages = name == "memset" ? ppj::memory::Pages::automatic : ppj::memory::Pages::small;
            m.bytes_per_sample = 2 * ppj::dtype_size(o.dtype);
            m.run = [bytes = m.bytes_per_sample](void* out, std::uint64_t count, std::uint64_t seed) {
                std::memset(out, static_cast<int>(seed & 0x7f), static_cast<std::size_t>(count) * bytes);
            };
            methods.push_back(m);
        } else if (name == "memset-nt") {
            Method m;
            m.name = name;
            m.what =
                "the same bytes written with non-temporal (streaming) stores, one thread: the floor for a "
                "writer that bypasses the cache";
            m.bytes_per_sample = 2 * ppj::dtype_size(o.dtype);
#if defined(__SSE2__)
            m.run = [bytes = m.bytes_per_sample](void* out, std::uint64_t count, std::uint64_t seed) {
                stream_fill(out, static_cast<std::size_t>(count) * bytes, static_cast<unsigned char>(seed & 0x7f));
            };
#else
            m.available = false;
            m.reason = "no SSE2 streaming stores on this target";
#endif
            methods.push_back(m);
        }
    }
    return methods;
}

// ---------------------------------------------------------------------------------------------
// Timing.

struct Stats {
    double median = NAN;
    double min = NAN;
    std::vector<double> all;
};

Stats stats_of(std::vector<double> v) {
    Stats s;
    s.all = v;
    if (v.empty()) {
        return s;
    }
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    s.median = (n % 2 == 1) ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    s.min = v.front();
    return s;
}

struct Point {
    std::string method;
    std::uint64_t count = 0;
    std::uint64_t reps = 1;        // calls per timed run (in place)
    std::uint64_t e2e_reps = 1;    // calls per timed run (end to end)
    std::vector<double> in_place;  // ms per call, one per run
    std::vector<double> e2e;
    std::string error;
};

void* allocate_or_throw(std::size_t bytes, ppj::memory::Pages pages) {
    const ppj::memory::Block block = ppj::memory::allocate(bytes, pages);
    if (block.data == nullptr) {
        throw std::runtime_error("cannot allocate " + std::to_string(bytes) + " bytes");
    }
    return block.data;
}

// A buffer of `bytes` allocated as the Python package allocates its arrays (or of 4 KiB pages),
// every page written; what the kernel gave it is read back after the first touch.
struct Buffer {
    Buffer(std::size_t bytes, ppj::memory::Pages pages_) : size(bytes), pages(pages_) {
        const long long fallbacks = ppj::memory::vmstat("thp_fault_fallback");
        const ppj::memory::Block block = ppj::memory::allocate(bytes, pages);
        if (block.data == nullptr) {
            throw std::runtime_error("cannot allocate " + std::to_string(bytes) + " bytes");
        }
        data = static_cast<unsigned char*>(block.data);
        alignment = block.alignment;
        huge_advice = block.huge_advice;
        std::memset(data, 0, bytes);
        huge_bytes = ppj::memory::huge_bytes(data, bytes);
        fallbacks_while_touched = fallbacks < 0 ? -1 : ppj::memory::vmstat("thp_fault_fallback") - fallbacks;
    }
    ~Buffer() { ppj::memory::release(data); }
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    const char* page_name() const { return pages == ppj::memory::Pages::small ? "4 KiB" : "2 MiB"; }

    // Why the huge-page buffer is not (all) huge pages, or "" when it is.
    std::string why_not_huge() const {
        if (pages == ppj::memory::Pages::small) {
            return "4 KiB pages asked for (MADV_NOHUGEPAGE)";
        }
        const std::string mode = ppj::memory::thp_mode();
        if (mode.empty()) {
            return "this kernel has no transparent huge pages (no /sys/kernel/mm/transparent_hugepage/enabled)";
        }
        if (mode == "never") {
            return "transparent huge pages are off (/sys/kernel/mm/transparent_hugepage/enabled: never)";
        }
        if (!huge_advice) {
            return "madvise(MADV_HUGEPAGE) failed or the buffer is under 4 MiB";
        }
        if (huge_bytes < 0) {
            return "/proc/self/smaps cannot be read";
        }
        if (static_cast<std::size_t>(huge_bytes) < size / ppj::memory::kHugePage * ppj::memory::kHugePage) {
            return "the kernel gave " + std::to_string(huge_bytes >> 20) +
                   " MiB of huge pages (thp_fault_fallback rose by " + std::to_string(fallbacks_while_touched) +
                   " during the first touch: no free 2 MiB pages)";
        }
        return "";
    }

    std::string json() const {
        return Json::object()
            .str("pages", page_name())
            .integer("bytes", size)
            .integer("alignment", alignment)
            .boolean("huge_page_advice", huge_advice)
            .str("thp_enabled", ppj::memory::thp_mode())
            .add("huge_bytes", std::to_string(huge_bytes))
            .add("thp_fault_fallback_during_touch", std::to_string(fallbacks_while_touched))
            .str("why_not_huge", why_not_huge())
            .text();
    }

    unsigned char* data = nullptr;
    std::size_t size = 0;
    ppj::memory::Pages pages;
    std::size_t alignment = 0;
    bool huge_advice = false;
    long long huge_bytes = -1;  // from /proc/self/smaps after the first touch; -1: unknown
    long long fallbacks_while_touched = -1;
};

// Calls per timed run so that one run lasts about target_ms (at least 1).
std::uint64_t calibrate(double one_call_ms, double target_ms) {
    if (!(one_call_ms > 0.0)) {
        return 1000;
    }
    const double reps = std::ceil(target_ms / one_call_ms);
    return static_cast<std::uint64_t>(std::clamp(reps, 1.0, 100000.0));
}

volatile unsigned char g_sink;

// Time one run of `reps` calls into the preallocated buffer; ms per call.
double time_in_place(const Method& m, void* out, std::uint64_t count, std::uint64_t seed, std::uint64_t reps) {
    const auto start = Clock::now();
    for (std::uint64_t r = 0; r < reps; ++r) {
        m.run(out, count, seed);
    }
    const double ms = ms_since(start);
    g_sink = static_cast<unsigned char*>(out)[0];
    return ms / static_cast<double>(reps);
}

// Time one run of `reps` calls, each into a fresh buffer allocated as the Python package does
// (memory.hpp); ms per call. The clock covers the allocation and the generation; the free is
// outside it when reps == 1 (large buffers).
double time_e2e(const Method& m, std::size_t bytes, std::uint64_t count, std::uint64_t seed, std::uint64_t reps) {
    if (reps == 1) {
        const auto start = Clock::now();
        void* p = allocate_or_throw(bytes, m.pages);
        m.run(p, count, seed);
        const double ms = ms_since(start);
        g_sink = static_cast<unsigned char*>(p)[bytes - 1];
        ppj::memory::release(p);
        return ms;
    }
    const auto start = Clock::now();
    for (std::uint64_t r = 0; r < reps; ++r) {
        void* p = allocate_or_throw(bytes, m.pages);
        m.run(p, count, seed);
        g_sink = static_cast<unsigned char*>(p)[bytes - 1];
        ppj::memory::release(p);
    }
    return ms_since(start) / static_cast<double>(reps);
}

// ---------------------------------------------------------------------------------------------
// Child processes (one-time costs).

// Runs this program with `args` and extra environment; returns its stdout ("" on failure),
// killing it after timeout_s.
std::string run_child(const std::vector<std::string>& args, const std::map<std::string, std::string>& env,
                      int timeout_s, std::string* error) {
    int fds[2];
    if (pipe(fds) != 0) {
        *error = "pipe failed";
        return "";
    }
    std::vector<std::string> env_strings;
    for (char** e = environ; *e != nullptr; ++e) {
        const std::string entry = *e;
        const auto eq = entry.find('=');
        if (eq != std::string::npos && env.count(entry.substr(0, eq)) != 0) {
            continue;
        }
        env_strings.push_back(entry);
    }
    for (const auto& kv : env) {
        env_strings.push_back(kv.first + "=" + kv.second);
    }
    std::vector<char*> argv_c;
    std::vector<char*> env_c;
    std::vector<std::string> args_copy = args;
    for (auto& a : args_copy) {
        argv_c.push_back(a.data());
    }
    argv_c.push_back(nullptr);
    for (auto& e : env_strings) {
        env_c.push_back(e.data());
    }
    env_c.push_back(nullptr);

    const pid_t pid = fork();
    if (pid < 0) {
        *error = "fork failed";
        close(fds[0]);
        close(fds[1]);
        return "";
    }
    if (pid == 0) {
        dup2(fds[1], STDOUT_FILENO);
        close(fds[0]);
        close(fds[1]);
        execve("/proc/self/exe", argv_c.data(), env_c.data());
        _exit(127);
    }
    close(fds[1]);
    std::string out;
    const auto start = Clock::now();
    bool timed_out = false;
    for (;;) {
        const double left_ms = timeout_s * 1000.0 - ms_since(start);
        if (left_ms <= 0) {
            timed_out = true;
            break;
        }
        pollfd pfd{fds[0], POLLIN, 0};
        const int ready = poll(&pfd, 1, static_cast<int>(left_ms));
        if (ready <= 0) {
            timed_out = ready == 0;
            if (ready < 0 && errno == EINTR) {
                continue;
            }
            break;
        }
        char buf[4096];
        const ssize_t got = read(fds[0], buf, sizeof buf);
        if (got <= 0) {
            break;
        }
        out.append(buf, static_cast<std::size_t>(got));
    }
    close(fds[0]);
    if (timed_out) {
        kill(pid, SIGKILL);
        *error = "timed out after " + std::to_string(timeout_s) + " s";
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!timed_out && (!WIFEXITED(status) || WEXITSTATUS(status) != 0)) {
        *error = "child exited with status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    }
    return out;
}

// "key value" lines -> map.
std::map<std::string, std::string> parse_lines(const std::string& text) {
    std::map<std::string, std::string> values;
    std::stringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        const auto space = line.find(' ');
        if (space != std::string::npos) {
            values[line.substr(0, space)] = line.substr(space + 1);
        }
    }
    return values;
}

#ifdef PPJ_BENCH_RAW_VULKAN
// Instance and device creation alone, with the plain Vulkan API (what any Vulkan program pays).
int child_raw_vulkan() {
    auto start = Clock::now();
    VkApplicationInfo app{};
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.pApplicationName = "ppj_core_bench";
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo ici{};
    ici.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    ici.pApplicationInfo = &app;
    VkInstance instance = VK_NULL_HANDLE;
    if (vkCreateInstance(&ici, nullptr, &instance) != VK_SUCCESS) {
        std::printf("error vkCreateInstance failed\n");
        return 0;
    }
    const double instance_ms = ms_since(start);
    start = Clock::now();
    std::uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance, &n, devices.data());
    if (n == 0) {
        std::printf("error no Vulkan physical device\n");
        vkDestroyInstance(instance, nullptr);
        return 0;
    }
    // Prefer a discrete or integrated GPU over a CPU device, like the backend does.
    VkPhysicalDevice chosen = devices[0];
    for (auto d : devices) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(d, &p);
        if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ||
            p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU) {
            chosen = d;
            break;
        }
    }
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(chosen, &props);
    std::uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(chosen, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> families(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(chosen, &qn, families.data());
    std::uint32_t family = 0;
    for (std::uint32_t i = 0; i < qn; ++i) {
        if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) != 0) {
            family = i;
            break;
        }
    }
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{};
    qci.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    qci.queueFamilyIndex = family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkDeviceCreateInfo dci{};
    dci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    VkDevice device = VK_NULL_HANDLE;
    if (vkCreateDevice(chosen, &dci, nullptr, &device) != VK_SUCCESS) {
        std::printf("error vkCreateDevice failed\n");
        vkDestroyInstance(instance, nullptr);
        return 0;
    }
    const double device_ms = ms_since(start);
    std::printf("instance_ms %.4f\ndevice_ms %.4f\ndevice %s\n", instance_ms, device_ms, props.deviceName);
    vkDestroyDevice(device, nullptr);
    vkDestroyInstance(instance, nullptr);
    return 0;
}
#endif

// The ppj vulkan backend made from nothing (instance, device, pipelines), then its first calls.
int child_backend() {
    const auto start = Clock::now();
    try {
        ppj::Backend& b = ppj::backend("vulkan");
        const double create_ms = ms_since(start);
        std::uint64_t seed = 1;
        std::vector<std::uint32_t> out(2 * 1024);
        double first[2] = {0, 0};
        double second[2] = {0, 0};
        const ppj::Kernel kernels[2] = {ppj::Kernel::level, ppj::Kernel::index};
        for (int k = 0; k < 2; ++k) {
            const ppj::Request r = make_request(1024, ppj::DType::uint32, kernels[k]);
            auto t = Clock::now();
            b.generate(&seed, 1, r, out.data());
            first[k] = ms_since(t);
            t = Clock::now();
            b.generate(&seed, 1, r, out.data());
            second[k] = ms_since(t);
        }
        std::printf(
            "create_ms %.4f\nfirst_level_ms %.4f\nfirst_index_ms %.4f\nsecond_level_ms %.4f\n"
            "second_index_ms %.4f\ndevice %s\n",
            create_ms, first[0], first[1], second[0], second[1], b.device().c_str());
#ifdef PPJ_BENCH_RAW_VULKAN
        const ppj::VulkanSetupTimes t = ppj::vulkan_setup_times();
        std::printf(
            "backend_instance_ms %.4f\nbackend_device_ms %.4f\nbackend_pipelines_ms %.4f\n"
            "backend_first_dispatch_ms %.4f\n",
            t.instance_ms, t.device_ms, t.pipelines_ms, t.first_dispatch_ms);
#endif
    } catch (const std::exception& e) {
        std::string what = e.what();
        std::replace(what.begin(), what.end(), '\n', ' ');
        std::printf("error %s\n", what.c_str());
    }
    return 0;
}

struct OneTime {
    std::string json = "null";
    std::vector<std::string> lines;  // for the printed report
};

std::string fresh_dir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ppj-bench-cache-XXXXXX";
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (mkdtemp(buf.data()) == nullptr) {
        throw std::runtime_error("cannot make a temporary directory from " + pattern);
    }
    return buf.data();
}

// The series of `key` over child runs, as JSON and stats.
struct Series {
    std::vector<double> values;
    std::string error;
};

OneTime measure_one_time(int repeats, const std::function<void()>& tick) {
    OneTime result;
    Json j = Json::object();
    j.str("method",
          "child processes of this program; cold: XDG_CACHE_HOME and MESA_SHADER_CACHE_DIR point at a new empty "
          "directory per run; warm: at one directory filled by an earlier run");
    auto env_for = [](const std::string& dir) {
        return std::map<std::string, std::string>{{"XDG_CACHE_HOME", dir}, {"MESA_SHADER_CACHE_DIR", dir + "/mesa"}};
    };
    std::vector<std::string> dirs;
    std::map<std::string, Series> series;
    std::string device;
    auto collect = [&](const std::string& prefix, const std::string& out, const std::string& error) {
        const auto values = parse_lines(out);
        if (!error.empty() || values.count("error") != 0) {
            series[prefix].error = !error.empty() ? error : values.at("error");
            return;
        }
        for (const auto& kv : values) {
            if (kv.first == "device") {
                device = kv.second;
                continue;
            }
            series[prefix + kv.first].values.push_back(std::atof(kv.second.c_str()));
        }
    };
#ifdef PPJ_BENCH_RAW_VULKAN
    for (int r = 0; r < repeats; ++r) {
        const std::string dir = fresh_dir();
        dirs.push_back(dir);
        std::string error;
        const std::string out = run_child({"ppj_core_bench", "--one-time-child", "raw"}, env_for(dir), 60, &error);
        collect("raw_", out, error);
        tick();
    }
#endif
    for (int r = 0; r < repeats; ++r) {
        const std::string dir = fresh_dir();
        dirs.push_back(dir);
        std::string error;
        const std::string out = run_child({"ppj_core_bench", "--one-time-child", "backend"}, env_for(dir), 120, &error);
        collect("cold_", out, error);
        tick();
    }
    {
        const std::string dir = fresh_dir();
        dirs.push_back(dir);
        std::string error;
        run_child({"ppj_core_bench", "--one-time-child", "backend"}, env_for(dir), 120, &error);  // fills the cache
        for (int r = 0; r < repeats; ++r) {
            const std::string out =
                run_child({"ppj_core_bench", "--one-time-child", "backend"}, env_for(dir), 120, &error);
            collect("warm_", out, error);
            tick();
        }
    }
    for (const auto& dir : dirs) {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    j.str("device", device);
    j.integer("repeats", static_cast<std::uint64_t>(repeats));
    Json figures = Json::object();
    std::map<std::string, double> medians;
    for (const auto& kv : series) {
        if (!kv.second.error.empty()) {
            figures.add(kv.first, Json::object().str("error", kv.second.error).text());
            result.lines.push_back(kv.first + ": " + kv.second.error);
            continue;
        }
        const Stats s = stats_of(kv.second.values);
        medians[kv.first] = s.median;
        Json all = Json::array();
        for (double v : s.all) {
            all.push(json_number(v));
        }
        figures.add(kv.first,
                    Json::object().num("median_ms", s.median).num("min_ms", s.min).add("all_ms", all.text()).text());
    }
    j.add("figures_ms", figures.text());
    auto line = [&](const std::string& label, const std::string& key) {
        if (medians.count(key) != 0) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "  %-58s %9.3f ms", label.c_str(), medians[key]);
            result.lines.push_back(buf);
        }
    };
    line("Vulkan instance creation (plain API)", "raw_instance_ms");
    line("Vulkan device creation (plain API)", "raw_device_ms");
    line("vulkan backend creation, cold shader cache", "cold_create_ms");
    line("  of which instance (backend's own timer)", "cold_backend_instance_ms");
    line("  of which device", "cold_backend_device_ms");
    line("  of which shader modules + both pipelines, cold", "cold_backend_pipelines_ms");
    line("  of which first dispatch of each kernel (warm-up), cold", "cold_backend_first_dispatch_ms");
    line("vulkan backend creation, warm shader cache", "warm_create_ms");
    line("  of which shader modules + both pipelines, warm", "warm_backend_pipelines_ms");
    line("  of which first dispatch of each kernel (warm-up), warm", "warm_backend_first_dispatch_ms");
    line("first level-kernel call (1024 samples), cold", "cold_first_level_ms");
    line("first index-kernel call (1024 samples), cold", "cold_first_index_ms");
    line("second level-kernel call (1024 samples)", "cold_second_level_ms");
    line("first level-kernel call (1024 samples), warm", "warm_first_level_ms");
    line("first index-kernel call (1024 samples), warm", "warm_first_index_ms");
    result.json = j.text();
    return result;
}

// ---------------------------------------------------------------------------------------------
// Timing mode.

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

void print_table(const std::string& title, const std::vector<Method>& methods, const std::vector<std::uint64_t>& counts,
                 const std::map<std::pair<std::string, std::uint64_t>, Point>& points, bool e2e, bool use_min) {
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
            std::string cell;
            if (!m.available) {
                cell = "n/a";
            } else {
                const Point& p = points.at({m.name, c});
                if (!p.error.empty()) {
                    cell = "error";
                } else {
                    const Stats s = stats_of(e2e ? p.e2e : p.in_place);
                    cell = fmt_ms(use_min ? s.min : s.median);
                }
            }
            std::printf(" %*s", std::max(13, static_cast<int>(m.name.size())), cell.c_str());
        }
        std::printf("\n");
    }
}

int time_mode(const Options& o) {
    std::vector<Method> methods = make_methods(o);
    const std::uint64_t max_count = *std::max_element(o.counts.begin(), o.counts.end());
    std::size_t max_bps = 16;
    std::size_t small_bps = 0;
    for (const auto& m : methods) {
        max_bps = std::max(max_bps, m.bytes_per_sample);
        if (m.pages == ppj::memory::Pages::small) {
            small_bps = std::max(small_bps, m.bytes_per_sample);
        }
    }
    Buffer buffer(static_cast<std::size_t>(max_count) * max_bps, ppj::memory::Pages::automatic);
    // The 4 KiB-page buffer only when a method writes into it.
    std::unique_ptr<Buffer> small_buffer;
    if (small_bps != 0) {
        small_buffer =
            std::make_unique<Buffer>(static_cast<std::size_t>(max_count) * small_bps, ppj::memory::Pages::small);
    }
    auto buffer_of = [&](const Method& m) -> unsigned char* {
        return m.pages == ppj::memory::Pages::small ? small_buffer->data : buffer.data;
    };

#ifdef PPJ_BENCH_RAW_VULKAN
    const std::uint64_t one_time_steps = 9;  // 3 plain-API, 3 cold and 3 warm child processes
#else
    const std::uint64_t one_time_steps = 6;
#endif
    std::uint64_t total = o.counts.size() * o.runs + (o.one_time ? one_time_steps : 0);
    std::uint64_t done = 0;
    auto tick = [&]() {
        ++done;
        if (o.progress) {
            std::fprintf(stderr, "progress %llu %llu\n", static_cast<unsigned long long>(done),
                         static_cast<unsigned long long>(total));
            std::fflush(stderr);
        }
    };

    std::printf("ppj_core_bench: ppj %s, %s, dtype %s, %llu runs per point\n", ppj::kVersion, ppj::cpu_model().c_str(),
                ppj::dtype_name(o.dtype), static_cast<unsigned long long>(o.runs));
    for (const auto& m : methods) {
        std::printf("  %-19s %s%s\n", m.name.c_str(),
                    m.available ? "" : "UNAVAILABLE: ", m.available ? m.what.c_str() : m.reason.c_str());
    }
    for (const Buffer* b : {&buffer, small_buffer.get()}) {
        if (b != nullptr) {
            const std::string why = b->why_not_huge();
            std::printf("  buffer, %s pages: %zu MiB, %lld MiB of it in huge pages%s%s\n", b->page_name(),
                        b->size >> 20, b->huge_bytes < 0 ? -1 : b->huge_bytes >> 20, why.empty() ? "" : ": ",
                        why.c_str());
        }
    }
    std::fflush(stdout);

    std::map<std::pair<std::string, std::uint64_t>, Point> points;
    std::map<std::uint64_t, bool> verified;
    for (const auto c : o.counts) {
        // Verification: every ppj method gives cpu-reference's bits (same algorithm and dimensions)
        // for this count; each reference made once, when a method needs it.
        std::map<std::pair<ppj::Algorithm, std::uint32_t>, std::vector<unsigned char>> references;
        auto reference_of = [&](const Method& m) -> const std::vector<unsigned char>& {
            std::vector<unsigned char>& ref = references[{algorithm_of(m), m.dimensions}];
            if (ref.empty()) {
                const ppj::Request r = make_request(c, o.dtype, ppj::Kernel::level, algorithm_of(m), m.dimensions);
                ref.resize(ppj::output_bytes(r, 1));
                ppj::generate_into("cpu-reference", &o.seed, 1, r, ref.data(), ref.size());
            }
            return ref;
        };
        bool all_equal = true;
        for (auto& m : methods) {
            Point& p = points[{m.name, c}];
            p.method = m.name;
            p.count = c;
            if (!m.available) {
                continue;
            }
            try {
                m.run(buffer_of(m), c, o.seed);  // warm-up
                if (o.verify && (m.pj1 || m.pmj02) &&
                    std::memcmp(buffer_of(m), reference_of(m).data(), reference_of(m).size()) != 0) {
                    p.error = "output differs from cpu-reference";
                    all_equal = false;
                    std::fprintf(stderr, "ppj_core_bench: %s at count %llu differs from cpu-reference\n",
                                 m.name.c_str(), static_cast<unsigned long long>(c));
                    continue;
                }
                const auto t = Clock::now();
                m.run(buffer_of(m), c, o.seed);
                p.reps = calibrate(ms_since(t), o.target_ms);
                if (o.e2e) {
                    const double e2e_one = time_e2e(m, static_cast<std::size_t>(c) * m.bytes_per_sample, c, o.seed, 1);
                    p.e2e_reps = calibrate(e2e_one, o.target_ms);
                }
            } catch (const std::exception& e) {
                p.error = e.what();
            }
        }
        verified[c] = all_equal;
        for (std::uint64_t run = 0; run < o.runs; ++run) {
            for (std::size_t k = 0; k < methods.size(); ++k) {
                const Method& m = methods[(k + run) % methods.size()];
                Point& p = points[{m.name, c}];
                if (!m.available || !p.error.empty()) {
                    continue;
                }
                try {
                    // One untimed call first: the timed ones then find the caches as a loop of this
                    // method's own calls leaves them, not as the previous method did (a memset after
                    // a method that streamed 64 MiB to memory is about 3x slower than after itself).
                    m.run(buffer_of(m), c, o.seed);
                    p.in_place.push_back(time_in_place(m, buffer_of(m), c, o.seed, p.reps));
                    if (o.e2e) {
                        p.e2e.push_back(
                            time_e2e(m, static_cast<std::size_t>(c) * m.bytes_per_sample, c, o.seed, p.e2e_reps));
                    }
                } catch (const std::exception& e) {
                    p.error = e.what();
                }
            }
            tick();
        }
    }

    OneTime one_time;
    const bool want_vulkan =
        std::any_of(methods.begin(), methods.end(), [](const Method& m) { return m.name.rfind("vulkan", 0) == 0; });
    if (o.one_time && want_vulkan) {
        one_time = measure_one_time(3, tick);
    }
    if (o.progress && done != total) {
        done = total - 1;
        tick();
    }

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
    bool mismatch = false;
    for (const auto& v : verified) {
        mismatch = mismatch || !v.second;
    }
    if (mismatch) {
        std::printf("\nERROR: some method's output differs from cpu-reference (see stderr); exit status 3\n");
    }

    if (!o.json_path.empty()) {
        Json methods_json = Json::array();
        for (const auto& m : methods) {
            methods_json.push(Json::object()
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
        Json results = Json::array();
        for (const auto& m : methods) {
            for (const auto c : o.counts) {
                const Point& p = points.at({m.name, c});
                if (!m.available) {
                    continue;
                }
                Json r = Json::object();
                r.str("method", m.name).integer("count", c);
                if (!p.error.empty()) {
                    r.str("error", p.error);
                } else {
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
                        .num("ns_per_sample", a.median * 1e6 / static_cast<double>(c));
                    if (o.e2e) {
                        r.integer("e2e_calls_per_run", p.e2e_reps)
                            .num("e2e_median_ms", b.median)
                            .num("e2e_min_ms", b.min);
                    }
                }
                results.push(r.text());
            }
        }
        Json counts = Json::array();
        for (const auto c : o.counts) {
            counts.push(std::to_string(c));
        }
        bool all_verified = o.verify;
        for (const auto& v : verified) {
            all_verified = all_verified && v.second;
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
                                     .add("buffers",
                                          [&] {
                                              Json list = Json::array();
                                              list.push(buffer.json());
                                              if (small_buffer) {
                                                  list.push(small_buffer->json());
                                              }
                                              return list.text();
                                          }())
                                     .boolean("verified_equal_to_cpu_reference", all_verified)
                                     .add("counts", counts.text())
                                     .add("methods", methods_json.text())
                                     .add("results", results.text())
                                     .add("one_time", one_time.json)
                                     .text();
        std::ofstream out(o.json_path);
        out << text << "\n";
        if (!out) {
            std::fprintf(stderr, "ppj_core_bench: cannot write %s\n", o.json_path.c_str());
            return 1;
        }
        std::printf("\nwrote %s\n", o.json_path.c_str());
    }
    return mismatch ? 3 : 0;
}

// ---------------------------------------------------------------------------------------------
// Exactness mode.

struct CellCount {
    std::uint64_t empty = 0;
    std::uint64_t duplicated = 0;  // cells holding two or more samples
    std::uint64_t outside = 0;     // samples outside [0, 1)^2
    std::uint64_t failures() const { return empty + duplicated; }
};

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
        std::uint8_t& h = hits[cy * side + cx];
        if (h < 255) {
            ++h;
        }
    }
    for (const auto h : hits) {
        c.empty += h == 0;
        c.duplicated += h >= 2;
    }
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
            std::uint8_t& h = hits[(cx << (m - a)) | cy];
            if (h < 255) {
                ++h;
            }
        }
        for (const auto h : hits) {
            c.empty += h == 0;
            c.duplicated += h >= 2;
        }
    }
    return c;
}

int exactness_mode(const Options& o) {
    const std::uint64_t min_level = 8;
    const std::uint64_t max_level = o.max_level;
    const std::uint64_t count = std::uint64_t{1} << (2 * max_level);
    struct Subject {
        std::string name;
        std::string what;
        std::function<std::vector<CellCount>(std::uint64_t seed)> run;
        std::string reason;
    };
    std::vector<Subject> subjects;
    auto levels_of = [&](auto&& cell_count_at) {
        std::vector<CellCount> out;
        for (std::uint64_t k = min_level; k <= max_level; ++k) {
            out.push_back(cell_count_at(k));
        }
        return out;
    };
    const std::pair<const char*, ppj::Kernel> pj1_methods[] = {{"cpu-reference", ppj::Kernel::level},
                                                               {"cpu", ppj::Kernel::automatic},
                                                               {"vulkan", ppj::Kernel::level},
                                                               {"vulkan", ppj::Kernel::index}};
    for (const auto& pm : pj1_methods) {
        const std::string backend = pm.first;
        const ppj::Kernel kernel = pm.second;
        for (const ppj::DType dtype : {ppj::DType::uint32, ppj::DType::float32}) {
            if (backend == "cpu-reference" && dtype == ppj::DType::float32) {
                continue;
            }
            Subject s;
            s.name = "pj-1 " + backend + (backend == "vulkan" ? std::string("-") + ppj::kernel_name(kernel) : "") +
                     " " + ppj::dtype_name(dtype);
            s.what = "backend " + backend + ", kernel " + ppj::kernel_name(kernel) + ", " + ppj::dtype_name(dtype) +
                     " output; cell = top k bits (uint32) or floor(x * 2^k) (float32)";
            try {
                ppj::backend(backend);
            } catch (const std::exception& e) {
                s.reason = e.what();
            }
            s.run = [&levels_of, backend, kernel, dtype, count](std::uint64_t seed) {
                const ppj::Request r = make_request(count, dtype, kernel);
                std::vector<std::uint32_t> xy(static_cast<std::size_t>(count) * 2);
                ppj::generate_into(backend, &seed, 1, r, xy.data(), xy.size() * sizeof(std::uint32_t));
                return levels_of([&](std::uint64_t k) {
                    if (dtype == ppj::DType::uint32) {
                        return count_cells(k, [&](std::uint64_t i, std::uint64_t* cx, std::uint64_t* cy) {
                            *cx = xy[2 * i] >> (32 - k);
                            *cy = xy[2 * i + 1] >> (32 - k);
                            return true;
                        });
                    }
                    const auto* f = reinterpret_cast<const float*>(xy.data());
                    return count_cells(k, [&](std::uint64_t i, std::uint64_t* cx, std::uint64_t* cy) {
                        return real_cell(f, i, k, cx, cy);
                    });
                });
            };
            subjects.push_back(s);
        }
    }
    // pmj02-1: the net test at 4^k = 2^(2k) samples (the 2^k x 2^k grid is one of its shapes); the
    // last entry runs the same test on pj-1, which is no net (its failures are information).
    const std::pair<const char*, ppj::DType> net_methods[] = {
        {"cpu-reference", ppj::DType::uint32}, {"cpu", ppj::DType::uint32},     {"cpu", ppj::DType::float32},
        {"vulkan", ppj::DType::uint32},        {"vulkan", ppj::DType::float32}, {"cpu", ppj::DType::uint32}};
    for (const auto& pm : net_methods) {
        const std::string backend = pm.first;
        const ppj::DType dtype = pm.second;
        const bool pmj02 = &pm != &net_methods[std::size(net_methods) - 1];
        Subject s;
        s.name = pmj02 ? "pmj02-1 " + backend + " " + ppj::dtype_name(dtype) + " (net)"
                       : "(net test of pj-1 " + backend + " " + ppj::dtype_name(dtype) + ")";
        s.what = std::string(pmj02 ? "pmj02-1" : "pj-1, not a net") + ", backend " + backend + ", " +
                 ppj::dtype_name(dtype) +
                 " output; elementary intervals of every shape 2^a x 2^(2k-a) not holding exactly one of the first "
                 "4^k samples, summed over the 2k + 1 shapes; interval = top bits (uint32) or floor(x * 2^a) "
                 "(float32)";
        try {
            ppj::backend(backend);
        } catch (const std::exception& e) {
            s.reason = e.what();
        }
        s.run = [&levels_of, backend, dtype, count, pmj02](std::uint64_t seed) {
            const ppj::Request r =
                make_request(count, dtype, ppj::Kernel::automatic, pmj02 ? ppj::Algorithm::pmj02 : ppj::Algorithm::pj1);
            std::vector<std::uint32_t> xy(static_cast<std::size_t>(count) * 2);
            ppj::generate_into(backend, &seed, 1, r, xy.data(), xy.size() * sizeof(std::uint32_t));
            const auto* f = reinterpret_cast<const float*>(xy.data());
            return levels_of([&](std::uint64_t k) {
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
        subjects.push_back(s);
    }
    {
        Subject s;
        s.name = "paper-cpu-pj double";
        s.what = "the published PJ loop, double coordinates, drand48; cell = floor(x * 2^k) in double";
        s.run = [&levels_of, count](std::uint64_t seed) {
            std::vector<double> xy(static_cast<std::size_t>(count) * 2);
            ppj::bench::paper_pj<double>(count, static_cast<long>(seed), xy.data());
            return levels_of([&](std::uint64_t k) {
                return count_cells(k, [&](std::uint64_t i, std::uint64_t* cx, std::uint64_t* cy) {
                    return real_cell(xy.data(), i, k, cx, cy);
                });
            });
        };
        subjects.push_back(s);
    }
    {
        Subject s;
        s.name = "naive float32 PJ";
        s.what =
            "the same loop in float32 (float coordinates, drand48 rounded to float, cell = floor(x * n) in "
            "float), as a GPU texture-based port computes it";
        s.run = [&levels_of, count](std::uint64_t seed) {
            std::vector<float> xy(static_cast<std::size_t>(count) * 2);
            ppj::bench::paper_pj<float>(count, static_cast<long>(seed), xy.data());
            return levels_of([&](std::uint64_t k) {
                return count_cells(k, [&](std::uint64_t i, std::uint64_t* cx, std::uint64_t* cy) {
                    return real_cell(xy.data(), i, k, cx, cy);
                });
            });
        };
        subjects.push_back(s);
    }

    std::printf(
        "Stratification at the prefixes 4^k: cells of the 2^k x 2^k grid not holding exactly one sample\n"
        "(failures = empty + duplicated cells), summed over %llu seeds (seeds %llu..%llu); pmj02-1 (net):\n"
        "elementary intervals of every shape 2^a x 2^(2k-a), summed over the 2k + 1 shapes\n\n",
        static_cast<unsigned long long>(o.seeds), static_cast<unsigned long long>(o.seed),
        static_cast<unsigned long long>(o.seed + o.seeds - 1));
    std::printf("%-36s", "method");
    for (std::uint64_t k = min_level; k <= max_level; ++k) {
        std::printf(" %16s", ("4^" + std::to_string(k) + " fail/dup").c_str());
    }
    std::printf("\n");
    Json list = Json::array();
    bool pj1_failed = false;
    for (const auto& s : subjects) {
        Json js = Json::object();
        js.str("name", s.name).str("what", s.what);
        if (!s.reason.empty()) {
            js.boolean("available", false).str("reason", s.reason);
            list.push(js.text());
            std::printf("%-36s unavailable: %s\n", s.name.c_str(), s.reason.c_str());
            continue;
        }
        std::vector<std::vector<CellCount>> per_seed;
        for (std::uint64_t j = 0; j < o.seeds; ++j) {
            per_seed.push_back(s.run(o.seed + j));
        }
        js.boolean("available", true);
        Json levels = Json::array();
        std::printf("%-36s", s.name.c_str());
        for (std::uint64_t k = min_level; k <= max_level; ++k) {
            const std::size_t li = static_cast<std::size_t>(k - min_level);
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
            levels.push(
                Json::object()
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
            if ((s.name.rfind("pj-1", 0) == 0 || s.name.rfind("pmj02-1", 0) == 0) &&
                (sum.failures() != 0 || sum.outside != 0)) {
                pj1_failed = true;
            }
            const std::string cell = std::to_string(sum.failures()) + "/" + std::to_string(sum.duplicated);
            std::printf(" %16s", cell.c_str());
        }
        std::printf("\n");
        std::fflush(stdout);
        js.add("levels", levels.text());
        list.push(js.text());
    }
    if (!o.json_path.empty()) {
        std::ofstream out(o.json_path);
        out << Json::object()
                   .str("benchmark", "ppj_core_bench --exactness")
                   .str("algorithm", ppj::kAlgorithm)
                   .str("date", utc_now())
                   .add("machine", machine_json())
                   .integer("first_seed", o.seed)
                   .integer("seeds", o.seeds)
                   .add("subjects", list.text())
                   .text()
            << "\n";
        if (!out) {
            std::fprintf(stderr, "ppj_core_bench: cannot write %s\n", o.json_path.c_str());
            return 1;
        }
        std::printf("\nwrote %s\n", o.json_path.c_str());
    }
    if (pj1_failed) {
        std::printf(
            "\nERROR: pj-1 output is not stratified at some prefix 4^k, or pmj02-1 output is not a net; "
            "exit status 3\n");
        return 3;
    }
    return 0;
}

// ---------------------------------------------------------------------------------------------
// Points mode.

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

}  // namespace

int main(int argc, char** argv) {
    try {
        const Options o = parse(argc, argv);
        if (o.mode == "one-time-child") {
            if (o.mode_arg == "backend") {
                return child_backend();
            }
#ifdef PPJ_BENCH_RAW_VULKAN
            if (o.mode_arg == "raw") {
                return child_raw_vulkan();
            }
#endif
            std::printf("error unknown child mode\n");
            return 0;
        }
        if (o.mode == "exactness") {
            return exactness_mode(o);
        }
        if (o.mode == "points") {
            return points_mode(o);
        }
        return time_mode(o);
    } catch (const ppj::InvalidArgument& e) {
        std::fprintf(stderr, "ppj_core_bench: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ppj_core_bench: error: %s\n", e.what());
        return 1;
    }
}
