// frames.hpp - ppj._core.generate_frame (frames.cpp): a frame's samples, every pixel's from the
// frame's one sequence (ppj/frame.hpp).
#pragma once

#include <pybind11/pybind11.h>

#include "arguments.hpp"

namespace ppj_python {

extern Signature generate_frame_signature;
extern const char* const kGenerateFrameDoc;

pybind11::object generate_frame(const Bound& args);

}  // namespace ppj_python
