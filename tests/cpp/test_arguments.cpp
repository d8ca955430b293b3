// test_arguments.cpp - bad arguments get clear errors that name the argument and the range.
#include <gtest/gtest.h>

#include <string>

#include "test_util.hpp"

namespace ppj {
namespace {

template <typename F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

TEST(Arguments, OffsetPlusCountBeyondIndexSpace) {
    EXPECT_THROW(generate_u32("cpu", 0, 2, kIndexSpace - 1), InvalidArgument);
    EXPECT_THROW(generate_u32("cpu-reference", 0, 1, kIndexSpace), InvalidArgument);
    const std::string message = error_of([] { generate_u32("cpu", 0, 10, kIndexSpace - 5); });
    EXPECT_NE(message.find("offset + count"), std::string::npos) << message;
    EXPECT_NE(message.find("4294967296"), std::string::npos) << message;
    EXPECT_NO_THROW(generate_u32("cpu", 0, 1, kIndexSpace - 1));
}

TEST(Arguments, CountBeyondIndexSpace) {
    Request request;
    request.count = kIndexSpace + 1;
    EXPECT_THROW(validate(request, 1), InvalidArgument);
    const std::string message = error_of([&] { validate(request, 1); });
    EXPECT_NE(message.find("count"), std::string::npos) << message;
}

TEST(Arguments, UnknownBackend) {
    EXPECT_THROW(backend("gpu"), InvalidArgument);
    const std::string message = error_of([] { generate_u32("cuda", 0, 4); });
    EXPECT_NE(message.find("backend"), std::string::npos) << message;
    EXPECT_NE(message.find("cpu-reference, cpu, vulkan, auto"), std::string::npos) << message;
}

TEST(Arguments, UnknownDtype) {
    EXPECT_THROW(parse_dtype("float16"), InvalidArgument);
    const std::string message = error_of([] { parse_dtype("int8"); });
    EXPECT_NE(message.find("float32, float64, uint32"), std::string::npos) << message;
    EXPECT_EQ(parse_dtype("float64"), DType::float64);
}

TEST(Arguments, WrongOutputSize) {
    Request request;
    request.count = 4;
    request.dtype = DType::float64;
    std::vector<double> out(7);
    const std::uint64_t seed = 0;
    EXPECT_THROW(generate_into("cpu", &seed, 1, request, out.data(), out.size() * 8), InvalidArgument);
}

TEST(Arguments, OutputSizeOverflow) {
    Request request;
    request.count = kIndexSpace;
    request.dtype = DType::float64;
    EXPECT_THROW(output_bytes(request, std::size_t{1} << 40), InvalidArgument);
}

TEST(Backends, ListNamesEveryBackend) {
    const auto infos = backends();
    ASSERT_EQ(infos.size(), 4u);
    EXPECT_EQ(infos[0].name, "cpu-reference");
    EXPECT_EQ(infos[3].name, "auto");
    for (const auto& info : infos) {
        if (info.name != "vulkan") {
            EXPECT_TRUE(info.available) << info.name;
            EXPECT_FALSE(info.device.empty()) << info.name;
        }
    }
}

TEST(Backends, AutoNeverPicksACpuTypeVulkanDevice) {
    Request request;
    request.count = std::uint64_t{1} << 24;
    Backend& chosen = resolve("auto", request, 1);
    if (std::string(chosen.name()) == "vulkan") {
        // Only a GPU may be chosen; lavapipe is a CPU device.
        EXPECT_EQ(chosen.device().find("llvmpipe"), std::string::npos);
    } else {
        EXPECT_STREQ(chosen.name(), "cpu");
    }
    request.count = 16;
    EXPECT_STREQ(resolve("auto", request, 1).name(), "cpu");
}

}  // namespace
}  // namespace ppj
