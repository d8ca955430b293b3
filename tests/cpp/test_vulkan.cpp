// test_vulkan.cpp - the Vulkan backend on the real driver (lavapipe here): device choice, the
// validation layer, requests past the device's limits (4^13 samples, chunk boundaries, large
// batches) and the overrides of PPJ_VULKAN_DEVICE. The parameterised cases of
// test_backends.cpp cover the sequence itself on both Vulkan kernels.
//
// Every test process that ran Vulkan work fails at exit when the validation layer (or the
// loader) reported a warning or an error (ValidationSilence below), so the Vulkan cases of
// test_backends.cpp, which share this executable, are checked too.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <vulkan/vulkan.h>

#include "backends.hpp"
#include "test_util.hpp"
#include "validation.hpp"
#include "vulkan/context.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;

// Sets an environment variable for the life of the object, restoring the old value after.
class ScopedEnv {
  public:
    ScopedEnv(const char* name, const char* value) : name_(name) {
        const char* old = std::getenv(name);
        had_ = old != nullptr;
        if (had_) {
            old_ = old;
        }
        setenv(name, value, 1);
    }
    ~ScopedEnv() {
        if (had_) {
            setenv(name_, old_.c_str(), 1);
        } else {
            unsetenv(name_);
        }
    }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

  private:
    const char* name_;
    bool had_ = false;
    std::string old_;
};

std::string error_of(void (*f)()) {
    try {
        f();
    } catch (const BackendUnavailable& e) {
        return e.what();
    }
    return "";
}

#if defined(PPJ_TEST_ENVIRONMENTS)

// Built into their own executable, which ctest runs once per test with the environment it names.

// VK_ICD_FILENAMES=/nonexistent: the loader finds no driver, and every way to the Vulkan backend
// says so without crashing.
TEST(VulkanNoDriver, IsUnavailableWithAClearMessage) {
    const char* icd = std::getenv("VK_ICD_FILENAMES");
    ASSERT_TRUE(icd != nullptr && std::strcmp(icd, "/nonexistent") == 0)
        << "run this test with VK_ICD_FILENAMES=/nonexistent (tests/CMakeLists.txt does)";
    const std::string message = error_of([] { (void)make_vulkan_backend(); });
    EXPECT_NE(message.find("no Vulkan driver"), std::string::npos) << message;
    EXPECT_THROW(backend("vulkan"), BackendUnavailable);
    EXPECT_THROW(generate_u32("vulkan", 0, 16), BackendUnavailable);
    bool listed = false;
    for (const BackendInfo& info : backends()) {
        if (info.name == "vulkan") {
            listed = true;
            EXPECT_FALSE(info.available);
            EXPECT_NE(info.reason.find("no Vulkan driver"), std::string::npos) << info.reason;
        }
    }
    EXPECT_TRUE(listed);
    // `auto` still serves, from the CPU.
    EXPECT_EQ(generate_u32("auto", 5, 1 << 20), generate_u32("cpu", 5, 1 << 20));
}

// PPJ_VULKAN_LOADER names a library that is not there (as libvulkan.so.1 is missing where no
// loader is installed): the core does not link the loader, so the process starts, the backend
// is unavailable and says which library it could not open, and the CPU serves.
TEST(VulkanNoLoader, IsUnavailableAndNamesTheLibrary) {
    const char* loader = std::getenv("PPJ_VULKAN_LOADER");
    ASSERT_TRUE(loader != nullptr && std::strcmp(loader, "libppj-absent-loader.so.1") == 0)
        << "run this test with PPJ_VULKAN_LOADER=libppj-absent-loader.so.1 (tests/CMakeLists.txt does)";
    const std::string message = error_of([] { (void)make_vulkan_backend(); });
    EXPECT_NE(message.find("libppj-absent-loader.so.1 not found"), std::string::npos) << message;
    EXPECT_NE(message.find("libvulkan1"), std::string::npos) << message;
    // The same reason on the second try (the loader is looked for once per process).
    EXPECT_EQ(error_of([] { (void)make_vulkan_backend(); }), message);
    EXPECT_THROW(backend("vulkan"), BackendUnavailable);
    bool listed = false;
    for (const BackendInfo& info : backends()) {
        if (info.name == "vulkan") {
            listed = true;
            EXPECT_FALSE(info.available);
            EXPECT_NE(info.reason.find(message), std::string::npos) << info.reason;
        }
    }
    EXPECT_TRUE(listed);
    EXPECT_EQ(generate_u32("auto", 5, 1 << 20), generate_u32("cpu", 5, 1 << 20));
}

