// frame.hpp - frames: every pixel's samples of one sequence, the error of neighbouring pixels
// spread as blue noise (docs/ALGORITHM.md, "Frames"; the map is core/shaders/frame.glsl).
//
// A frame (seed, width, height, spp) reads the one sequence of its seed: pixel (x, y) takes spp
// samples at the indices FrameMap::index(x, y, s), s < spp, and each pair of a padded output
// reads that index through its own padding, as generate_into does. So sample s of pixel (x, y)
// IS row FrameMap::index(x, y, s) of generate_into with the same seed, algorithm and dimensions,
// on every backend, and a tile is the crop of the whole frame.
//
// Two parts: the header-only map (FrameMap: a renderer's own loops, no library call) and the
// library call generate_frame_into (every backend, into the caller's buffer).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "glsl.hpp"
#include "ppj.hpp"

namespace ppj {

// A frame and the tile of it to make. Rows of the output: (tile_height, tile_width, spp) in C
// order, each of pairs_of(dimensions) pairs (x, y) of dtype, i.e. the shape
// (tile_height, tile_width, spp, 2), or (tile_height, tile_width, spp, D, 2) with dimensions = D.
struct FrameRequest {
    std::uint64_t width = 0;   // pixels, >= 1
    std::uint64_t height = 0;  // pixels, >= 1
    std::uint64_t spp = 0;     // samples per pixel (0 gives an empty output)
    // The tile: pixels [tile_x, tile_x + tile_width) x [tile_y, tile_y + tile_height), inside
    // the frame, at least 1 x 1.
    std::uint64_t tile_x = 0;
    std::uint64_t tile_y = 0;
    std::uint64_t tile_width = 0;
    std::uint64_t tile_height = 0;
    DType dtype = DType::float32;
    Algorithm algorithm = Algorithm::pj1;
    std::uint32_t dimensions = 0;  // 0: one pair per sample; 1..64: that many pairs
};

// A request for the whole frame (the tile is the frame).
inline FrameRequest whole_frame(std::uint64_t width, std::uint64_t height, std::uint64_t spp) {
    FrameRequest r;
    r.width = width;
    r.height = height;
    r.spp = spp;
    r.tile_width = width;
    r.tile_height = height;
    return r;
}

// Throws InvalidArgument (naming the value and its range) unless width, height >= 1, the tile
// is at least 1 x 1 and inside the frame, dimensions <= 64, and the frame fits the index space:
// 4^L x B <= 2^32, with L = ceil(log2(max(width, height))) and B = spp rounded up to a power of two.
void validate_frame(const FrameRequest& request);

// Bytes of the output: tile_width * tile_height * spp * pairs * 2 * dtype_size (the request
// validated).
std::size_t frame_output_bytes(const FrameRequest& request);

// Validates, then writes the tile of the frame of `seed` into `out` (out_bytes must equal
// frame_output_bytes(request)), on the backend `backend_name` ("auto" by size, as generate_into).
void generate_frame_into(std::string_view backend_name, std::uint64_t seed, const FrameRequest& request, void* out,
                         std::size_t out_bytes);

// The index map of one frame, header-only: which index of the frame's sequence sample s of
// pixel (x, y) is. Constructing it costs one Philox block (the map's keys).
class FrameMap {
  public:
    // The frame must fit the index space (validate_frame); width, height < 2^32, spp <= 2^32.
    FrameMap(std::uint64_t seed, std::uint32_t width, std::uint32_t height, std::uint64_t spp)
        : key_(frame::ppj_frame_key(static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32))),
          levels_(frame::ppj_frame_levels(width, height)),
          block_log2_(block_log2_of(spp)) {}

    // The sequence index of sample s (s < spp) of pixel (x, y) of the frame.
    std::uint32_t index(std::uint32_t x, std::uint32_t y, std::uint32_t s) const noexcept {
        return frame::ppj_frame_index(key_, levels_, block_log2_, x, y, s);
    }
    // The block number of pixel (x, y): its samples are indices block * 2^block_log2() + s.
    std::uint32_t block(std::uint32_t x, std::uint32_t y) const noexcept {
        return frame::ppj_frame_block(key_, levels_, x, y);
    }
    // The map's keys (frame.glsl: x the scramble, y the transpositions).
    glm::uvec2 key() const noexcept { return key_; }
    std::uint32_t levels() const noexcept { return levels_; }
    std::uint32_t block_log2() const noexcept { return block_log2_; }

    // log2 of the block of spp samples: the smallest b with 2^b >= spp (0..32).
    static std::uint32_t block_log2_of(std::uint64_t spp) noexcept {
        std::uint32_t b = 0;
        while (b < 32 && (std::uint64_t{1} << b) < spp) {
            ++b;
        }
        return b;
    }

  private:
    glm::uvec2 key_;
    std::uint32_t levels_;
    std::uint32_t block_log2_;
};

}  // namespace ppj
