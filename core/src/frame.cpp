// frame.cpp - frames (ppj/frame.hpp): the checks, the request to the backend, and the
// definition every backend's frames are tested equal to (Backend::generate_frame's default: each
// pixel's samples as a window of generate() at its block of indices).
#include <algorithm>
#include <string>

#include "ppj/frame.hpp"

namespace ppj {
namespace {

std::string num(std::uint64_t v) {
    return std::to_string(v);
}

// ceil(log2(side)) for side >= 1.
std::uint32_t levels_of(std::uint64_t side) {
    std::uint32_t levels = 0;
    while ((std::uint64_t{1} << levels) < side) {
        ++levels;
    }
    return levels;
}

void check_index_space(const FrameRequest& r) {
    const std::uint64_t side = std::max(r.width, r.height);
    const std::uint32_t levels = side > (std::uint64_t{1} << 32) ? 33 : levels_of(side);
    const std::uint32_t block_log2 = r.spp > (std::uint64_t{1} << 32) ? 33 : FrameMap::block_log2_of(r.spp);
    if (2 * levels + block_log2 <= 32) {
        return;
    }
    std::string most;
    if (2 * levels <= 32) {
        most = "; at this size spp may be at most " + num(std::uint64_t{1} << (32 - 2 * levels));
    } else {
        most = "; width and height may be at most 65536";
    }
    throw InvalidArgument("a frame of " + num(r.width) + " x " + num(r.height) + " pixels at spp " + num(r.spp) +
                          " needs 4^" + std::to_string(levels) + " x " +
                          (block_log2 > 32 ? num(r.spp) : num(std::uint64_t{1} << block_log2)) +
                          " sample indices (its Morton square of side 2^" + std::to_string(levels) +
                          " times spp rounded up to a power of two), more than the index space 2^32" + most);
}

void check_tile(const FrameRequest& r) {
    if (r.tile_width == 0 || r.tile_height == 0) {
        throw InvalidArgument("tile width and height must be at least 1; got " + num(r.tile_width) + " x " +
                              num(r.tile_height));
    }
    if (r.tile_x >= r.width || r.tile_width > r.width - r.tile_x) {
        throw InvalidArgument("tile x0 + width must be at most the frame's width " + num(r.width) + "; got x0 " +
                              num(r.tile_x) + " + width " + num(r.tile_width));
    }
    if (r.tile_y >= r.height || r.tile_height > r.height - r.tile_y) {
        throw InvalidArgument("tile y0 + height must be at most the frame's height " + num(r.height) + "; got y0 " +
                              num(r.tile_y) + " + height " + num(r.tile_height));
    }
}

// The request of one pixel's samples: a window of generate() at the pixel's block.
Request pixel_request(const FrameRequest& r, std::uint32_t first_index) {
    Request p;
    p.count = r.spp;
    p.offset = first_index;
    p.dtype = r.dtype;
    p.algorithm = r.algorithm;
    p.dimensions = r.dimensions;
    return p;
}

}  // namespace

void validate_frame(const FrameRequest& r) {
    if (r.width == 0 || r.height == 0) {
        throw InvalidArgument("width and height must be at least 1; got " + num(r.width) + " x " + num(r.height));
    }
    check_index_space(r);
    check_tile(r);
    // The algorithm and dimensions as generate checks them; one pixel's window stands for all.
    validate(pixel_request(r, 0), 1);
}

std::size_t frame_output_bytes(const FrameRequest& r) {
    Request rows = pixel_request(r, 0);
    rows.count = r.tile_width * r.tile_height * r.spp;  // <= 2^32 for a valid request
    return output_bytes(rows, 1);
}

void Backend::generate_frame(std::uint64_t seed, const FrameRequest& r, void* out) {
    const FrameMap map(seed, static_cast<std::uint32_t>(r.width), static_cast<std::uint32_t>(r.height), r.spp);
    const Request first = pixel_request(r, 0);
    const std::size_t pixel_bytes = output_bytes(first, 1);
    auto* bytes = static_cast<unsigned char*>(out);
    for (std::uint64_t ty = 0; ty < r.tile_height; ++ty) {
        for (std::uint64_t tx = 0; tx < r.tile_width; ++tx) {
            const auto x = static_cast<std::uint32_t>(r.tile_x + tx);
            const auto y = static_cast<std::uint32_t>(r.tile_y + ty);
            const Request pixel = pixel_request(r, map.index(x, y, 0));
            generate(&seed, 1, pixel, bytes + (ty * r.tile_width + tx) * pixel_bytes);
        }
    }
}

void generate_frame_into(std::string_view backend_name, std::uint64_t seed, const FrameRequest& request, void* out,
                         std::size_t out_bytes) {
    validate_frame(request);
    const std::size_t needed = frame_output_bytes(request);
    if (out_bytes != needed) {
        throw InvalidArgument("output buffer must hold " + num(needed) + " bytes; got " + num(out_bytes));
    }
    Request work = pixel_request(request, 0);
    work.count = request.tile_width * request.tile_height * request.spp;
    Backend& b = resolve(backend_name, work, 1);
    if (needed == 0) {
        return;
    }
    b.generate_frame(seed, request, out);
}

}  // namespace ppj
