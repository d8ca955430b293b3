// registry.cpp - backend names, argument checks, and the `auto` choice.
#include <algorithm>
#include <array>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <string>

#include "backends.hpp"
#include "environment.hpp"

namespace ppj {

const char* dtype_name(DType dtype) noexcept {
    switch (dtype) {
        case DType::uint32:
            return "uint32";
        case DType::float32:
            return "float32";
        case DType::float64:
            return "float64";
    }
    return "?";
}

DType parse_dtype(std::string_view name) {
    for (DType d : kDTypes) {
        if (name == dtype_name(d)) {
            return d;
        }
    }
    throw InvalidArgument("dtype must be one of float32, float64, uint32; got '" + std::string(name) + "'");
}

std::size_t dtype_size(DType dtype) noexcept {
    return dtype == DType::float64 ? 8 : 4;
}

const char* algorithm_name(Algorithm algorithm) noexcept {
    switch (algorithm) {
        case Algorithm::pj1:
            return "pj-1";
        case Algorithm::pmj02:
            return "pmj02-1";
        case Algorithm::sobol1:
            return "sobol-1";
    }
    return "?";
}

Algorithm parse_algorithm(std::string_view name) {
    std::string allowed;
    for (Algorithm a : kAlgorithms) {
        if (name == algorithm_name(a)) {
            return a;
        }
        allowed += (allowed.empty() ? "" : ", ") + std::string(algorithm_name(a));
    }
    throw InvalidArgument("algorithm must be one of " + allowed + "; got '" + std::string(name) + "'");
}

std::uint32_t check_dimensions(long long dimensions) {
    if (dimensions < 1 || dimensions > static_cast<long long>(kMaxDimensions)) {
        throw InvalidArgument("dimensions must be in 1.." + std::to_string(kMaxDimensions) + "; got " +
                              std::to_string(dimensions));
    }
    return static_cast<std::uint32_t>(dimensions);
}

const char* kernel_name(Kernel kernel) noexcept {
    switch (kernel) {
        case Kernel::automatic:
            return "auto";
        case Kernel::level:
            return "level";
        case Kernel::index:
            return "index";
    }
    return "?";
}

std::size_t output_bytes(const Request& request, std::size_t seed_count) {
    // count <= 2^32 and pairs <= 64 (validate): no overflow. Larger pairs, unvalidated, are clamped
    // so the product cannot wrap either.
    const std::uint64_t pairs = std::min<std::uint64_t>(pairs_of(request), kMaxDimensions + 1);
    const std::uint64_t per_seed = std::min(request.count, kIndexSpace + 1) * pairs * 2 * dtype_size(request.dtype);
    if (seed_count != 0 && per_seed > std::numeric_limits<std::size_t>::max() / seed_count) {
        throw InvalidArgument("output of " + std::to_string(seed_count) + " seeds x " + std::to_string(request.count) +
                              " samples does not fit in memory addresses");
    }
    return static_cast<std::size_t>(per_seed) * seed_count;
}

void validate(const Request& request, std::size_t seed_count) {
    if (request.count > kIndexSpace) {
        throw InvalidArgument("count must be in 0..4294967296 (2^32); got " + std::to_string(request.count));
    }
    if (request.offset > kIndexSpace - request.count) {
        throw InvalidArgument("offset + count must be at most 4294967296 (2^32), the index space; got offset " +
                              std::to_string(request.offset) + " + count " + std::to_string(request.count));
    }
    if (request.dimensions > kMaxDimensions) {
        throw InvalidArgument("dimensions must be in 1.." + std::to_string(kMaxDimensions) + "; got " +
                              std::to_string(request.dimensions));
    }
    if (request.algorithm != Algorithm::pj1 && request.algorithm != Algorithm::pmj02 &&
        request.algorithm != Algorithm::sobol1) {
        throw InvalidArgument("algorithm must be one of pj-1, pmj02-1, sobol-1; got the value " +
                              std::to_string(static_cast<int>(request.algorithm)));
    }
    (void)output_bytes(request, seed_count);
}

namespace {

// The `auto` rule. A request of S = count x seeds samples goes to `vulkan` only when
//   S >= gpu_min_samples()  and  the Vulkan device is not a CPU-type device;
// everything else goes to `cpu`.
// - A CPU-type device (Mesa lavapipe/llvmpipe) runs the shader on the same cores as `cpu`, with
//   scalarised memory access: at 4^11 samples it takes several times as long as `cpu`, and
//   it also costs instance, device and pipeline set-up. So it is never chosen.
// - On a discrete GPU a request has fixed costs that `cpu` does not have (a submit and wait
//   round trip of tens of microseconds, the read-back of 8 bytes per sample over the bus), while
//   `cpu` makes about one sample per nanosecond per core with AVX-512 and answers 1024 samples
//   in about a microsecond without waking a thread. The seed paper's Table 1 puts the crossover
//   of its GPU method against a sequential CPU loop near 65K samples; against the vectorised,
//   multi-threaded `cpu` it is higher, so the default is 2^18 = 262,144 samples (about 0.25 ms
//   of `cpu` on two cores). Small requests thus never wait on a GPU.
// The Vulkan backend (instance, device, pipelines, warm-up dispatches) is made once per process,
// by the first of: backend("vulkan"), backends() or auto's device() (both describe every
// backend), or an `auto` request of at least gpu_min_samples(). `ppj serve` calls backends() at
// start, so a server opens the device then; a library caller who asks only for small `auto` or
// `cpu` work never opens it.
// PPJ_AUTO_GPU_MIN_SAMPLES (a decimal number) sets the crossover where it has been measured
// on the machine at hand; an unusable value is reported on stderr and the default kept.
std::uint64_t gpu_min_samples() {
    static const std::uint64_t value =
        env_number("PPJ_AUTO_GPU_MIN_SAMPLES", 0, kIndexSpace).value_or(std::uint64_t{1} << 18);
    return value;
}

// One slot per concrete backend: made on first use; a failure to make it is kept, so later
// calls fail the same way without trying again.
struct Slot {
    std::once_flag once;
    std::unique_ptr<Backend> backend;
    std::string reason;
};

class Registry {
  public:
    static Registry& instance() {
        static Registry registry;
        return registry;
    }

