// frames.cpp - ppj._core.generate_frame: the arguments checked and converted with the GIL held,
// the frame made with it released, into a new array (owned by a capsule, no copy) or `out`.
#include "frames.hpp"

#include <array>
#include <string>
#include <vector>

#include "buffers.hpp"
#include "ppj/frame.hpp"

namespace ppj_python {

namespace {

enum Argument : std::size_t { kSpp, kSeed, kWidth, kHeight, kTile, kAlgorithm, kDimensions, kDType, kBackend, kOut };

// width and height are keyword-only and have no default.
py::handle required_keyword(const Bound& args, std::size_t at, const char* name) {
    if (!args[at]) {
        throw py::type_error(std::string("generate_frame() missing required keyword-only argument: '") + name + "'");
    }
    return args[at];
}

// tile: None (the whole frame) or a sequence of four integers (x0, y0, width, height).
void read_tile(py::handle handle, ppj::FrameRequest& r) {
    if (!handle || handle.is_none()) {
        r.tile_x = 0;
        r.tile_y = 0;
        r.tile_width = r.width;
        r.tile_height = r.height;
        return;
    }
    PyObject* obj = handle.ptr();
    constexpr const char* kWhat = "tile must be None or a sequence of 4 integers (x0, y0, width, height)";
    if (PyUnicode_Check(obj) || PyBytes_Check(obj) || PyLong_Check(obj)) {
        throw py::type_error(std::string(kWhat) + "; got " + Py_TYPE(obj)->tp_name);
    }
    PyObject* fast = PySequence_Fast(obj, kWhat);
    if (fast == nullptr) {
        PyErr_Clear();
        throw py::type_error(std::string(kWhat) + "; got " + Py_TYPE(obj)->tp_name);
    }
    const auto owner = py::reinterpret_steal<py::object>(fast);
    if (PySequence_Fast_GET_SIZE(fast) != 4) {
        throw py::value_error(std::string(kWhat) + "; got " + std::to_string(PySequence_Fast_GET_SIZE(fast)) +
                              " items");
    }
    PyObject** items = PySequence_Fast_ITEMS(fast);
    std::array<std::uint64_t, 4> v{};
    for (Py_ssize_t i = 0; i < 4; ++i) {
        v[static_cast<std::size_t>(i)] = to_uint(items[i], "tile", kMaxSeed, "65535 (inside the frame)", i);
    }
    r.tile_x = v[0];
    r.tile_y = v[1];
    r.tile_width = v[2];
    r.tile_height = v[3];
}

std::vector<py::ssize_t> frame_shape(const ppj::FrameRequest& r) {
    std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(r.tile_height), static_cast<py::ssize_t>(r.tile_width),
                                   static_cast<py::ssize_t>(r.spp)};
    if (r.dimensions != 0) {
        shape.push_back(static_cast<py::ssize_t>(r.dimensions));
    }
    shape.push_back(2);
    return shape;
}

std::string shape_words(const ppj::FrameRequest& r) {
    std::string values;
    for (py::ssize_t n : frame_shape(r)) {
        values += (values.empty() ? "" : ", ") + std::to_string(n);
    }
    const char* names = r.dimensions != 0 ? "(h, w, spp, dimensions, 2)" : "(h, w, spp, 2)";
    return std::string(names) + " = (" + values + ")";
}

// The caller's array for `out=`: the tile's shape and the dtype, C-contiguous, aligned, writeable.
void* check_frame_out(py::handle handle, const ppj::FrameRequest& r) {
    if (!py::isinstance<py::array>(handle)) {
        throw py::type_error(std::string("out must be a numpy.ndarray or None; got ") + Py_TYPE(handle.ptr())->tp_name);
    }
    auto array = py::reinterpret_borrow<py::array>(handle);
    const py::dtype expected = numpy_dtype(r.dtype);
    if (!array.dtype().is(expected) && !array.dtype().equal(expected)) {
        throw py::value_error(std::string("out must have dtype ") + ppj::dtype_name(r.dtype) +
                              " (the dtype argument) in native byte order; got " +
                              py::str(array.dtype()).cast<std::string>());
    }
    const std::vector<py::ssize_t> shape = frame_shape(r);
    bool same = array.ndim() == static_cast<py::ssize_t>(shape.size());
    for (std::size_t i = 0; same && i < shape.size(); ++i) {
        same = array.shape(static_cast<py::ssize_t>(i)) == shape[i];
    }
    if (!same) {
        throw py::value_error("out must have the tile's shape " + shape_words(r) + "; got " + shape_text(array));
    }
    if ((array.flags() & py::array::c_style) == 0) {
        throw py::value_error("out must be C-contiguous (a row-major array of shape " + shape_words(r) + ")");
    }
    if ((array.flags() & py::detail::npy_api::NPY_ARRAY_ALIGNED_) == 0) {
        throw py::value_error("out must be aligned to its dtype");
    }
    if (!array.writeable()) {
        throw py::value_error("out must be writeable; got a read-only array");
    }
    return array.mutable_data();
}

}  // namespace

