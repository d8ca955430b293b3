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
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "arguments.hpp"
#include "buffers.hpp"
#include "frames.hpp"
#include "memory.hpp"
#include "ppj/ppj.hpp"

namespace py = pybind11;

namespace {

using ppj_python::arg_name;
using ppj_python::Bound;
using ppj_python::kIndexRange;
using ppj_python::kMaxSeed;
using ppj_python::kSeedRange;
using ppj_python::Signature;
using ppj_python::to_algorithm;
using ppj_python::to_backend;
using ppj_python::to_dimensions;
using ppj_python::to_dtype;
using ppj_python::to_uint;

using ppj_python::allocate;
using ppj_python::Buffer;
using ppj_python::numpy_dtype;
using ppj_python::shape_text;

// The shape of the result: (count, 2), (count, dimensions, 2) with dimensions, and
// (len(seeds), ...) before either where `batch` >= 0; and its description for messages.
std::vector<py::ssize_t> result_shape(const ppj::Request& request, Py_ssize_t batch, std::string* text = nullptr) {
    std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(request.count)};
    std::string names = "count";
    if (request.dimensions != 0) {
        shape.push_back(static_cast<py::ssize_t>(request.dimensions));
        names += ", dimensions";
    }
    shape.push_back(2);
    if (batch >= 0) {
        shape.insert(shape.begin(), batch);
        names = "len(seeds), " + names;
    }
    if (text != nullptr) {
        std::string values;
        for (py::ssize_t n : shape) {
            values += (values.empty() ? "" : ", ") + std::to_string(n);
        }
        *text = "(" + names + ", 2) = (" + values + ")";
    }
    return shape;
}

// The caller's array for `out=`: exactly the result's shape (result_shape()) and dtype,
// C-contiguous, aligned, writeable.
void* check_out(py::handle handle, const ppj::Request& request, Py_ssize_t batch = -1) {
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
    std::string want;
    const std::vector<py::ssize_t> shape = result_shape(request, batch, &want);
    bool same = array.ndim() == static_cast<py::ssize_t>(shape.size());
    for (std::size_t i = 0; same && i < shape.size(); ++i) {
        same = array.shape(static_cast<py::ssize_t>(i)) == shape[i];
    }
    if (!same) {
        throw py::value_error("out must have shape " + want + "; got " + shape_text(array));
    }
    const std::string of_shape = want.substr(want.find('=') + 2);
    const int flags = array.flags();
    if ((flags & py::array::c_style) == 0) {
        throw py::value_error("out must be C-contiguous (a row-major array of shape " + of_shape + ")");
    }
    if ((flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_) == 0) {
        throw py::value_error("out must be aligned to its dtype");
    }
    if (!array.writeable()) {
        throw py::value_error("out must be writeable; got a read-only array");
    }
    return array.mutable_data();
}

// count, offset, dtype, algorithm and dimensions; those not given (null) default to 0, float32,
// pj-1 and the plain shape.
ppj::Request make_request(py::handle count, py::handle offset, py::handle dtype, py::handle algorithm = {},
                          py::handle dimensions = {}) {
    ppj::Request request;
    request.count = to_uint(count, "count", ppj::kIndexSpace, kIndexRange);
    request.offset = offset ? to_uint(offset, "offset", ppj::kIndexSpace, kIndexRange) : 0;
    request.dtype = dtype ? to_dtype(dtype) : ppj::DType::float32;
    request.algorithm = algorithm ? to_algorithm(algorithm) : ppj::Algorithm::pj1;
    request.dimensions = to_dimensions(dimensions);
    return request;
}

std::string_view backend_or_auto(py::handle backend) {
    return backend ? to_backend(backend) : std::string_view("auto");
}

// Fills `out` when it is given (not None), else a new array of `shape` that owns its buffer.
py::object fill(const std::uint64_t* seeds, std::size_t n, const ppj::Request& request, std::string_view backend,
                py::handle out, Py_ssize_t batch) {
    const std::size_t bytes = ppj::output_bytes(request, n);
    if (out && !out.is_none()) {
        void* data = check_out(out, request, batch);
        {
            py::gil_scoped_release release;
            ppj::generate_into(backend, seeds, n, request, data, bytes);
        }
        return py::reinterpret_borrow<py::object>(out);
    }
    Buffer buffer = allocate(bytes);
    {
        py::gil_scoped_release release;
        ppj::generate_into(backend, seeds, n, request, buffer.data, bytes);
    }
    return py::array(numpy_dtype(request.dtype), result_shape(request, batch), buffer.data, buffer.owner);
}

