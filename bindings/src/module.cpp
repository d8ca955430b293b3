// module.cpp - ppj._core: the Python bindings of the ppj core (pybind11, numpy).
//
// Arguments are checked and converted here, with the GIL held; then the GIL is released for the
// generation itself. Returned arrays own a buffer allocated here (aligned, freed by a capsule
// when the array goes away), so nothing is copied; `out=` writes into the caller's array.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "ppj/ppj.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace py = pybind11;

namespace {

constexpr std::uint64_t kMaxSeed = std::numeric_limits<std::uint64_t>::max();
constexpr const char* kIndexRange = "4294967296 (2^32)";
constexpr const char* kSeedRange = "18446744073709551615 (2^64 - 1)";

// True for Python's bool and numpy's bool scalar, which are refused where an integer is asked.
bool is_bool(PyObject* obj) {
    if (PyBool_Check(obj)) {
        return true;
    }
    const char* type_name = Py_TYPE(obj)->tp_name;
    return std::strcmp(type_name, "numpy.bool") == 0 || std::strcmp(type_name, "numpy.bool_") == 0;
}

// The name of an argument for messages: "count", or "seeds[3]" for an element.
std::string arg_name(const char* name, Py_ssize_t element) {
    std::string text(name);
    if (element >= 0) {
        text += "[" + std::to_string(element) + "]";
    }
    return text;
}

[[noreturn]] void out_of_range(const char* name, Py_ssize_t element, const char* range, PyObject* value) {
    throw py::value_error(arg_name(name, element) + " must be in 0.." + range + "; got " +
                          py::str(value).cast<std::string>());
}

// An int, or anything with __index__ (numpy integer scalars), as a value in 0..max.
// TypeError for bool, float, str and other non-integers; ValueError outside 0..max.
std::uint64_t to_uint(py::handle handle, const char* name, std::uint64_t max, const char* range,
                      Py_ssize_t element = -1) {
    PyObject* obj = handle.ptr();
    if (is_bool(obj)) {
        throw py::type_error(arg_name(name, element) + " must be an integer, not bool");
    }
    py::object index;
    if (!PyLong_Check(obj)) {
        PyObject* converted = PyNumber_Index(obj);
        if (converted == nullptr) {
            if (!PyErr_ExceptionMatches(PyExc_TypeError)) {
                throw py::error_already_set();
            }
            PyErr_Clear();
            throw py::type_error(arg_name(name, element) + " must be an integer (int or numpy integer); got " +
                                 Py_TYPE(obj)->tp_name);
        }
        index = py::reinterpret_steal<py::object>(converted);
        obj = converted;
    }
    int overflow = 0;
    const long long small = PyLong_AsLongLongAndOverflow(obj, &overflow);
    if (small == -1 && PyErr_Occurred() != nullptr) {
        throw py::error_already_set();
    }
    std::uint64_t value = 0;
    if (overflow == 0) {
        if (small < 0) {
            out_of_range(name, element, range, obj);
        }
        value = static_cast<std::uint64_t>(small);
    } else if (overflow > 0) {
        const unsigned long long big = PyLong_AsUnsignedLongLong(obj);
        if (big == std::numeric_limits<unsigned long long>::max() && PyErr_Occurred() != nullptr) {
            PyErr_Clear();
            out_of_range(name, element, range, obj);
        }
        value = static_cast<std::uint64_t>(big);
    } else {
        out_of_range(name, element, range, obj);
    }
    if (value > max) {
        out_of_range(name, element, range, obj);
    }
    return value;
}

std::string_view to_str(py::handle handle, const char* name, const char* allowed) {
    if (!PyUnicode_Check(handle.ptr())) {
        throw py::type_error(std::string(name) + " must be a str, one of " + allowed + "; got " +
                             Py_TYPE(handle.ptr())->tp_name);
    }
    Py_ssize_t size = 0;
    const char* data = PyUnicode_AsUTF8AndSize(handle.ptr(), &size);
    if (data == nullptr) {
        throw py::error_already_set();
    }
    return {data, static_cast<std::size_t>(size)};
}

// A dtype name ("float32", "float64", "uint32") or anything numpy.dtype() takes (np.float32,
// np.dtype("uint32"), ...) as long as it names one of those in native byte order.
ppj::DType to_dtype(py::handle handle) {
    if (PyUnicode_Check(handle.ptr())) {
        return ppj::parse_dtype(to_str(handle, "dtype", ""));
    }
    if (handle.is_none()) {
        throw py::type_error("dtype must be one of 'float32', 'float64', 'uint32' (or the numpy dtype); got None");
    }
    py::dtype dtype;
    try {
        dtype = py::dtype::from_args(py::reinterpret_borrow<py::object>(handle));
    } catch (py::error_already_set&) {
        throw py::type_error(std::string("dtype must be one of 'float32', 'float64', 'uint32' (or the numpy dtype); got ") +
                             py::repr(handle).cast<std::string>());
    }
    const ppj::DType parsed = ppj::parse_dtype(dtype.attr("name").cast<std::string>());
    if (!dtype.attr("isnative").cast<bool>()) {
        throw py::value_error("dtype must be in native byte order; got " + py::str(dtype).cast<std::string>());
    }
    return parsed;
}

// Checks the name against the registry's list before anything is allocated (the registry
// would say the same, later).
std::string_view to_backend(py::handle handle) {
    const std::string_view name = to_str(handle, "backend", "'cpu-reference', 'cpu', 'vulkan', 'auto'");
    for (const auto& known : ppj::backend_names()) {
        if (name == known) {
            return name;
        }
    }
    (void)ppj::backend(name);  // throws InvalidArgument naming the allowed values
    return name;
}

py::dtype numpy_dtype(ppj::DType dtype) {
    switch (dtype) {
        case ppj::DType::uint32:
            return py::dtype::of<std::uint32_t>();
        case ppj::DType::float64:
            return py::dtype::of<double>();
        case ppj::DType::float32:
            break;
    }
    return py::dtype::of<float>();
}

// A new buffer for `bytes` of samples, aligned to a cache line (a page for large ones, so a
// backend can map it), owned by a capsule that frees it.
struct Buffer {
    void* data;
    py::capsule owner;
};

// Buffers of 4 MiB and more are aligned to 2 MiB and asked to be backed by transparent huge
// pages: their first touch then faults once per 2 MiB instead of once per 4 KiB, which otherwise
// costs more than making the samples (bench/README.md).
Buffer allocate(std::size_t bytes) {
    constexpr std::size_t kHugePage = std::size_t{2} << 20;
    const std::size_t alignment = bytes >= 2 * kHugePage           ? kHugePage
                                  : bytes >= (std::size_t{1} << 16) ? 4096
                                                                    : 64;
    std::size_t size = bytes == 0 ? alignment : bytes;
    if (size > std::numeric_limits<std::size_t>::max() - alignment) {
        throw std::bad_alloc();
    }
    size = (size + alignment - 1) / alignment * alignment;
    void* data = std::aligned_alloc(alignment, size);
    if (data == nullptr) {
        PyErr_Format(PyExc_MemoryError, "cannot allocate %zu bytes for the samples", size);
        throw py::error_already_set();
    }
#if defined(MADV_HUGEPAGE)
    if (alignment == kHugePage) {
        (void)madvise(data, size, MADV_HUGEPAGE);  // advice only: without it, 4 KiB pages
    }
#endif
    return {data, py::capsule(data, "ppj.samples", [](void* p) { std::free(p); })};
}

std::string shape_text(const py::array& array) {
    std::string text = "(";
    for (py::ssize_t i = 0; i < array.ndim(); ++i) {
        text += (i == 0 ? "" : ", ") + std::to_string(array.shape(i));
    }
    return text + (array.ndim() == 1 ? ",)" : ")");
}

// The caller's array for `out=`: exactly (count, 2) of dtype, C-contiguous, aligned, writeable.
void* check_out(py::handle handle, const ppj::Request& request) {
    if (!py::isinstance<py::array>(handle)) {
        throw py::type_error(std::string("out must be a numpy.ndarray or None; got ") + Py_TYPE(handle.ptr())->tp_name);
    }
    auto array = py::reinterpret_borrow<py::array>(handle);
    const py::dtype expected = numpy_dtype(request.dtype);
    if (!array.dtype().is(expected) && !array.dtype().equal(expected)) {
        throw py::value_error(std::string("out must have dtype ") + ppj::dtype_name(request.dtype) +
                              " (the dtype argument) in native byte order; got " +
                              py::str(array.dtype()).cast<std::string>());
    }
    const std::string want = "(" + std::to_string(request.count) + ", 2)";
    if (array.ndim() != 2 || static_cast<std::uint64_t>(array.shape(0)) != request.count || array.shape(1) != 2) {
        throw py::value_error("out must have shape (count, 2) = " + want + "; got " + shape_text(array));
    }
    const int flags = array.flags();
    if ((flags & py::array::c_style) == 0) {
        throw py::value_error("out must be C-contiguous (a row-major array of shape " + want + ")");
    }
    if ((flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_) == 0) {
        throw py::value_error("out must be aligned to its dtype");
    }
    if (!array.writeable()) {
        throw py::value_error("out must be writeable; got a read-only array");
    }
    return array.mutable_data();
}

ppj::Request make_request(py::handle count, py::handle offset, py::handle dtype) {
    ppj::Request request;
    request.count = to_uint(count, "count", ppj::kIndexSpace, kIndexRange);
    request.offset = to_uint(offset, "offset", ppj::kIndexSpace, kIndexRange);
    request.dtype = to_dtype(dtype);
    return request;
}

py::object generate(py::handle count, py::handle seed, py::handle offset, py::handle dtype, py::handle backend,
                    py::handle out) {
    const ppj::Request request = make_request(count, offset, dtype);
    const std::uint64_t seed_value = to_uint(seed, "seed", kMaxSeed, kSeedRange);
    const std::string_view backend_name = to_backend(backend);
    ppj::validate(request, 1);
    const std::size_t bytes = ppj::output_bytes(request, 1);

    if (!out.is_none()) {
        void* data = check_out(out, request);
        {
            py::gil_scoped_release release;
            ppj::generate_into(backend_name, &seed_value, 1, request, data, bytes);
        }
        return py::reinterpret_borrow<py::object>(out);
    }
    Buffer buffer = allocate(bytes);
    {
        py::gil_scoped_release release;
        ppj::generate_into(backend_name, &seed_value, 1, request, buffer.data, bytes);
    }
    const auto rows = static_cast<py::ssize_t>(request.count);
    return py::array(numpy_dtype(request.dtype), {rows, py::ssize_t{2}}, buffer.data, buffer.owner);
}

// seeds: a 1-D integer array or a sequence (any iterable) of integers, each in 0..2^64-1.
std::vector<std::uint64_t> to_seeds(py::handle handle) {
    std::vector<std::uint64_t> seeds;
    PyObject* obj = handle.ptr();
    if (py::isinstance<py::array>(handle)) {
        auto array = py::reinterpret_borrow<py::array>(handle);
        if (array.ndim() != 1) {
            throw py::value_error("seeds must be a 1-D sequence or array of integers; got an array of shape " +
                                  shape_text(array));
        }
        const char kind = array.dtype().kind();
        if (kind == 'u' || kind == 'i') {
            seeds.resize(static_cast<std::size_t>(array.shape(0)));
            if (kind == 'u') {
                auto values = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(handle);
                std::memcpy(seeds.data(), values.data(), seeds.size() * sizeof(std::uint64_t));
            } else {
                auto values = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(handle);
                const std::int64_t* data = values.data();
                for (std::size_t i = 0; i < seeds.size(); ++i) {
                    if (data[i] < 0) {
                        throw py::value_error(arg_name("seeds", static_cast<Py_ssize_t>(i)) + " must be in 0.." +
                                              kSeedRange + "; got " + std::to_string(data[i]));
                    }
                    seeds[i] = static_cast<std::uint64_t>(data[i]);
                }
            }
            return seeds;
        }
        if (kind != 'O') {
            throw py::type_error("seeds must hold integers; got an array of " + py::str(array.dtype()).cast<std::string>());
        }
    } else if (PyUnicode_Check(obj) || PyBytes_Check(obj) || PyByteArray_Check(obj)) {
        throw py::type_error(std::string("seeds must be a sequence of integers; got ") + Py_TYPE(obj)->tp_name);
    } else if (PyLong_Check(obj) || PyIndex_Check(obj) || PyFloat_Check(obj)) {
        throw py::type_error(std::string("seeds must be a sequence of integers (for one seed use ppj.generate); got ") +
                             Py_TYPE(obj)->tp_name);
    }
    PyObject* fast = PySequence_Fast(obj, "seeds must be a sequence of integers");
    if (fast == nullptr) {
        PyErr_Clear();
        throw py::type_error(std::string("seeds must be a sequence of integers; got ") + Py_TYPE(obj)->tp_name);
    }
    auto owner = py::reinterpret_steal<py::object>(fast);
    const Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    PyObject** items = PySequence_Fast_ITEMS(fast);
    seeds.resize(static_cast<std::size_t>(n));
    for (Py_ssize_t i = 0; i < n; ++i) {
        seeds[static_cast<std::size_t>(i)] = to_uint(items[i], "seeds", kMaxSeed, kSeedRange, i);
    }
    return seeds;
}

py::object generate_many(py::handle count, py::handle seeds_arg, py::handle offset, py::handle dtype,
                         py::handle backend) {
    const ppj::Request request = make_request(count, offset, dtype);
    const std::vector<std::uint64_t> seeds = to_seeds(seeds_arg);
    const std::string_view backend_name = to_backend(backend);
    ppj::validate(request, seeds.size());
    const std::size_t bytes = ppj::output_bytes(request, seeds.size());
    Buffer buffer = allocate(bytes);
    {
        py::gil_scoped_release release;
        ppj::generate_into(backend_name, seeds.data(), seeds.size(), request, buffer.data, bytes);
    }
    return py::array(numpy_dtype(request.dtype),
                     {static_cast<py::ssize_t>(seeds.size()), static_cast<py::ssize_t>(request.count), py::ssize_t{2}},
                     buffer.data, buffer.owner);
}

py::list backends() {
    std::vector<ppj::BackendInfo> infos;
    {
        py::gil_scoped_release release;  // may open the Vulkan device
        infos = ppj::backends();
    }
    py::list list;
    for (const auto& info : infos) {
        py::dict entry;
        entry["name"] = info.name;
        entry["available"] = info.available;
        entry["device"] = info.available ? py::object(py::str(info.device)) : py::object(py::none());
        entry["reason"] = info.available ? py::object(py::none()) : py::object(py::str(info.reason));
        list.append(entry);
    }
    return list;
}

// For the overhead benchmark (bindings/tools/overhead.py): the seconds of each of `repeats`
// calls of the core alone, generate_into() into one reused buffer, timed here in C++.
py::list core_call_seconds(py::handle count, py::handle seed, py::handle offset, py::handle dtype, py::handle backend,
                           py::handle repeats) {
    const ppj::Request request = make_request(count, offset, dtype);
    const std::uint64_t seed_value = to_uint(seed, "seed", kMaxSeed, kSeedRange);
    const std::string_view backend_name = to_backend(backend);
    const std::uint64_t n = to_uint(repeats, "repeats", 1u << 24, "16777216");
    ppj::validate(request, 1);
    const std::size_t bytes = ppj::output_bytes(request, 1);
    Buffer buffer = allocate(bytes);
    std::vector<double> seconds(static_cast<std::size_t>(n));
    {
        py::gil_scoped_release release;
        for (double& s : seconds) {
            const auto start = std::chrono::steady_clock::now();
            ppj::generate_into(backend_name, &seed_value, 1, request, buffer.data, bytes);
            s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
    }
    py::list list;
    for (double s : seconds) {
        list.append(s);
    }
    return list;
}

// Docstrings begin with a text signature ("name(...)\n--\n\n"), which inspect.signature reads.
constexpr const char* kGenerateDoc = R"doc(generate(count, seed=0, *, offset=0, dtype='float32', backend='auto', out=None)
--

Samples [offset, offset + count) of the pj-1 sequence `seed`, as an array of shape (count, 2).

Rows are (x, y) in [0, 1) (or raw uint32 fixed point), C order. Sample i is a pure function of
(seed, i): the same for every count, window, backend and machine.

Parameters
----------
count : int
    Number of samples, 0..2^32 (int or numpy integer; not bool or float).
seed : int
    The sequence, 0..2^64 - 1.
offset : int
    Index of the first sample; offset + count <= 2^32.
dtype : {'float32', 'float64', 'uint32'}
    float32: (u >> 8) * 2^-24, always < 1.0; float64: u * 2^-32, exact; uint32: u itself.
backend : {'auto', 'cpu', 'cpu-reference', 'vulkan'}
    Which backend computes; all give bit-identical results.
out : numpy.ndarray, optional
    A C-contiguous, writeable array of shape (count, 2) and dtype `dtype` to write into
    (nothing is allocated); it is returned.

Returns
-------
numpy.ndarray
    A new array that owns its buffer (no copy), or `out`.

Raises
------
TypeError
    count, seed or offset not an integer; dtype or backend not a str; out not an array.
ValueError
    A value outside its range, an unknown dtype or backend, or `out` of the wrong shape,
    dtype or layout, or read-only.
BackendUnavailableError
    The named backend cannot run here (e.g. no Vulkan driver).
)doc";

constexpr const char* kGenerateManyDoc = R"doc(generate_many(count, seeds, *, offset=0, dtype='float32', backend='auto')
--

Samples [offset, offset + count) of several pj-1 sequences at once: shape (len(seeds), count, 2).

Row block j equals generate(count, seeds[j], offset=offset, dtype=dtype). On a GPU the whole
batch is one dispatch.

Parameters
----------
count : int
    Samples per seed, 0..2^32.
seeds : sequence of int or 1-D integer numpy array
    The sequences, each 0..2^64 - 1; may be empty (result of shape (0, count, 2)).
offset, dtype, backend
    As for generate().

Raises
------
TypeError, ValueError, BackendUnavailableError
    As for generate(); a bad seed is named by its position (seeds[3]).
)doc";