// PPJ_VULKAN_LOADER names a library that opens but is no Vulkan loader (libm).
TEST(VulkanNotALoader, IsUnavailableWithAClearMessage) {
    const char* loader = std::getenv("PPJ_VULKAN_LOADER");
    ASSERT_TRUE(loader != nullptr && std::strcmp(loader, "libm.so.6") == 0)
        << "run this test with PPJ_VULKAN_LOADER=libm.so.6 (tests/CMakeLists.txt does)";
    const std::string message = error_of([] { (void)make_vulkan_backend(); });
    EXPECT_NE(message.find("libm.so.6 has no vkGetInstanceProcAddr"), std::string::npos) << message;
    EXPECT_THROW(generate_u32("vulkan", 0, 16), BackendUnavailable);
}

// VK_LAYER_PATH=/nonexistent with PPJ_VULKAN_VALIDATION=1: validation is asked for but the layer
// cannot be found, so the backend refuses to run rather than run unchecked.
TEST(VulkanMissingLayer, ValidationAskedForButMissingIsUnavailable) {
    const char* layers = std::getenv("VK_LAYER_PATH");
    const char* flag = std::getenv("PPJ_VULKAN_VALIDATION");
    ASSERT_TRUE(layers != nullptr && std::strcmp(layers, "/nonexistent") == 0 && flag != nullptr &&
                std::strcmp(flag, "1") == 0)
        << "run this test with VK_LAYER_PATH=/nonexistent PPJ_VULKAN_VALIDATION=1 (tests/CMakeLists.txt does)";
    const std::string message = error_of([] { (void)make_vulkan_backend(); });
    EXPECT_NE(message.find("VK_LAYER_KHRONOS_validation"), std::string::npos) << message;
    EXPECT_THROW(backend("vulkan"), BackendUnavailable);
}

#else

class ValidationSilence : public testing::Environment {
  public:
    void TearDown() override {
        EXPECT_EQ(vulkan_validation_messages(), 0u) << "last validation message: " << vulkan_validation_last_message();
    }
};

const auto* const kValidationSilence = testing::AddGlobalTestEnvironment(new ValidationSilence);

std::vector<std::uint32_t> vulkan(std::uint64_t seed, std::uint64_t count, std::uint64_t offset, Kernel kernel) {
    return generate_u32("vulkan", seed, count, offset, kernel);
}

// Index of the first differing uint32, or -1.
long long first_difference(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
    if (a.size() != b.size()) {
        return 0;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i] != b[i]) {
            return static_cast<long long>(i);
        }
    }
    return -1;
}

class Vulkan : public testing::Test {
  protected:
    void TearDown() override {
        EXPECT_EQ(vulkan_validation_messages(), 0u) << "last validation message: " << vulkan_validation_last_message();
    }
};

TEST_F(Vulkan, RunsOnLavapipeWithTheValidationLayer) {
    Backend& b = backend("vulkan");
    EXPECT_STREQ(b.name(), "vulkan");
    // This machine has no GPU: the only device is Mesa's lavapipe, a CPU-type device.
    EXPECT_NE(b.device().find("llvmpipe"), std::string::npos) << b.device();
    auto* v = dynamic_cast<VulkanBackend*>(&b);
    ASSERT_NE(v, nullptr);
    EXPECT_TRUE(v->is_cpu_device());
    // tests/CMakeLists.txt sets PPJ_VULKAN_VALIDATION=1 for every test.
    const char* flag = std::getenv("PPJ_VULKAN_VALIDATION");
    ASSERT_TRUE(flag != nullptr && std::strcmp(flag, "1") == 0) << "the tests must run with PPJ_VULKAN_VALIDATION=1";
    EXPECT_TRUE(vulkan_validation_enabled());
    const VulkanSetupTimes t = vulkan_setup_times();
    EXPECT_GT(t.instance_ms, 0.0);
    EXPECT_GT(t.pipelines_ms, 0.0);
}