// The signatures, in the order of the docstrings' first lines; a new argument goes in both.
Signature generate_signature("generate",
                             {"count", "seed", "offset", "dtype", "backend", "algorithm", "dimensions", "out"}, 2, 1);
Signature generate_many_signature("generate_many",
                                  {"count", "seeds", "offset", "dtype", "backend", "algorithm", "dimensions", "out"}, 2,
                                  2);
enum Argument : std::size_t { kCount, kSeed, kSeeds = kSeed, kOffset, kDType, kBackend, kAlgorithm, kDimensions, kOut };

py::object generate(const Bound& args) {
    const ppj::Request request =
        make_request(args[kCount], args[kOffset], args[kDType], args[kAlgorithm], args[kDimensions]);
    const std::uint64_t seed = args[kSeed] ? to_uint(args[kSeed], "seed", kMaxSeed, kSeedRange) : 0;
    const std::string_view backend = backend_or_auto(args[kBackend]);
    ppj::validate(request, 1);
    return fill(&seed, 1, request, backend, args[kOut], -1);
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
            throw py::type_error("seeds must hold integers; got an array of " +
                                 py::str(array.dtype()).cast<std::string>());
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

py::object generate_many(const Bound& args) {
    const ppj::Request request =
        make_request(args[kCount], args[kOffset], args[kDType], args[kAlgorithm], args[kDimensions]);
    const std::vector<std::uint64_t> seeds = to_seeds(args[kSeeds]);
    const std::string_view backend = backend_or_auto(args[kBackend]);
    ppj::validate(request, seeds.size());
    return fill(seeds.data(), seeds.size(), request, backend, args[kOut], static_cast<Py_ssize_t>(seeds.size()));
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

// Docstrings begin with a text signature ("name(...)\n--\n\n"), which help() and inspect.signature read.
constexpr const char* kGenerateDoc =
    R"doc(generate(count, seed=0, *, offset=0, dtype='float32', backend='auto', algorithm='pj-1', dimensions=None, out=None)
--

Samples [offset, offset + count) of the sequence `seed` of `algorithm`, as an array of shape
(count, 2), or (count, dimensions, 2) with `dimensions`.

Rows are (x, y) in [0, 1) (or raw uint32 fixed point), C order. Sample i is a pure function of
(algorithm, seed, i): the same for every count, window, backend and machine. count and seed may
be given by position; offset, dtype, backend, algorithm, dimensions and out only by keyword.

Parameters
----------
count : int
    Number of samples, 0..2^32 (int or numpy integer; not bool or float).
seed : int
    The sequence, 0..2^64 - 1.
offset : int
    Index of the first sample; offset + count <= 2^32.
dtype : 'float32', 'float64' or 'uint32', or whatever numpy.dtype() takes for one of them
    ('f4', 'double', 'u4', np.float32, np.dtype('float64'), float), in native byte order.
    float32: (u >> 8) * 2^-24, always < 1.0; float64: u * 2^-32, exact; uint32: u itself.
backend : {'auto', 'cpu', 'cpu-reference', 'vulkan'}
    Which backend computes; all give bit-identical results. The first vulkan call of a
    process opens the device and builds its pipelines: on lavapipe about 0.1 s with Mesa's
    shader cache warm, 0.3 s with it cold; later calls do not pay this. `auto` stays on
    the CPU for small requests.
algorithm : {'pj-1', 'pmj02-1', 'sobol-1'}
    The sequence (ppj.ALGORITHMS): pj-1, progressive jittered (every 4^k prefix one sample
    per cell of the 2^k x 2^k grid), pmj02-1, a progressive (0,2)-sequence (every 2^m
    prefix and aligned block one sample per elementary interval of area 2^-m), or sobol-1,
    Owen-scrambled Sobol' in four-dimensional domains (pairs 2k and 2k + 1 are one 4D
    point; pair 0 and the plain shape are pmj02-1).
dimensions : int, optional
    1..64: that many decorrelated pairs per sample, shape (count, dimensions, 2); pair 0 is
    the plain sequence and every pair keeps its prefix properties. None: shape (count, 2).
out : numpy.ndarray, optional
    A C-contiguous, writeable array of the result's shape ((count, 2), or (count, dimensions,
    2)) and dtype `dtype` to write into (nothing is allocated); it is returned.

