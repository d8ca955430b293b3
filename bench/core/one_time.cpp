// one_time.cpp - the one-time costs of the Vulkan backend, in child processes (one_time.hpp).
#include "one_time.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "internal.hpp"
#include "json.hpp"
#include "timing.hpp"

extern char** environ;

namespace ppj::bench {

namespace {

using Env = std::map<std::string, std::string>;

// This process's environment with `env` set over it, as execve wants it.
std::vector<std::string> environment_with(const Env& env) {
    std::vector<std::string> strings;
    for (char** e = environ; *e != nullptr; ++e) {
        const std::string entry = *e;
        const auto eq = entry.find('=');
        if (eq != std::string::npos && env.count(entry.substr(0, eq)) != 0) {
            continue;
        }
        strings.push_back(entry);
    }
    for (const auto& kv : env) {
        strings.push_back(kv.first + "=" + kv.second);
    }
    return strings;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
    std::vector<char*> out;
    for (auto& s : strings) {
        out.push_back(s.data());
    }
    out.push_back(nullptr);
    return out;
}

// Reads `fd` until its end or until timeout_s from `start`; false when the time ran out.
bool read_until(int fd, Clock::time_point start, int timeout_s, std::string* out) {
    for (;;) {
        const double left_ms = timeout_s * 1000.0 - ms_since(start);
        if (left_ms <= 0) {
            return false;
        }
        pollfd pfd{fd, POLLIN, 0};
        const int ready = poll(&pfd, 1, static_cast<int>(left_ms));
        if (ready <= 0) {
            if (ready < 0 && errno == EINTR) {
                continue;
            }
            return ready != 0;
        }
        char buf[4096];
        const ssize_t got = read(fd, buf, sizeof buf);
        if (got <= 0) {
            return true;
        }
        out->append(buf, static_cast<std::size_t>(got));
    }
}

// Runs this program with `args` and extra environment; returns its stdout ("" on failure),
// killing it after timeout_s.
std::string run_child(std::vector<std::string> args, const Env& env, int timeout_s, std::string* error) {
    int fds[2];
    if (pipe(fds) != 0) {
        *error = "pipe failed";
        return "";
    }
    std::vector<std::string> env_strings = environment_with(env);
    std::vector<char*> argv_c = pointers(args);
    std::vector<char*> env_c = pointers(env_strings);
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
    const bool timed_out = !read_until(fds[0], Clock::now(), timeout_s, &out);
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

void print_error(const std::exception& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    std::printf("error %s\n", what.c_str());
}

#if defined(PPJ_INTERNAL_VULKAN) && PPJ_INTERNAL_VULKAN
// Instance and device creation alone, by the backend's own context code (context.cpp), timed by
// its own timers: what any Vulkan program pays before its first pipeline.
int child_context() {
    try {
        const ppj::vk::Context context;
        const ppj::VulkanSetupTimes t = ppj::vulkan_setup_times();
        std::printf("instance_ms %.4f\ndevice_ms %.4f\ndevice %s\n", t.instance_ms, t.device_ms,
                    context.name().c_str());
    } catch (const std::exception& e) {
        print_error(e);
    }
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
            const ppj::Request r = ppj::request_of(ppj::Algorithm::pj1, 1024, 0, 0, ppj::DType::uint32, kernels[k]);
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
#if defined(PPJ_INTERNAL_VULKAN) && PPJ_INTERNAL_VULKAN
        const ppj::VulkanSetupTimes t = ppj::vulkan_setup_times();
        std::printf(
            "backend_instance_ms %.4f\nbackend_device_ms %.4f\nbackend_pipelines_ms %.4f\n"
            "backend_first_dispatch_ms %.4f\n",
            t.instance_ms, t.device_ms, t.pipelines_ms, t.first_dispatch_ms);
#endif
    } catch (const std::exception& e) {
        print_error(e);
    }
    return 0;
}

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

// The series of `key` over child runs.
struct Series {
    std::vector<double> values;
    std::string error;
};

// The children's figures, by prefixed key, and the device they named.
struct Children {
    std::map<std::string, Series> series;
    std::string device;
    std::vector<std::string> dirs;

    // A child of `kind` with its caches in `dir`; its figures recorded under `prefix`.
    void run(const std::string& prefix, const std::string& kind, const std::string& dir, int timeout_s) {
        std::string error;
        const Env env = {{"XDG_CACHE_HOME", dir}, {"MESA_SHADER_CACHE_DIR", dir + "/mesa"}};
        const std::string out = run_child({"ppj_core_bench", "--one-time-child", kind}, env, timeout_s, &error);
        if (prefix.empty()) {
            return;  // a run that only fills the cache
        }
        const auto values = parse_lines(out);
        if (!error.empty() || values.count("error") != 0) {
            series[prefix].error = !error.empty() ? error : values.at("error");
            return;
        }
        for (const auto& kv : values) {
            if (kv.first == "device") {
                device = kv.second;
            } else {
                series[prefix + kv.first].values.push_back(std::atof(kv.second.c_str()));
            }
        }
    }