// The backend's device is the best-ranked of those the loader lists (discrete > integrated >
// virtual > CPU), found here with the plain Vulkan API.
TEST_F(Vulkan, ChoosesTheBestRankedDevice) {
    VkApplicationInfo app{};
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    info.pApplicationInfo = &app;
    VkInstance instance = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreateInstance(&info, nullptr, &instance), VK_SUCCESS);
    std::uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance, &n, devices.data());
    std::string best;
    int best_rank = -1;
    for (VkPhysicalDevice d : devices) {
        VkPhysicalDeviceProperties properties{};
        vkGetPhysicalDeviceProperties(d, &properties);
        if (vk::device_rank(properties.deviceType) > best_rank) {
            best_rank = vk::device_rank(properties.deviceType);
            best = properties.deviceName;
        }
    }
    vkDestroyInstance(instance, nullptr);
    ASSERT_GE(n, 1u);
    EXPECT_EQ(backend("vulkan").device(), best);
}

TEST_F(Vulkan, VariedWorkloadLeavesNoValidationMessages) {
    const std::vector<std::uint64_t> seeds = {0, kMaxSeed, 42};
    for (Kernel kernel : {Kernel::automatic, Kernel::level, Kernel::index}) {
        for (DType dtype : {DType::uint32, DType::float32, DType::float64}) {
            for (auto [offset, count] :
                 {std::pair<std::uint64_t, std::uint64_t>{0, 1}, {0, 2}, {0, 4097}, {5, 300}, {kIndexSpace - 70, 70}}) {
                Request request;
                request.count = count;
                request.offset = offset;
                request.dtype = dtype;
                request.kernel = kernel;
                std::vector<unsigned char> got(output_bytes(request, seeds.size()));
                std::vector<unsigned char> want(got.size());
                generate_into("vulkan", seeds.data(), seeds.size(), request, got.data(), got.size());
                generate_into("cpu", seeds.data(), seeds.size(), request, want.data(), want.size());
                EXPECT_EQ(got, want) << kernel_name(kernel) << " " << dtype_name(dtype) << " offset " << offset
                                     << " count " << count;
            }
        }
    }
    EXPECT_EQ(vulkan_validation_messages(), 0u) << vulkan_validation_last_message();
}

// 4^13 = 67,108,864 samples (512 MiB, four times lavapipe's maxStorageBufferRange) in one
// call: one sample in every cell of the 8192 x 8192 grid, and the cpu backend's bits.
TEST_F(Vulkan, Largest4To13OnBothKernelsIsStratifiedAndEqualsCpu) {
    const std::uint64_t count = std::uint64_t{1} << 26;
    const auto cpu = generate_u32("cpu", kMaxSeed, count);
    for (Kernel kernel : {Kernel::level, Kernel::index}) {
        const auto got = vulkan(kMaxSeed, count, 0, kernel);
        ASSERT_EQ(got.size(), 2 * count);
        EXPECT_EQ(test::stratification_failures(got.data(), count, 13), 0u) << kernel_name(kernel);
        EXPECT_EQ(test::stratification_failures(got.data(), count / 4, 12), 0u) << kernel_name(kernel);
        EXPECT_EQ(first_difference(got, cpu), -1) << kernel_name(kernel);
    }
}