Returns
-------
numpy.ndarray
    A new array that owns its buffer (no copy), or `out`.

Raises
------
TypeError
    count, seed, offset or dimensions not an integer; dtype, backend or algorithm not a str;
    out not an array; a third positional argument (offset is keyword-only) or an unknown
    keyword.
ValueError
    A value outside its range (dimensions outside 1..64), an unknown dtype, backend or
    algorithm, or `out` of the wrong shape, dtype or layout, or read-only.
BackendUnavailableError
    The named backend cannot run here (e.g. no Vulkan driver).

Examples
--------
>>> ppj.generate(4, 7).shape
(4, 2)
>>> ppj.generate(16, 7, offset=4, dtype='f8')[0] == ppj.generate(20, 7, dtype='f8')[4]
array([ True,  True])
>>> ppj.generate(8, 7, algorithm='pmj02-1', dimensions=3).shape
(8, 3, 2)
)doc";

constexpr const char* kGenerateManyDoc =
    R"doc(generate_many(count, seeds, *, offset=0, dtype='float32', backend='auto', algorithm='pj-1', dimensions=None, out=None)
--

Samples [offset, offset + count) of several sequences at once: shape (len(seeds), count, 2),
or (len(seeds), count, dimensions, 2) with `dimensions`.

Row block j equals generate(count, seeds[j], offset=offset, dtype=dtype, algorithm=algorithm,
dimensions=dimensions). On a GPU the whole batch is one dispatch.

Parameters
----------
count : int
    Samples per seed, 0..2^32.
seeds : sequence of int or 1-D integer numpy array
    The sequences, each 0..2^64 - 1; may be empty (result of shape (0, count, 2)).
offset, dtype, backend, algorithm, dimensions
    As for generate().
out : numpy.ndarray, optional
    A C-contiguous, writeable array of the result's shape and dtype `dtype` to write into
    (nothing is allocated); it is returned.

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

PyObject* unavailable_error = nullptr;  // ppj.BackendUnavailableError, set by the module's init

// A C++ exception as the Python one the docstrings name (the translation pybind11 does for its own functions).
void set_python_error() {
    try {
        throw;
    } catch (py::error_already_set& e) {
        e.restore();
    } catch (const py::builtin_exception& e) {
        e.set_error();
    } catch (const ppj::InvalidArgument& e) {
        PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const ppj::BackendUnavailable& e) {
        PyErr_SetString(unavailable_error, e.what());
    } catch (const std::bad_alloc&) {
        PyErr_NoMemory();
    } catch (const std::exception& e) {  // ppj::BackendError among them
        PyErr_SetString(PyExc_RuntimeError, e.what());
    }
}

template <py::object (*Function)(const Bound&), Signature* S>
PyObject* fast_call(PyObject* /*module*/, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
    try {
        return Function(Bound(*S, args, nargs, kwnames)).release().ptr();
    } catch (...) {
        set_python_error();
        return nullptr;
    }
}

PyObject* backends_call(PyObject* /*module*/, PyObject* /*unused*/) {
    try {
        return backends().release().ptr();
    } catch (...) {
        set_python_error();
        return nullptr;
    }
}

PyMethodDef kMethods[] = {
    {"generate", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&fast_call<generate, &generate_signature>)),
     METH_FASTCALL | METH_KEYWORDS, kGenerateDoc},
    {"generate_many",
     reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&fast_call<generate_many, &generate_many_signature>)),
     METH_FASTCALL | METH_KEYWORDS, kGenerateManyDoc},
    {"generate_frame",
     reinterpret_cast<PyCFunction>(
         reinterpret_cast<void (*)()>(&fast_call<ppj_python::generate_frame, &ppj_python::generate_frame_signature>)),
     METH_FASTCALL | METH_KEYWORDS, ppj_python::kGenerateFrameDoc},
    {"backends", &backends_call, METH_NOARGS, kBackendsDoc},
};

