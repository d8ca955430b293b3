// options.cpp - the command line of ppj_core_bench (options.hpp).
#include "options.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>

#include "json.hpp"

namespace ppj::bench {

namespace {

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

std::vector<std::string> parse_methods(const std::string& text) {
    std::vector<std::string> methods;
    for (const auto& m : split(text, ',')) {
        if (std::find(all_methods().begin(), all_methods().end(), m) == all_methods().end()) {
            usage_error(
                "--methods must be a comma list of paper-cpu-pj, cpu-reference, cpu, cpu-1t, "
                "cpu-index, vulkan-level, vulkan-index, cpu-reference-pmj02, cpu-pmj02, vulkan-pmj02, "
                "cpu-d4, cpu-pmj02-d4, inline-pj1, inline-pmj02, memset, memset-4k, memset-nt; got '" +
                m + "'");
        }
        methods.push_back(m);
    }
    if (methods.empty()) {
        usage_error("--methods needs at least one method");
    }
    return methods;
}

std::vector<std::uint64_t> parse_counts(const std::string& text) {
    std::vector<std::uint64_t> counts;
    for (const auto& c : split(text, ',')) {
        counts.push_back(parse_uint("--counts", c, 1, std::uint64_t{1} << 26));
    }
    if (counts.empty()) {
        usage_error("--counts needs at least one count");
    }
    return counts;
}

using Flag = std::function<void(Options&)>;
using Valued = std::function<void(Options&, const std::string&)>;

// The options without a value.
const std::map<std::string, Flag>& flags() {
    static const std::map<std::string, Flag> table = {
        {"--quick", [](Options& o) { o.quick = true; }},
        {"--no-e2e", [](Options& o) { o.e2e = false; }},
        {"--no-one-time", [](Options& o) { o.one_time = false; }},
        {"--no-verify", [](Options& o) { o.verify = false; }},
        {"--progress", [](Options& o) { o.progress = true; }},
        {"--exactness", [](Options& o) { o.mode = "exactness"; }},
    };
    return table;
}

// The options with a value, each checked against its range.
const std::map<std::string, Valued>& valued() {
    static const std::map<std::string, Valued> table = {
        {"--runs", [](Options& o, const std::string& v) { o.runs = parse_uint("--runs", v, 1, 1000); }},
        {"--min-level", [](Options& o, const std::string& v) { o.min_level = parse_uint("--min-level", v, 0, 13); }},
        {"--max-level",
         [](Options& o, const std::string& v) {
             o.max_level = parse_uint("--max-level", v, 0, 13);
             o.max_level_given = true;
         }},
        {"--counts", [](Options& o, const std::string& v) { o.counts = parse_counts(v); }},
        {"--dtype", [](Options& o, const std::string& v) { o.dtype = ppj::parse_dtype(v); }},
        {"--methods", [](Options& o, const std::string& v) { o.methods = parse_methods(v); }},
        {"--seed", [](Options& o, const std::string& v) { o.seed = parse_uint("--seed", v, 0, ~std::uint64_t{0}); }},
        {"--seeds", [](Options& o, const std::string& v) { o.seeds = parse_uint("--seeds", v, 1, 4096); }},
        {"--count", [](Options& o, const std::string& v) { o.count = parse_uint("--count", v, 1, 1ULL << 24); }},
        {"--target-ms", [](Options& o, const std::string& v) { o.target_ms = parse_positive("--target-ms", v, 1e3); }},
        {"--json", [](Options& o, const std::string& v) { o.json_path = v; }},
        {"--out", [](Options& o, const std::string& v) { o.out_path = v; }},
        {"--points",
         [](Options& o, const std::string& v) {
             o.mode = "points";
             o.mode_arg = v;
             if (v != "paper-cpu-pj" && v != "naive-float32-pj") {
                 usage_error("--points must be paper-cpu-pj or naive-float32-pj; got '" + v + "'");
             }
         }},
        {"--one-time-child",
         [](Options& o, const std::string& v) {
             o.mode = "one-time-child";
             o.mode_arg = v;
         }},
    };
    return table;
}

void finish_exactness(Options& o) {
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
}

void finish_points(Options& o) {
    if (o.count == 0) {
        usage_error("--points needs --count N (1..16777216)");
    }
    if (o.seeds == 0) {
        o.seeds = 1;
    }
}

void finish_time(Options& o) {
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

}  // namespace

const std::vector<std::string>& all_methods() {
    static const std::vector<std::string> names = {
        "paper-cpu-pj", "cpu-reference",       "cpu",       "cpu-1t",       "cpu-index", "vulkan-level",
        "vulkan-index", "cpu-reference-pmj02", "cpu-pmj02", "vulkan-pmj02", "cpu-d4",    "cpu-pmj02-d4",
        "inline-pj1",   "inline-pmj02",        "memset",    "memset-4k",    "memset-nt"};
    return names;
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(kHelp, stdout);
            std::exit(0);
        }
        if (const auto flag = flags().find(a); flag != flags().end()) {
            flag->second(o);
        } else if (const auto option = valued().find(a); option != valued().end()) {
            if (i + 1 >= argc) {
                usage_error(a + " needs a value");
            }
            option->second(o, argv[++i]);
        } else {
            usage_error("unknown argument '" + a + "'");
        }
    }
    if (o.mode == "exactness") {
        finish_exactness(o);
    } else if (o.mode == "points") {
        finish_points(o);
    } else {
        finish_time(o);
    }
    return o;
}

}  // namespace ppj::bench