// lavapipe's chunk is 2^24 samples: prefixes and windows whose output crosses one.
TEST_F(Vulkan, RequestsAcrossTheChunkBoundaryEqualCpu) {
    const std::uint64_t chunk = std::uint64_t{1} << 24;
    const std::uint64_t seed = 0x0123456789abcdefull;
    {
        const std::uint64_t count = chunk + 1000;
        const auto cpu = generate_u32("cpu", seed, count);
        EXPECT_EQ(first_difference(vulkan(seed, count, 0, Kernel::level), cpu), -1);
        EXPECT_EQ(first_difference(vulkan(seed, count, 0, Kernel::index), cpu), -1);
    }
    for (auto [offset, count] :
         {std::pair<std::uint64_t, std::uint64_t>{chunk - 3000, chunk + 7000}, {kIndexSpace - chunk - 5, chunk + 5}}) {
        const auto cpu = generate_u32("cpu", seed, count, offset);
        EXPECT_EQ(first_difference(vulkan(seed, count, offset, Kernel::index), cpu), -1) << offset;
        EXPECT_EQ(first_difference(vulkan(seed, count, offset, Kernel::level), cpu), -1) << offset;
    }
}

// Batches whose rows fill more than one chunk, and more seeds than one grid row holds.
TEST_F(Vulkan, LargeBatchesEqualOneCallPerSeed) {
    struct Shape {
        std::size_t seeds;
        std::uint64_t count;
        std::uint64_t offset;
    };
    // 5 x (4^11 + 3): three seeds per 2^24-sample chunk; 2 x (2^24 + 5): two chunks per seed;
    // 70,000 x 16: more seeds than maxComputeWorkGroupCount[1].
    for (const Shape shape : {Shape{5, (std::uint64_t{1} << 22) + 3, 0}, Shape{2, (std::uint64_t{1} << 24) + 5, 0},
                              Shape{70000, 16, 0}, Shape{70000, 16, 1000}}) {
        std::vector<std::uint64_t> seeds(shape.seeds);
        for (std::size_t j = 0; j < seeds.size(); ++j) {
            seeds[j] = 0x9e3779b97f4a7c15ull * (j + 1);
        }
        for (Kernel kernel : {Kernel::level, Kernel::index}) {
            Request request;
            request.count = shape.count;
            request.offset = shape.offset;
            request.dtype = DType::uint32;
            request.kernel = kernel;
            std::vector<std::uint32_t> got(shape.seeds * shape.count * 2);
            generate_into("vulkan", seeds.data(), seeds.size(), request, got.data(), got.size() * 4);
            std::vector<std::uint32_t> want(got.size());
            generate_into("cpu", seeds.data(), seeds.size(), request, want.data(), want.size() * 4);
            EXPECT_EQ(first_difference(got, want), -1)
                << kernel_name(kernel) << " " << shape.seeds << " x " << shape.count << " offset " << shape.offset;
        }
    }
}

