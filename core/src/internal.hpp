// internal.hpp - the one door into the core's internals for the programs beside the core (the
// benchmark ppj_core_bench): everything it uses beyond the public headers comes through here, so
// what the benchmark depends on inside the core is this list.
//
//   request.hpp          ppj::request_of: a Request from its fields
//   memory.hpp           the sample buffers as the Python package allocates them (huge pages)
//   output.hpp           the dtypes' sizes and conversions
//   cpu/cpu_kernels.hpp  ppj::cpu::best_kernels() and ppj::cpu::generate (cpu on a pool of one)
//   cpu/thread_pool.hpp  ppj::ThreadPool
//   cpu/cpu_model.hpp    ppj::cpu_model(), as backend "cpu" names its device
//   vulkan/context.hpp   ppj::vk::Context, the backend's own instance and device (one-time costs)
//   vulkan/validation.hpp ppj::vulkan_setup_times(), the backend's own one-time cost breakdown
// The Vulkan two come with PPJ_INTERNAL_VULKAN=1 (a core built with Vulkan): they need the Vulkan
// headers (ppj_core_internal gives them) but not the loader, which the context opens at run time.
#pragma once

#include "cpu/cpu_kernels.hpp"
#include "cpu/cpu_model.hpp"
#include "cpu/thread_pool.hpp"
#include "memory.hpp"
#include "output.hpp"
#include "ppj/ppj.hpp"
#include "request.hpp"

#if defined(PPJ_INTERNAL_VULKAN) && PPJ_INTERNAL_VULKAN
#include "vulkan/context.hpp"
#include "vulkan/validation.hpp"
#endif
