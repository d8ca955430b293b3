// arguments.hpp - binding a fast call's arguments to names, and the checks shared by every function.
//
// generate, generate_many and backends are plain CPython functions (METH_FASTCALL | METH_KEYWORDS)
// rather than pybind11 ones: their signature comes from the docstring's first line, so help() and
// inspect.signature() show it as written, a wrong call gets a message in the terms of that signature,
// and a call costs no more than the names it binds. A new keyword argument is one more name in its
// Signature and one more read of Bound::operator[].
#pragma once

#include <Python.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ppj/ppj.hpp"

namespace ppj_python {

namespace py = pybind11;

// The most arguments one function takes (a bound call keeps them on the stack).
constexpr std::size_t kMaxArguments = 12;

// A function's arguments: the first `positional` may come by position or keyword, the rest by keyword
// only (after `*` in the docstring signature); the first `required` must be given.
class Signature {
  public:
    Signature(const char* function, std::vector<const char*> names, std::size_t positional, std::size_t required)
        : function_(function), names_(std::move(names)), positional_(positional), required_(required) {}

    // Interns the names once (the module's init), so that most keywords match by pointer.
    void intern() {
        if (names_.size() > kMaxArguments || positional_ > names_.size() || required_ > positional_) {
            throw std::logic_error(std::string(function_) + ": a bad Signature");
        }
        for (const char* name : names_) {
            interned_.push_back(PyUnicode_InternFromString(name));
            if (interned_.back() == nullptr) {
                throw py::error_already_set();
            }
        }
    }

    const char* function() const { return function_; }
    std::size_t size() const { return names_.size(); }
    const char* name(std::size_t i) const { return names_[i]; }

    // The index of a keyword, or size() for an unknown one.
    std::size_t find(PyObject* keyword) const {
        for (std::size_t i = 0; i < interned_.size(); ++i) {
            if (interned_[i] == keyword) {
                return i;
            }
        }
        for (std::size_t i = 0; i < interned_.size(); ++i) {  // a keyword built at run time: compare text
            if (PyUnicode_Compare(interned_[i], keyword) == 0) {
                return i;
            }
        }
        if (PyErr_Occurred() != nullptr) {
            PyErr_Clear();
        }
        return interned_.size();
    }

    [[noreturn]] void too_many_positional(Py_ssize_t given) const {
        std::string text = std::string(function_) + "() takes " + std::to_string(positional_) +
                           " positional arguments (" + join(0, positional_) + ") but " + std::to_string(given) +
                           " were given";
        if (positional_ < names_.size()) {
            text += "; " + join(positional_, names_.size()) + " are keyword-only, e.g. " + function_ + "(" +
                    join(0, positional_) + ", " + names_[positional_] + "=...)";
        }
        throw py::type_error(text);
    }

    [[noreturn]] void unknown_keyword(PyObject* keyword) const {
        throw py::type_error(std::string(function_) + "() got an unexpected keyword argument " +
                             py::repr(keyword).cast<std::string>() + "; its arguments are " + join(0, names_.size()));
    }

    [[noreturn]] void given_twice(std::size_t i) const {
        throw py::type_error(std::string(function_) + "() got multiple values for argument '" + names_[i] + "'");
    }

    [[noreturn]] void missing(std::size_t i) const {
        throw py::type_error(std::string(function_) + "() missing required argument '" + names_[i] + "'");
    }

    std::size_t positional() const { return positional_; }
    std::size_t required() const { return required_; }

  private:
    std::string join(std::size_t begin, std::size_t end) const {
        std::string text;
        for (std::size_t i = begin; i < end; ++i) {
            text += (i == begin ? "" : ", ") + std::string(names_[i]);
        }
        return text;
    }

    const char* function_;
    std::vector<const char*> names_;
    std::size_t positional_;
    std::size_t required_;
    std::vector<PyObject*> interned_;  // owned for the life of the process, as the module is
};

// The arguments of one call in signature order; an argument not given is a null handle.
class Bound {
  public:
    Bound(const Signature& signature, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
        if (static_cast<std::size_t>(nargs) > signature.positional()) {
            signature.too_many_positional(nargs);
        }
        for (Py_ssize_t i = 0; i < nargs; ++i) {
            values_[static_cast<std::size_t>(i)] = args[i];
        }
        if (kwnames != nullptr) {
            const Py_ssize_t keywords = PyTuple_GET_SIZE(kwnames);
            for (Py_ssize_t k = 0; k < keywords; ++k) {
                PyObject* keyword = PyTuple_GET_ITEM(kwnames, k);
                const std::size_t i = signature.find(keyword);
                if (i == signature.size()) {
                    signature.unknown_keyword(keyword);
                }
                if (values_[i] != nullptr) {
                    signature.given_twice(i);
                }
                values_[i] = args[nargs + k];
            }
        }
        for (std::size_t i = 0; i < signature.required(); ++i) {
            if (values_[i] == nullptr) {
                signature.missing(i);
            }
        }
    }

    py::handle operator[](std::size_t i) const { return values_[i]; }