// lavapipe imports the caller's memory (VK_EXT_external_memory_host) and the shader writes the
// rows in place: page-aligned rows, and (a CPU-type device) rows inside the pages around them,
// as a malloc'd buffer has them; the bytes beside the rows stay untouched. Rows at an offset the
// device cannot bind (8 bytes past a 16-byte boundary) go through pooled buffers instead.
TEST_F(Vulkan, DirectWritesIntoCallerMemoryEqualCpu) {
    (void)backend("vulkan");  // made (and warmed up) before the counter is read
    struct Freer {
        void operator()(void* p) const { std::free(p); }
    };
    struct Shape {
        std::size_t seeds;
        std::uint64_t count;
        std::uint64_t offset;
    };
    for (const Shape shape :
         {Shape{1, 1u << 22, 0}, Shape{1, (1u << 24) + 513, 0}, Shape{3, 4097, 0}, Shape{2, 1u << 20, 12345}}) {
        std::vector<std::uint64_t> seeds(shape.seeds);
        for (std::size_t j = 0; j < seeds.size(); ++j) {
            seeds[j] = 1000 + j;
        }
        for (DType dtype : {DType::uint32, DType::float32}) {
            for (Kernel kernel : {Kernel::level, Kernel::index}) {
                if (kernel == Kernel::index && shape.count > (1u << 22)) {
                    continue;  // the chunk-crossing shape on the level kernel only: keeps the test short
                }
                Request request;
                request.count = shape.count;
                request.offset = shape.offset;
                request.dtype = dtype;
                request.kernel = kernel;
                const std::size_t bytes = output_bytes(request, seeds.size());
                std::vector<unsigned char> want(bytes);
                generate_into("cpu", seeds.data(), seeds.size(), request, want.data(), bytes);
                for (std::size_t shift : {0, 16, 8}) {
                    std::unique_ptr<unsigned char, Freer> page(
                        static_cast<unsigned char*>(std::aligned_alloc(4096, bytes + 8192)));
                    ASSERT_NE(page.get(), nullptr);
                    std::memset(page.get(), 0xAB, bytes + 8192);
                    unsigned char* out = page.get() + shift;
                    const std::size_t before = vulkan_direct_writes();
                    generate_into("vulkan", seeds.data(), seeds.size(), request, out, bytes);
                    const bool direct = vulkan_direct_writes() == before + 1;
                    EXPECT_EQ(direct, shift != 8) << "shift " << shift << " " << shape.seeds << " x " << shape.count
                                                  << " " << dtype_name(dtype) << " " << kernel_name(kernel);
                    EXPECT_EQ(std::memcmp(out, want.data(), bytes), 0)
                        << dtype_name(dtype) << " " << kernel_name(kernel) << " " << shape.seeds << " x " << shape.count
                        << " shift " << shift;
                    std::size_t touched = 0;
                    for (std::size_t i = 0; i < shift; ++i) {
                        touched += page.get()[i] != 0xAB;
                    }
                    for (std::size_t i = shift + bytes; i < bytes + 8192; ++i) {
                        touched += page.get()[i] != 0xAB;
                    }
                    EXPECT_EQ(touched, 0u) << "bytes beside the rows were written, shift " << shift;
                }
            }
        }
    }
}

// generate() from several threads at once on the one backend.
TEST_F(Vulkan, ConcurrentCallsEqualCpu) {
    std::vector<std::vector<std::uint32_t> > got(6);
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < got.size(); ++t) {
        threads.emplace_back([&got, t] {
            for (int repeat = 0; repeat < 5; ++repeat) {
                got[t] = generate_u32("vulkan", t, 50000 + 1000 * t, t % 2 == 0 ? 0 : 77,
                                      t % 3 == 0 ? Kernel::index : Kernel::level);
            }
        });
    }
    for (std::thread& th : threads) {
        th.join();
    }
    for (std::size_t t = 0; t < got.size(); ++t) {
        EXPECT_EQ(got[t], generate_u32("cpu", t, 50000 + 1000 * t, t % 2 == 0 ? 0 : 77)) << t;
    }
}

TEST_F(Vulkan, DeviceOverrideByIndexAndName) {
    for (const char* value : {"0", "LLVMPIPE", "llvm"}) {
        ScopedEnv env("PPJ_VULKAN_DEVICE", value);
        std::unique_ptr<VulkanBackend> v = make_vulkan_backend();
        EXPECT_NE(v->device().find("llvmpipe"), std::string::npos) << value;
        std::vector<std::uint32_t> xy(2 * 100);
        Request request;
        request.count = 100;
        const std::uint64_t seed = 3;
        v->generate(&seed, 1, request, xy.data());
        request.dtype = DType::uint32;
        v->generate(&seed, 1, request, xy.data());
        EXPECT_EQ(xy, generate_u32("cpu", 3, 100)) << value;
    }
}

TEST_F(Vulkan, BogusDeviceOverrideIsUnavailableAndNamesTheDevices) {
    for (const char* value : {"no-such-gpu", "7"}) {
        ScopedEnv env("PPJ_VULKAN_DEVICE", value);
        const std::string message = error_of([] { (void)make_vulkan_backend(); });
        EXPECT_NE(message.find("PPJ_VULKAN_DEVICE"), std::string::npos) << message;
        EXPECT_NE(message.find(value), std::string::npos) << message;
        EXPECT_NE(message.find("llvmpipe"), std::string::npos) << message;
    }
}

#endif  // PPJ_TEST_ENVIRONMENTS

}  // namespace
}  // namespace ppj