    std::string new_dir() {
        dirs.push_back(fresh_dir());
        return dirs.back();
    }

    ~Children() {
        for (const auto& dir : dirs) {
            std::error_code ec;
            std::filesystem::remove_all(dir, ec);
        }
    }
};

void run_children(Children& children, int repeats, const std::function<void()>& tick) {
#if defined(PPJ_INTERNAL_VULKAN) && PPJ_INTERNAL_VULKAN
    for (int r = 0; r < repeats; ++r) {
        children.run("raw_", "raw", children.new_dir(), 60);
        tick();
    }
#endif
    for (int r = 0; r < repeats; ++r) {
        children.run("cold_", "backend", children.new_dir(), 120);
        tick();
    }
    const std::string warm = children.new_dir();
    children.run("", "backend", warm, 120);  // fills the cache
    for (int r = 0; r < repeats; ++r) {
        children.run("warm_", "backend", warm, 120);
        tick();
    }
}

// The report's lines, from the medians by key.
std::vector<std::string> report_lines(const std::map<std::string, double>& medians) {
    static const std::pair<const char*, const char*> rows[] = {
        {"Vulkan instance creation (the backend's context alone)", "raw_instance_ms"},
        {"Vulkan device creation (the backend's context alone)", "raw_device_ms"},
        {"vulkan backend creation, cold shader cache", "cold_create_ms"},
        {"  of which instance (backend's own timer)", "cold_backend_instance_ms"},
        {"  of which device", "cold_backend_device_ms"},
        {"  of which shader modules + both pipelines, cold", "cold_backend_pipelines_ms"},
        {"  of which first dispatch of each kernel (warm-up), cold", "cold_backend_first_dispatch_ms"},
        {"vulkan backend creation, warm shader cache", "warm_create_ms"},
        {"  of which shader modules + both pipelines, warm", "warm_backend_pipelines_ms"},
        {"  of which first dispatch of each kernel (warm-up), warm", "warm_backend_first_dispatch_ms"},
        {"first level-kernel call (1024 samples), cold", "cold_first_level_ms"},
        {"first index-kernel call (1024 samples), cold", "cold_first_index_ms"},
        {"second level-kernel call (1024 samples)", "cold_second_level_ms"},
        {"first level-kernel call (1024 samples), warm", "warm_first_level_ms"},
        {"first index-kernel call (1024 samples), warm", "warm_first_index_ms"},
    };
    std::vector<std::string> lines;
    for (const auto& [label, key] : rows) {
        if (const auto m = medians.find(key); m != medians.end()) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "  %-58s %9.3f ms", label, m->second);
            lines.push_back(buf);
        }
    }
    return lines;
}

}  // namespace

int one_time_children(int repeats) {
#if defined(PPJ_INTERNAL_VULKAN) && PPJ_INTERNAL_VULKAN
    return 3 * repeats;  // context, cold and warm children
#else
    return 2 * repeats;
#endif
}

OneTime measure_one_time(int repeats, const std::function<void()>& tick) {
    Children children;
    run_children(children, repeats, tick);
    OneTime result;
    Json figures = Json::object();
    std::map<std::string, double> medians;
    std::vector<std::string> errors;
    for (const auto& kv : children.series) {
        if (!kv.second.error.empty()) {
            figures.add(kv.first, Json::object().str("error", kv.second.error).text());
            errors.push_back(kv.first + ": " + kv.second.error);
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
    result.lines = errors;
    for (const auto& line : report_lines(medians)) {
        result.lines.push_back(line);
    }
    result.json = Json::object()
                      .str("method",
                           "child processes of this program; cold: XDG_CACHE_HOME and MESA_SHADER_CACHE_DIR point at a "
                           "new empty directory per run; warm: at one directory filled by an earlier run")
                      .str("device", children.device)
                      .integer("repeats", static_cast<std::uint64_t>(repeats))
                      .add("figures_ms", figures.text())
                      .text();
    return result;
}

int one_time_child(const std::string& kind) {
    if (kind == "backend") {
        return child_backend();
    }
#if defined(PPJ_INTERNAL_VULKAN) && PPJ_INTERNAL_VULKAN
    if (kind == "raw") {
        return child_context();
    }
#endif
    std::printf("error unknown child mode\n");
    return 0;
}

}  // namespace ppj::bench
