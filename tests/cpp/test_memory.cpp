// test_memory.cpp - memory.hpp, the allocation rule of the Python package and the benchmark:
// alignment by size, huge pages where the kernel grants them (4 KiB pages where asked), and the
// spare blocks kept for reuse (best fit within twice the request, bounded, oldest out first).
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

constexpr std::size_t kMiB = std::size_t{1} << 20;

memory::Block huge_block(std::size_t bytes) {
    const memory::Block block = memory::allocate(bytes);
    EXPECT_NE(block.data, nullptr);
    EXPECT_EQ(block.alignment, memory::kHugePage);
    return block;
}

TEST(Spares, AKeptBlockServesTheNextRequestOfACloseSize) {
    memory::Spares spares(64 * kMiB);
    EXPECT_EQ(spares.take(8 * kMiB).data, nullptr);
    const memory::Block eight = huge_block(8 * kMiB);
    const memory::Block twelve = huge_block(12 * kMiB);
    const memory::Block sixteen = huge_block(16 * kMiB);
    spares.keep(sixteen);
    spares.keep(twelve);
    spares.keep(eight);
    EXPECT_EQ(spares.count(), 3u);
    EXPECT_EQ(spares.bytes(), 36 * kMiB);
    // The smallest block that fits, not the first kept; none above twice the request.
    EXPECT_EQ(spares.take(7 * kMiB).data, eight.data);
    EXPECT_EQ(spares.take(7 * kMiB).data, twelve.data);
    EXPECT_EQ(spares.take(7 * kMiB).data, nullptr);  // 16 MiB is more than twice 7 MiB
    EXPECT_EQ(spares.take(17 * kMiB).data, nullptr);
    const memory::Block again = spares.take(16 * kMiB);
    EXPECT_EQ(again.data, sixteen.data);
    EXPECT_EQ(again.size, sixteen.size);
    EXPECT_EQ(spares.count(), 0u);
    EXPECT_EQ(spares.bytes(), 0u);
    memory::release(eight.data);
    memory::release(twelve.data);
    memory::release(again.data);
}

TEST(Spares, TheLimitHoldsAndTheOldestGoesFirst) {
    memory::Spares spares(20 * kMiB);
    const memory::Block a = huge_block(8 * kMiB);
    const memory::Block b = huge_block(8 * kMiB);
    const memory::Block c = huge_block(8 * kMiB);
    spares.keep(a);
    spares.keep(b);
    spares.keep(c);  // 24 MiB would pass the limit: a is freed
    EXPECT_EQ(spares.count(), 2u);
    EXPECT_EQ(spares.bytes(), 16 * kMiB);
    spares.keep(huge_block(32 * kMiB));  // larger than the limit: freed at once
    EXPECT_EQ(spares.bytes(), 16 * kMiB);
    const void* first = spares.take(8 * kMiB).data;
    const void* second = spares.take(8 * kMiB).data;
    EXPECT_TRUE((first == b.data && second == c.data) || (first == c.data && second == b.data));
    memory::release(b.data);
    memory::release(c.data);
}

TEST(Spares, OnlyHugePageBlocksAreKeptAndALimitOfZeroKeepsNone) {
    memory::Spares spares(64 * kMiB);
    memory::recycle(memory::allocate(kMiB), spares);  // 4096-aligned: freed
    EXPECT_EQ(spares.count(), 0u);
    memory::Spares none(0);
    memory::recycle(huge_block(8 * kMiB), none);
    EXPECT_EQ(none.count(), 0u);
    const memory::Block fresh = memory::reuse_or_allocate(8 * kMiB, none);
    ASSERT_NE(fresh.data, nullptr);
    EXPECT_EQ(fresh.alignment, memory::kHugePage);
    memory::recycle(fresh, spares);
    EXPECT_EQ(spares.bytes(), fresh.size);
    const memory::Block reused = memory::reuse_or_allocate(5 * kMiB, spares);
    EXPECT_EQ(reused.data, fresh.data);
    EXPECT_EQ(spares.count(), 0u);
    memory::release(reused.data);
}

}  // namespace
}  // namespace ppj