  private:
    std::array<PyObject*, kMaxArguments> values_{};
};

constexpr std::uint64_t kMaxSeed = std::numeric_limits<std::uint64_t>::max();
constexpr const char* kIndexRange = "4294967296 (2^32)";
constexpr const char* kSeedRange = "18446744073709551615 (2^64 - 1)";

// True for Python's bool and numpy's bool scalar, which are refused where an integer is asked.
inline bool is_bool(PyObject* obj) {
    if (PyBool_Check(obj)) {
        return true;
    }
    const char* type_name = Py_TYPE(obj)->tp_name;
    return std::strcmp(type_name, "numpy.bool") == 0 || std::strcmp(type_name, "numpy.bool_") == 0;
}

// The name of an argument for messages: "count", or "seeds[3]" for an element.
inline std::string arg_name(const char* name, Py_ssize_t element) {
    std::string text(name);
    if (element >= 0) {
        text += "[" + std::to_string(element) + "]";
    }
    return text;
}

[[noreturn]] inline void out_of_range(const char* name, Py_ssize_t element, const char* range, PyObject* value) {
    throw py::value_error(arg_name(name, element) + " must be in 0.." + range + "; got " +
                          py::str(value).cast<std::string>());
}

// An int, or anything with __index__ (numpy integer scalars), as a value in 0..max.
// TypeError for bool, float, str and other non-integers; ValueError outside 0..max.
inline std::uint64_t to_uint(py::handle handle, const char* name, std::uint64_t max, const char* range,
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

inline std::string_view to_str(py::handle handle, const char* name, const char* allowed) {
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

// One of the three dtypes: its name ("float32", "float64", "uint32"), or whatever numpy.dtype() takes
// for it ("f4", "<u4", "double", np.float32, np.dtype("uint32"), float) in native byte order.
inline ppj::DType to_dtype(py::handle handle) {
    constexpr const char* kUnknown = "dtype must be one of float32, float64, uint32; got ";
    constexpr const char* kSpellings =
        " (numpy.dtype() spellings of the three work too: 'f4', 'double', np.uint32, ...)";
    const bool text = PyUnicode_Check(handle.ptr()) != 0;
    if (text) {
        const std::string_view name = to_str(handle, "dtype", "");
        for (const ppj::DType known : {ppj::DType::float32, ppj::DType::float64, ppj::DType::uint32}) {
            if (name == ppj::dtype_name(known)) {
                return known;
            }
        }
    }
    if (handle.is_none()) {
        throw py::type_error("dtype must be one of 'float32', 'float64', 'uint32' (or the numpy dtype); got None");
    }
    py::dtype dtype;
    try {
        dtype = py::dtype::from_args(py::reinterpret_borrow<py::object>(handle));
    } catch (py::error_already_set&) {
        if (text) {  // a name numpy does not know either
            throw py::value_error(kUnknown + py::repr(handle).cast<std::string>() + kSpellings);
        }
        throw py::type_error(
            std::string("dtype must be one of 'float32', 'float64', 'uint32' (or the numpy dtype); got ") +
            py::repr(handle).cast<std::string>());
    }
    const auto name = dtype.attr("name").cast<std::string>();
    for (const ppj::DType known : {ppj::DType::float32, ppj::DType::float64, ppj::DType::uint32}) {
        if (name == ppj::dtype_name(known)) {
            if (!dtype.attr("isnative").cast<bool>()) {
                throw py::value_error("dtype must be in native byte order; got " + py::str(dtype).cast<std::string>());
            }
            return known;
        }
    }
    std::string given = "'" + name + "'";
    if (text && py::str(handle).cast<std::string>() != name) {
        given = py::repr(handle).cast<std::string>() + " (numpy: " + name + ")";
    }
    throw py::value_error(kUnknown + given + kSpellings);
}

// One of the algorithms, by name ("pj-1", "pmj02-1", "sobol-1").
inline ppj::Algorithm to_algorithm(py::handle handle) {
    return ppj::parse_algorithm(to_str(handle, "algorithm", "'pj-1', 'pmj02-1', 'sobol-1'"));  // ValueError naming them
}

// dimensions: None (or not given) for the plain shape, else an integer in 1..64 (not bool).
inline std::uint32_t to_dimensions(py::handle handle) {
    if (!handle || handle.is_none()) {
        return 0;
    }
    PyObject* obj = handle.ptr();
    if (is_bool(obj)) {
        throw py::type_error("dimensions must be an integer in 1..64 or None, not bool");
    }
    PyObject* converted = PyNumber_Index(obj);
    if (converted == nullptr) {
        if (!PyErr_ExceptionMatches(PyExc_TypeError)) {
            throw py::error_already_set();
        }
        PyErr_Clear();
        throw py::type_error(std::string("dimensions must be an integer in 1..64 or None; got ") +
                             Py_TYPE(obj)->tp_name);
    }
    const auto index = py::reinterpret_steal<py::object>(converted);
    int overflow = 0;
    const long long value = PyLong_AsLongLongAndOverflow(converted, &overflow);
    if (value == -1 && PyErr_Occurred() != nullptr) {
        throw py::error_already_set();
    }
    if (overflow != 0) {
        throw py::value_error("dimensions must be in 1..64; got " + py::str(index).cast<std::string>());
    }
    return ppj::check_dimensions(value);  // InvalidArgument (ValueError) naming 1..64
}

// Checks the name against the registry's list before anything is allocated (the registry
// would say the same, later).
inline std::string_view to_backend(py::handle handle) {
    const std::string_view name = to_str(handle, "backend", "'cpu-reference', 'cpu', 'vulkan', 'auto'");
    for (const auto& known : ppj::backend_names()) {
        if (name == known) {
            return name;
        }
    }
    (void)ppj::backend(name);  // throws InvalidArgument naming the allowed values
    return name;
}

}  // namespace ppj_python
