// buffers.hpp - the arrays the functions of ppj._core return: numpy dtypes of the core's, and
// sample buffers owned by a capsule (memory.hpp's blocks, given back when the array goes away).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

#include "memory.hpp"
#include "ppj/ppj.hpp"

namespace ppj_python {

namespace py = pybind11;

inline py::dtype numpy_dtype(ppj::DType dtype) {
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

// A buffer for `bytes` of samples (memory.hpp: from 4 MiB aligned to 2 MiB with huge-page advice,
// so its first touch faults once per 2 MiB, and a spare block of a close size when one was kept),
// owned by a capsule that gives it back (kept as a spare or freed) when the array goes away.
struct Buffer {
    void* data;
    py::capsule owner;
};

inline constexpr const char* kSamplesCapsule = "ppj.samples";

// The capsule's context is the block's size (the spares need it); errors of the moment are kept.
inline void give_back_samples(PyObject* capsule) {
    PyObject* type = nullptr;
    PyObject* value = nullptr;
    PyObject* traceback = nullptr;
    PyErr_Fetch(&type, &value, &traceback);
    ppj::memory::Block block;
    block.data = PyCapsule_GetPointer(capsule, kSamplesCapsule);
    block.size = reinterpret_cast<std::uintptr_t>(PyCapsule_GetContext(capsule));
    block.alignment = block.size >= 2 * ppj::memory::kHugePage ? ppj::memory::kHugePage : 0;
    ppj::memory::recycle(block);
    PyErr_Restore(type, value, traceback);
}

inline Buffer allocate(std::size_t bytes) {
    const ppj::memory::Block block = ppj::memory::reuse_or_allocate(bytes);
    if (block.data == nullptr) {
        PyErr_Format(PyExc_MemoryError, "cannot allocate %zu bytes for the samples", bytes);
        throw py::error_already_set();
    }
    PyObject* capsule = PyCapsule_New(block.data, kSamplesCapsule, give_back_samples);
    if (capsule == nullptr || PyCapsule_SetContext(capsule, reinterpret_cast<void*>(block.size)) != 0) {
        Py_XDECREF(capsule);  // its destructor gives the block back (context 0: freed)
        if (capsule == nullptr) {
            ppj::memory::release(block.data);
        }
        throw py::error_already_set();
    }
    return {block.data, py::reinterpret_steal<py::capsule>(capsule)};
}

inline std::string shape_text(const py::array& array) {
    std::string text = "(";
    for (py::ssize_t i = 0; i < array.ndim(); ++i) {
        text += (i == 0 ? "" : ", ") + std::to_string(array.shape(i));
    }
    return text + (array.ndim() == 1 ? ",)" : ")");
}

}  // namespace ppj_python
