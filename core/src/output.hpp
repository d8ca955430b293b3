// output.hpp - from raw uint32 coordinates to the output dtypes, and the request arithmetic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "ppj/ppj.hpp"
#include "ppj/sample.hpp"  // to_float32, to_float64: the dtype rules (core/shaders/float.glsl)

namespace ppj {

// `out` begins with `values` raw uint32 coordinates; rewrites them in place as `dtype` (float64
// output is twice as long: it is filled from the back, so no coordinate is overwritten before
// it is read). The buffer must hold values * dtype_size(dtype) bytes.
void convert_in_place(void* out, std::size_t values, DType dtype) noexcept;

// Writes `values` raw coordinates from `raw` into `out` as dtype (out may equal raw for uint32
// and float32).
void convert(const std::uint32_t* raw, std::size_t values, DType dtype, void* out) noexcept;

}  // namespace ppj
