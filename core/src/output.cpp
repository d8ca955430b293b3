#include "output.hpp"

namespace ppj {

void convert_in_place(void* out, std::size_t values, DType dtype) noexcept {
    auto* raw = static_cast<std::uint32_t*>(out);
    switch (dtype) {
        case DType::uint32:
            return;
        case DType::float32:
            convert(raw, values, dtype, out);  // same size: each value is read before it is written
            return;
        case DType::float64: {
            auto* dst = static_cast<double*>(out);
            for (std::size_t i = values; i-- > 0;) {
                dst[i] = to_float64(raw[i]);
            }
            return;
        }
    }
}

void convert(const std::uint32_t* raw, std::size_t values, DType dtype, void* out) noexcept {
    switch (dtype) {
        case DType::uint32:
            if (out != raw) {
                std::memcpy(out, raw, values * sizeof(std::uint32_t));
            }
            return;
        case DType::float32: {
            auto* dst = static_cast<float*>(out);
            for (std::size_t i = 0; i < values; ++i) {
                dst[i] = to_float32(raw[i]);
            }
            return;
        }
        case DType::float64: {
            auto* dst = static_cast<double*>(out);
            for (std::size_t i = 0; i < values; ++i) {
                dst[i] = to_float64(raw[i]);
            }
            return;
        }
    }
}

}  // namespace ppj
