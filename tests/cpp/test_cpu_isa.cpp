// test_cpu_isa.cpp - backend "cpu"'s choice of vector tables: the widest the processor has, in
// each compiler's build (the GCC build and the clang build run this file alike); the first-use
// self-check against the scalar kernels, and its fallback to the next narrower table when a
// table's bits differ (forced by the test hook).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "cpu/cpu_kernels.hpp"
#include "cpu/pmj02_kernels.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

// The processor's feature flags as the kernel reports them (/proc/cpuinfo), independently of the
// library's cpuid checks.
std::set<std::string> cpu_flags() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    std::set<std::string> flags;
    while (std::getline(in, line)) {
        if (line.rfind("flags", 0) == 0 || line.rfind("Features", 0) == 0) {
            std::istringstream words(line.substr(line.find(':') + 1));
            std::string word;
            while (words >> word) {
                flags.insert(word);
            }
            break;
        }
    }
    return flags;
}

std::string compiler() {
#if defined(__clang__)
    return std::string("clang ") + __clang_version__;
#else
    return std::string("gcc ") + __VERSION__;
#endif
}

bool tuned_by_environment() {
    for (const char* name : {"PPJ_CPU_ISA", "PPJ_CPU_SELF_CHECK_CORRUPT"}) {
        const char* value = std::getenv(name);
        if (value != nullptr && *value != '\0') {
            return true;
        }
    }
    return false;
}

TEST(CpuIsa, ThisCompilersBuildChoosesTheWidestTableTheProcessorHas) {
    if (tuned_by_environment()) {
        GTEST_SKIP() << "PPJ_CPU_ISA or PPJ_CPU_SELF_CHECK_CORRUPT is set: the choice is not the widest";
    }
    const std::set<std::string> flags = cpu_flags();
    ASSERT_FALSE(flags.empty()) << "no flags line in /proc/cpuinfo";
    std::string pj1 = "scalar";
    std::string pmj02 = "scalar";
#if defined(__x86_64__)
    if (flags.count("avx512f") != 0) {
        pj1 = "avx512";
    } else if (flags.count("avx2") != 0) {
        pj1 = "avx2";
    }
    if (flags.count("avx512f") != 0 && flags.count("avx512bw") != 0) {
        pmj02 = flags.count("gfni") != 0 ? "avx512+gfni" : "avx512";
    } else if (flags.count("avx2") != 0) {
        pmj02 = "avx2";
    }
#endif
    const cpu::Kernels& best = cpu::best_kernels();
    EXPECT_EQ(best.name, pj1) << compiler();
    EXPECT_EQ(cpu::pmj02_kernels(best.isa).name, pmj02) << compiler();
    EXPECT_NE(backend("cpu").device().find(pj1), std::string::npos) << backend("cpu").device();
}

TEST(CpuIsa, EveryTableThisProcessorRunsPassesTheSelfCheck) {
    for (cpu::Isa isa : {cpu::Isa::scalar, cpu::Isa::avx2, cpu::Isa::avx512}) {
        if (cpu::supported(isa)) {
            EXPECT_TRUE(cpu::self_check(cpu::kernels(isa), false)) << cpu::kernels(isa).name;
        }
    }
}

TEST(CpuIsa, Avx512TablesRunWhereTheProcessorHasThem) {
#if defined(__x86_64__)
    if (!cpu::supported(cpu::Isa::avx512)) {
        GTEST_SKIP() << "this processor has no AVX-512F: the avx512 tables are built (and checked to export no "
                        "code, cpu.WideObjectsExportOnlyTheirTables) but cannot run here; the first-use self-check "
                        "checks them on the machines that have it";
    }
    EXPECT_TRUE(cpu::self_check(cpu::kernels(cpu::Isa::avx512), false));
    EXPECT_STRNE(cpu::pmj02_kernels(cpu::Isa::avx512).name, "scalar");
#else
    GTEST_SKIP() << "not an x86-64 build: there are no AVX-512 tables";
#endif
}

// The widest table, corrupted by the test hook: the self-check catches it, names it, and the next
// narrower table that passes is chosen.
TEST(CpuIsa, ATableThatFailsItsSelfCheckFallsBackToTheNextNarrowerWithAWarning) {
    cpu::Isa widest = cpu::Isa::scalar;
    for (cpu::Isa isa : {cpu::Isa::avx2, cpu::Isa::avx512}) {
        if (cpu::supported(isa)) {
            widest = isa;
        }
    }
    if (widest == cpu::Isa::scalar) {
        GTEST_SKIP() << "this processor runs no vector table: there is nothing narrower to fall back to";
    }
    const cpu::Kernels& wide = cpu::kernels(widest);
    EXPECT_FALSE(cpu::self_check(wide, true)) << wide.name;
    std::string warnings;
    const cpu::Kernels& chosen = cpu::checked_kernels(widest, wide.name, &warnings);
    EXPECT_EQ(static_cast<int>(chosen.isa), static_cast<int>(widest) - 1) << chosen.name;
    EXPECT_NE(warnings.find(std::string(" ") + wide.name + " kernels"), std::string::npos) << warnings;
    EXPECT_NE(warnings.find("self-check"), std::string::npos) << warnings;
    // Unharmed, the same table is chosen without a word.
    warnings.clear();
    EXPECT_EQ(&cpu::checked_kernels(widest, nullptr, &warnings), &wide);
    EXPECT_EQ(warnings, "");
}

// Run by ctest with PPJ_CPU_ISA=avx2 and PPJ_CPU_SELF_CHECK_CORRUPT=avx2 (tests/CMakeLists.txt):
// the process's own first choice falls back to scalar, says so once on stderr, and the backend
// still gives the reference's bits.
TEST(CpuIsaCorrupted, TheProcessFallsBackToScalarAndSaysWhy) {
    const char* corrupt = std::getenv("PPJ_CPU_SELF_CHECK_CORRUPT");
    if (corrupt == nullptr || std::string(corrupt) != "avx2") {
        GTEST_SKIP() << "run by ctest with PPJ_CPU_SELF_CHECK_CORRUPT=avx2 (cpu.SelfCheckFallback)";
    }
    if (!cpu::supported(cpu::Isa::avx2)) {
        GTEST_SKIP() << "this processor has no AVX2: the avx2 table is never chosen here";
    }
    testing::internal::CaptureStderr();
    const cpu::Kernels& chosen = cpu::best_kernels();
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_STREQ(chosen.name, "scalar");
    EXPECT_NE(err.find("ppj: the cpu backend's avx2 kernels"), std::string::npos) << err;
    EXPECT_NE(backend("cpu").device().find("scalar"), std::string::npos) << backend("cpu").device();
    EXPECT_EQ(generate_u32("cpu", 5, 1000, 3, Kernel::automatic),
              generate_u32("cpu-reference", 5, 1000, 3, Kernel::index));
}

}  // namespace
}  // namespace ppj