    Backend* try_get(std::size_t index, std::string* reason) {
        Slot& slot = slots_[index];
        std::call_once(slot.once, [&] {
            try {
                switch (index) {
                    case 0:
                        slot.backend = make_reference_backend();
                        break;
                    case 1:
                        slot.backend = make_cpu_backend();
                        break;
                    default:
                        slot.backend = make_vulkan_backend();
                        break;
                }
            } catch (const std::exception& e) {
                slot.reason = e.what();
            }
        });
        if (!slot.backend && reason != nullptr) {
            *reason = slot.reason;
        }
        return slot.backend.get();
    }

    VulkanBackend* vulkan() { return static_cast<VulkanBackend*>(try_get(2, nullptr)); }

  private:
    std::array<Slot, 3> slots_;
};

class AutoBackend final : public Backend {
  public:
    const char* name() const noexcept override { return "auto"; }
    std::string device() const override {
        Backend& big = choose(std::numeric_limits<std::uint64_t>::max());
        Backend& small = choose(0);
        if (&big == &small) {
            return std::string(small.name()) + ": " + small.device();
        }
        return std::string(small.name()) + " below " + std::to_string(gpu_min_samples()) + " samples, else " +
               big.name() + ": " + big.device();
    }
    void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) override {
        choose(work_of(request, seed_count)).generate(seeds, seed_count, request, out);
    }

    // Pairs made: the size the choice goes by.
    static std::uint64_t work_of(const Request& request, std::size_t seed_count) {
        return request.count * seed_count * pairs_of(request);
    }

    static Backend& choose(std::uint64_t samples) {
        Registry& registry = Registry::instance();
        if (samples >= gpu_min_samples()) {
            VulkanBackend* vulkan = registry.vulkan();
            if (vulkan != nullptr && !vulkan->is_cpu_device()) {
                return *vulkan;
            }
        }
        return *registry.try_get(1, nullptr);
    }
};

}  // namespace

const std::vector<std::string>& backend_names() {
    static const std::vector<std::string> names = {"cpu-reference", "cpu", "vulkan", "auto"};
    return names;
}

Backend& backend(std::string_view name) {
    static AutoBackend automatic;
    if (name == "auto") {
        return automatic;
    }
    const auto& names = backend_names();
    for (std::size_t i = 0; i < 3; ++i) {
        if (name == names[i]) {
            std::string reason;
            Backend* b = Registry::instance().try_get(i, &reason);
            if (b == nullptr) {
                throw BackendUnavailable("backend '" + std::string(name) + "' is not available: " + reason);
            }
            return *b;
        }
    }
    throw InvalidArgument("backend must be one of cpu-reference, cpu, vulkan, auto; got '" + std::string(name) + "'");
}

Backend& resolve(std::string_view name, const Request& request, std::size_t seed_count) {
    if (name == "auto") {
        return AutoBackend::choose(AutoBackend::work_of(request, seed_count));
    }
    return backend(name);
}

std::vector<BackendInfo> backends() {
    std::vector<BackendInfo> infos;
    for (const auto& name : backend_names()) {
        BackendInfo info;
        info.name = name;
        try {
            Backend& b = backend(name);
            info.available = true;
            info.device = b.device();
        } catch (const std::exception& e) {
            info.reason = e.what();
        }
        infos.push_back(std::move(info));
    }
    return infos;
}

void generate_into(std::string_view backend_name, const std::uint64_t* seeds, std::size_t seed_count,
                   const Request& request, void* out, std::size_t out_bytes) {
    validate(request, seed_count);
    const std::size_t needed = output_bytes(request, seed_count);
    if (out_bytes != needed) {
        throw InvalidArgument("output buffer must hold " + std::to_string(needed) + " bytes; got " +
                              std::to_string(out_bytes));
    }
    Backend& b = resolve(backend_name, request, seed_count);
    if (needed == 0) {
        return;
    }
    b.generate(seeds, seed_count, request, out);
}

std::vector<std::uint32_t> generate_u32(std::string_view backend_name, std::uint64_t seed, std::uint64_t count,
                                        std::uint64_t offset, Kernel kernel) {
    Request request;
    request.count = count;
    request.offset = offset;
    request.dtype = DType::uint32;
    request.kernel = kernel;
    return generate_u32(backend_name, seed, request);
}

std::vector<std::uint32_t> generate_u32(std::string_view backend_name, std::uint64_t seed, const Request& request) {
    Request raw = request;
    raw.dtype = DType::uint32;
    validate(raw, 1);
    std::vector<std::uint32_t> xy(output_bytes(raw, 1) / sizeof(std::uint32_t));
    generate_into(backend_name, &seed, 1, raw, xy.data(), xy.size() * sizeof(std::uint32_t));
    return xy;
}

}  // namespace ppj
