// ppj.hpp - the public C++ interface of the ppj core: the sequences pj-1, pmj02-1 and sobol-1
// from several backends, with optional padded dimensions.
//
// A sample is a pair of uint32 fixed-point coordinates (x, y), value = u / 2^32. Sample i of
// the sequence with a given seed is a pure function of (algorithm, seed, i): every backend,
// kernel, thread count and window gives the same bits. docs/ALGORITHM.md defines the sequences
// and the padded dimensions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ppj {

// The default algorithm (the one a request without an algorithm gets).
inline constexpr const char* kAlgorithm = "pj-1";
inline constexpr const char* kVersion = "0.1.0";
// Indices run over 0 <= index < 2^32: offset + count may be at most this.
inline constexpr std::uint64_t kIndexSpace = std::uint64_t{1} << 32;

// A bad argument: the message names the argument and the allowed range.
class InvalidArgument : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// A named backend that cannot run here (no Vulkan driver, no suitable device, ...).
class BackendUnavailable : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A backend that failed while generating (a Vulkan call returned an error, ...).
class BackendError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Output element type. uint32: the raw coordinate u; float64: u * 2^-32 (exact);
// float32: (u >> 8) * 2^-24 (exact truncation, always < 1.0).
enum class DType { uint32, float32, float64 };
// Every DType, in the order names are listed to users.
inline constexpr DType kDTypes[] = {DType::float32, DType::float64, DType::uint32};

// "uint32", "float32", "float64".
const char* dtype_name(DType dtype) noexcept;
// Parses a dtype name; throws InvalidArgument naming the allowed values.
DType parse_dtype(std::string_view name);
// Bytes of one coordinate (4 or 8).
std::size_t dtype_size(DType dtype) noexcept;

// The sequences. pj1: progressive jittered (the default); pmj02: a progressive (0,2)-sequence
// (Owen-scrambled Sobol'), "pmj02-1"; sobol1: Owen-scrambled Sobol' in four-dimensional
// domains (pairs 2k and 2k + 1), "sobol-1", whose pair 0 is pmj02-1.
enum class Algorithm { pj1, pmj02, sobol1 };

// Every algorithm, in the order of their names in messages and listings.
inline constexpr Algorithm kAlgorithms[] = {Algorithm::pj1, Algorithm::pmj02, Algorithm::sobol1};

// "pj-1", "pmj02-1", "sobol-1".
const char* algorithm_name(Algorithm algorithm) noexcept;
// Parses an algorithm name; throws InvalidArgument naming the allowed values.
Algorithm parse_algorithm(std::string_view name);

// Most pairs per sample a request may ask for (dimensions = 1..kMaxDimensions).
inline constexpr std::uint32_t kMaxDimensions = 64;

// Checks a dimensions value given by a caller (1..kMaxDimensions) and returns it; throws
// InvalidArgument naming the range. (Request::dimensions = 0 is "not given".)
std::uint32_t check_dimensions(long long dimensions);

// How a backend computes the samples. `level`: the sequence's own order, one level after the
// other (the published loop; the seed paper's parallel step on the GPU). `index`: every sample
// alone from its ancestors, which makes any window in one pass. `automatic`: the backend's choice.
enum class Kernel { automatic, level, index };

const char* kernel_name(Kernel kernel) noexcept;

// One request: samples [offset, offset + count) of each seed, as dtype, of `algorithm`.
// dimensions = 0: one pair (x, y) per sample, rows (count, 2); dimensions = D (1..64): D pairs
// per sample, rows (count, D, 2), pair 0 the plain sequence (docs/ALGORITHM.md, "Padded
// dimensions"), so D = 1 gives the same bytes as 0. `kernel` concerns pj-1 without padding
// (the other requests are made sample by sample on every backend).
struct Request {
    std::uint64_t count = 0;
    std::uint64_t offset = 0;
    DType dtype = DType::float32;
    Kernel kernel = Kernel::automatic;
    Algorithm algorithm = Algorithm::pj1;
    std::uint32_t dimensions = 0;
};

// Pairs per sample of a request: max(1, dimensions).
inline std::uint32_t pairs_of(const Request& request) noexcept {
    return request.dimensions == 0 ? 1u : request.dimensions;
}

// Throws InvalidArgument unless 0 <= offset, offset + count <= 2^32, dimensions <= 64 and the
// output size fits in memory addresses.
void validate(const Request& request, std::size_t seed_count);

// Bytes of the output of `request` for `seed_count` seeds:
// seed_count * count * pairs_of(request) * 2 * dtype_size. Throws InvalidArgument when that
// overflows.
std::size_t output_bytes(const Request& request, std::size_t seed_count);

struct FrameRequest;  // ppj/frame.hpp

// A source of samples of every algorithm.
class Backend {
  public:
    virtual ~Backend() = default;
    // "cpu-reference", "cpu", "vulkan".
    virtual const char* name() const noexcept = 0;
    // What runs it, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)" or "AMD EPYC ... (2 threads)".
    virtual std::string device() const = 0;
    // Writes seed_count * request.count rows of pairs_of(request) pairs (x, y) of request.dtype
    // into `out`, the rows of seeds[0] first. The caller has validated the request and `out`
    // holds output_bytes().
    // Thread-safe: concurrent calls on one backend are allowed.
    virtual void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) = 0;
    // Writes the tile of the frame of `seed` (ppj/frame.hpp) into `out`, validated and sized by
    // the caller. This default makes each pixel's samples as a window of generate() at its block
    // of indices (the definition of a frame); backends with a faster path override it.
    virtual void generate_frame(std::uint64_t seed, const FrameRequest& request, void* out);
};

// What a backend name stands for on this machine.
struct BackendInfo {
    std::string name;
    bool available = false;
    std::string device;  // empty when not available
    std::string reason;  // why not available; empty when available
};

// The backend names, in order: "cpu-reference", "cpu", "vulkan", "auto".
const std::vector<std::string>& backend_names();

// Every backend name with its availability and device. Opens the Vulkan device if not yet open.
std::vector<BackendInfo> backends();

// The backend behind `name` ("auto" included), made on first use and kept for the process.
// Throws InvalidArgument for an unknown name and BackendUnavailable when it cannot run here.
Backend& backend(std::string_view name);

// The concrete backend that `name` would use for this request ("auto" resolves by size, in
// pairs made, and device type; the others are themselves).
Backend& resolve(std::string_view name, const Request& request, std::size_t seed_count);

// Validates, then writes the samples of every seed into `out` (out_bytes must equal
// output_bytes(request, seed_count)). The caller owns `out`; nothing is allocated for it.
void generate_into(std::string_view backend_name, const std::uint64_t* seeds, std::size_t seed_count,
                   const Request& request, void* out, std::size_t out_bytes);

// Convenience for C++ callers and tests: one seed, uint32 pairs in a new vector (x0, y0, x1, ...).
std::vector<std::uint32_t> generate_u32(std::string_view backend_name, std::uint64_t seed, std::uint64_t count,
                                        std::uint64_t offset = 0, Kernel kernel = Kernel::automatic);

// The same for any request (its dtype is ignored: uint32): count * pairs_of(request) pairs
// (x, y) in a new vector.
std::vector<std::uint32_t> generate_u32(std::string_view backend_name, std::uint64_t seed, const Request& request);

}  // namespace ppj