constexpr const char* kBackendsDoc = R"doc(backends()
--

The backends and what runs them here: a list of dicts with keys

- name: 'cpu-reference', 'cpu', 'vulkan' or 'auto'
- available: bool
- device: str (e.g. 'llvmpipe (LLVM 15.0.6, 256 bits)'), or None when not available
- reason: why it is not available, or None

Opens the Vulkan device if it is not open yet (it is kept for the process).
)doc";

}  // namespace

PYBIND11_MODULE(_core, m) {
    py::options options;
    options.disable_function_signatures();

    m.doc() = "The compiled core of ppj (pj-1 sample sequences); use the package `ppj`.";
    m.attr("__version__") = ppj::kVersion;
    m.attr("ALGORITHM") = ppj::kAlgorithm;

    py::register_exception<ppj::BackendUnavailable>(m, "BackendUnavailableError", PyExc_RuntimeError);
    py::object unavailable = m.attr("BackendUnavailableError");
    unavailable.attr("__doc__") =
        "A named backend cannot run here (no Vulkan driver or device, or a build without it). "
        "A subclass of RuntimeError.";
    unavailable.attr("__module__") = "ppj";
    // Registered last, so tried first; BackendUnavailable falls through to the translator above.
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) {
                std::rethrow_exception(p);
            }
        } catch (const ppj::InvalidArgument& e) {
            py::set_error(PyExc_ValueError, e.what());
        } catch (const ppj::BackendError& e) {
            py::set_error(PyExc_RuntimeError, e.what());
        }
    });

    m.def("generate", &generate, kGenerateDoc, py::arg("count"), py::arg("seed") = 0, py::kw_only(),
          py::arg("offset") = 0, py::arg("dtype") = "float32", py::arg("backend") = "auto",
          py::arg("out") = py::none());
    m.def("generate_many", &generate_many, kGenerateManyDoc, py::arg("count"), py::arg("seeds"), py::kw_only(),
          py::arg("offset") = 0, py::arg("dtype") = "float32", py::arg("backend") = "auto");
    m.def("backends", &backends, kBackendsDoc);
    for (const char* name : {"generate", "generate_many", "backends"}) {
        m.attr(name).attr("__module__") = "ppj";  // the public home of the function
    }
    m.def("_core_call_seconds", &core_call_seconds,
          "_core_call_seconds(count, seed, offset, dtype, backend, repeats)\n--\n\n"
          "Benchmark helper: the seconds of each of `repeats` calls of the C++ core alone (into one reused buffer).",
          py::arg("count"), py::arg("seed"), py::arg("offset"), py::arg("dtype"), py::arg("backend"), py::arg("repeats"));
}
