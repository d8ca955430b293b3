// test_memory.cpp - memory.hpp, the allocation rule of the Python package and the benchmark:
// alignment by size, and huge pages where the kernel grants them (4 KiB pages where asked).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "memory.hpp"

namespace ppj {
namespace {

std::uintptr_t address(const void* p) {
    return reinterpret_cast<std::uintptr_t>(p);
}

TEST(Memory, AlignmentFollowsTheSize) {
    struct Case {
        std::size_t bytes;
        std::size_t alignment;
    };
    for (const Case c : {Case{0, 64}, Case{100, 64}, Case{65536, 4096}, Case{(4u << 20) - 1, 4096},
                         Case{4u << 20, memory::kHugePage}, Case{(9u << 20) + 5, memory::kHugePage}}) {
        const memory::Block block = memory::allocate(c.bytes);
        ASSERT_NE(block.data, nullptr) << c.bytes;
        EXPECT_EQ(block.alignment, c.alignment) << c.bytes;
        EXPECT_EQ(address(block.data) % c.alignment, 0u) << c.bytes;
        EXPECT_GE(block.size, c.bytes);
        EXPECT_EQ(block.size % c.alignment, 0u) << c.bytes;
        std::memset(block.data, 1, block.size);
        memory::release(block.data);
    }
    const memory::Block small = memory::allocate(8u << 20, memory::Pages::small);
    ASSERT_NE(small.data, nullptr);
    EXPECT_EQ(small.alignment, 4096u);
    EXPECT_FALSE(small.huge_advice);
    memory::release(small.data);
}

TEST(Memory, LargeBuffersGetHugePagesWhereTheKernelGrantsThem) {
    const std::string mode = memory::thp_mode();
    if (mode.empty() || mode == "never") {
        GTEST_SKIP() << "transparent huge pages are off here (/sys/kernel/mm/transparent_hugepage/enabled: '" << mode
                     << "')";
    }
    const std::size_t bytes = 16u << 20;
    const long long fallbacks = memory::vmstat("thp_fault_fallback");
    const memory::Block block = memory::allocate(bytes);
    ASSERT_NE(block.data, nullptr);
    EXPECT_TRUE(block.huge_advice);
    std::memset(block.data, 1, bytes);
    const long long huge = memory::huge_bytes(block.data, bytes);
    const long long fell_back = memory::vmstat("thp_fault_fallback") - fallbacks;
    memory::release(block.data);
    ASSERT_GE(huge, 0) << "/proc/self/smaps cannot be read";
    if (huge < static_cast<long long>(bytes) && fell_back > 0) {
        GTEST_SKIP() << "the kernel had no free 2 MiB pages: " << (huge >> 20) << " of 16 MiB huge, "
                     << "thp_fault_fallback rose by " << fell_back;
    }
    EXPECT_EQ(huge, static_cast<long long>(bytes)) << "mode " << mode;
}

TEST(Memory, SmallPagesWhereAsked) {
    const std::size_t bytes = 16u << 20;
    const memory::Block block = memory::allocate(bytes, memory::Pages::small);
    ASSERT_NE(block.data, nullptr);
    std::memset(block.data, 1, bytes);
    const long long huge = memory::huge_bytes(block.data, bytes);
    memory::release(block.data);
    ASSERT_GE(huge, 0) << "/proc/self/smaps cannot be read";
    EXPECT_EQ(huge, 0);
}

}  // namespace
}  // namespace ppj