// The core's constants, declared once: the command line and the service read them from here.
void add_constants(py::module_& m) {
    m.attr("__version__") = ppj::kVersion;
    m.attr("ALGORITHM") = ppj::kAlgorithm;
    py::list algorithms;
    for (ppj::Algorithm a : ppj::kAlgorithms) {
        algorithms.append(ppj::algorithm_name(a));
    }
    m.attr("ALGORITHMS") = py::tuple(algorithms);
    m.attr("INDEX_SPACE") = ppj::kIndexSpace;
    m.attr("MAX_SEED") = kMaxSeed;
    py::list dtypes;
    for (const ppj::DType dtype : ppj::kDTypes) {
        dtypes.append(ppj::dtype_name(dtype));
    }
    m.attr("DTYPES") = py::tuple(dtypes);
    py::list names;
    for (const auto& name : ppj::backend_names()) {
        names.append(name);
    }
    m.attr("BACKENDS") = py::tuple(names);
    m.attr("MAX_DIMENSIONS") = ppj::kMaxDimensions;
}

// BackendUnavailableError, and the translation of the core's errors for the pybind11 functions (the public ones
// translate in set_python_error()).
void register_errors(py::module_& m) {
    auto& unavailable =
        py::register_exception<ppj::BackendUnavailable>(m, "BackendUnavailableError", PyExc_RuntimeError);
    unavailable_error = unavailable.ptr();
    unavailable.attr("__doc__") =
        "A named backend cannot run here (no Vulkan driver or device, or a build without it). "
        "A subclass of RuntimeError.";
    unavailable.attr("__module__") = "ppj";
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
}

// generate, generate_many and backends as plain CPython functions whose __module__ is ppj.
void add_public_functions(py::module_& m) {
    generate_signature.intern();
    generate_many_signature.intern();
    ppj_python::generate_frame_signature.intern();
    const py::str home("ppj");  // the public home of the functions (their __module__)
    for (PyMethodDef& method : kMethods) {
        auto function = py::reinterpret_steal<py::object>(PyCFunction_NewEx(&method, m.ptr(), home.ptr()));
        if (!function) {
            throw py::error_already_set();
        }
        m.add_object(method.ml_name, function);
    }
}

// The helpers of the benchmarks and tests (_core_call_seconds, _spares, _resolve).
void add_helpers(py::module_& m) {
    m.def("_core_call_seconds", &core_call_seconds,
          "_core_call_seconds(count, seed, offset, dtype, backend, repeats)\n--\n\n"
          "Benchmark helper: the seconds of each of `repeats` calls of the C++ core alone (into one reused buffer).",
          py::arg("count"), py::arg("seed"), py::arg("offset"), py::arg("dtype"), py::arg("backend"),
          py::arg("repeats"));
    m.def(
        "_spares",
        []() {
            const ppj::memory::Spares& spares = ppj::memory::Spares::process();
            py::dict d;
            d["blocks"] = spares.count();
            d["bytes"] = spares.bytes();
            d["limit"] = spares.limit();
            return d;
        },
        "_spares()\n--\n\n"
        "The freed sample buffers kept for reuse: {'blocks', 'bytes', 'limit' (PPJ_SPARE_BYTES)}.");
    m.def(
        "_resolve",
        [](const std::string& backend, std::uint64_t count) {
            ppj::Request request;
            request.count = count;
            return std::string(ppj::resolve(backend, request, 1).name());
        },
        "_resolve(backend, count)\n--\n\n"
        "The name of the backend that serves a request of `count` samples of one seed given `backend` (auto picks by "
        "size and device; the others are themselves).",
        py::arg("backend"), py::arg("count"));
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    py::options options;
    options.disable_function_signatures();

    m.doc() = "The compiled core of ppj (pj-1, pmj02-1 and sobol-1 sample sequences); use the package `ppj`.";
    add_constants(m);
    register_errors(m);
    add_public_functions(m);
    add_helpers(m);
}