Signature generate_frame_signature("generate_frame",
                                   {"spp", "seed", "width", "height", "tile", "algorithm", "dimensions", "dtype",
                                    "backend", "out"},
                                   2, 1);

py::object generate_frame(const Bound& args) {
    ppj::FrameRequest r;
    r.spp = to_uint(args[kSpp], "spp", kMaxSeed, kIndexRange);
    const std::uint64_t seed = args[kSeed] ? to_uint(args[kSeed], "seed", kMaxSeed, kSeedRange) : 0;
    r.width = to_uint(required_keyword(args, kWidth, "width"), "width", kMaxSeed, "65536");
    r.height = to_uint(required_keyword(args, kHeight, "height"), "height", kMaxSeed, "65536");
    read_tile(args[kTile], r);
    r.algorithm = args[kAlgorithm] ? to_algorithm(args[kAlgorithm]) : ppj::Algorithm::pmj02;
    r.dimensions = to_dimensions(args[kDimensions]);
    r.dtype = args[kDType] ? to_dtype(args[kDType]) : ppj::DType::float32;
    const std::string_view backend = args[kBackend] ? to_backend(args[kBackend]) : std::string_view("auto");
    ppj::validate_frame(r);
    const std::size_t bytes = ppj::frame_output_bytes(r);
    py::handle out = args[kOut];
    if (out && !out.is_none()) {
        void* data = check_frame_out(out, r);
        {
            py::gil_scoped_release release;
            ppj::generate_frame_into(backend, seed, r, data, bytes);
        }
        return py::reinterpret_borrow<py::object>(out);
    }
    Buffer buffer = allocate(bytes);
    {
        py::gil_scoped_release release;
        ppj::generate_frame_into(backend, seed, r, buffer.data, bytes);
    }
    return py::array(numpy_dtype(r.dtype), frame_shape(r), buffer.data, buffer.owner);
}

const char* const kGenerateFrameDoc =
    R"doc(generate_frame(spp, seed=0, *, width, height, tile=None, algorithm='pmj02-1', dimensions=None, dtype='float32', backend='auto', out=None)
--

The samples of a frame: every pixel of a width x height image takes spp samples of the one
sequence `seed`, at a block of indices chosen by a keyed nested scramble of its Morton index, so
the error of neighbouring pixels is blue noise rather than white. Shape (h, w, spp, 2), or
(h, w, spp, dimensions, 2), for the tile (x0, y0, w, h) (None: the whole frame).

Sample s of pixel (x, y) is the row of generate(..., seed, algorithm=, dimensions=) at the
frame's index of (x, y, s) (docs/ALGORITHM.md, "Frames"; ppj::FrameMap in ppj/frame.hpp and
ppj_frame_index() in ppj/frame.glsl for C++ and shaders): each pair takes that index through
its own padding. A tile is exactly the crop of the whole frame, on every backend.

Parameters
----------
spp : int
    Samples per pixel, 0..2^32. Each pixel owns spp rounded up to a power of two indices.
seed : int
    The frame's sequence, 0..2^64 - 1 (it also keys the pixels' order).
width, height : int
    The frame in pixels, >= 1; 4^ceil(log2(max(width, height))) x spp rounded up to a power of
    two must be at most 2^32 (so 1920 x 1080 takes spp <= 1024).
tile : (x0, y0, w, h), optional
    The pixels [x0, x0 + w) x [y0, y0 + h), inside the frame, w, h >= 1. None: the frame.
algorithm : {'pmj02-1', 'pj-1', 'sobol-1'}
    The sequence; pmj02-1 (the default here) or sobol-1 (whose pair 0 is pmj02-1) for frames:
    their aligned blocks are stratified in x and y alone as well as jointly, pj-1's only jointly.
dimensions, dtype, backend
    As for generate().
out : numpy.ndarray, optional
    A C-contiguous, writeable array of the tile's shape and dtype `dtype` to write into.

Raises
------
TypeError
    An argument of the wrong type, width or height missing, a third positional argument.
ValueError
    A value out of range: a frame past the index space, a tile outside the frame or of size 0,
    dimensions outside 1..64, `out` of the wrong shape, dtype or layout.
BackendUnavailableError
    The named backend cannot run here.

Examples
--------
>>> ppj.generate_frame(4, 7, width=16, height=9).shape
(9, 16, 4, 2)
>>> f = ppj.generate_frame(2, 7, width=16, height=9, dimensions=3)
>>> (ppj.generate_frame(2, 7, width=16, height=9, tile=(3, 4, 5, 2), dimensions=3) == f[4:6, 3:8]).all()
True
)doc";

}  // namespace ppj_python
