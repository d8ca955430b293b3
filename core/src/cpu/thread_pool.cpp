#include "thread_pool.hpp"

#include "environment.hpp"

#include <chrono>
#include <cstdlib>
#include <exception>

#if defined(__linux__)
#include <sched.h>
#endif
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace ppj {
namespace {

// How long a worker keeps looking for the next run before it sleeps, and how long run() spins
// for the last task before it sleeps. Short: a spinning thread takes a core from others.
constexpr auto kSpin = std::chrono::microseconds(50);

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#else
    std::this_thread::yield();
#endif
}

unsigned processors() {
#if defined(__linux__)
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof(set), &set) == 0) {
        const int n = CPU_COUNT(&set);
        if (n > 0) {
            return static_cast<unsigned>(n);
        }
    }
#endif
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : n;
}

}  // namespace

ThreadPool::ThreadPool(unsigned threads) {
    if (threads == 0) {
        threads = processors();
    }
    workers_.reserve(threads - 1);
    for (unsigned i = 1; i < threads; ++i) {
        workers_.emplace_back([this] { worker_loop(); });
    }
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
        generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    for (auto& worker : workers_) {
        worker.join();
    }
}

void ThreadPool::drain(std::uint32_t generation, std::size_t tasks, TaskFn fn, void* context) {
    const std::uint64_t tag = std::uint64_t{generation} << 32;
    std::uint64_t current = next_.load(std::memory_order_relaxed);
    for (;;) {
        if ((current & ~std::uint64_t{0xFFFFFFFF}) != tag || (current & 0xFFFFFFFF) >= tasks) {
            return;
        }
        if (!next_.compare_exchange_weak(current, current + 1, std::memory_order_acq_rel, std::memory_order_relaxed)) {
            continue;
        }
        const std::size_t index = static_cast<std::size_t>(current & 0xFFFFFFFF);
        try {
            fn(context, index);
        } catch (...) {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!error_) {
                error_ = std::current_exception();
            }
        }
        if (finished_.fetch_add(1, std::memory_order_acq_rel) + 1 == tasks) {
            std::lock_guard<std::mutex> lock(mutex_);
            done_.notify_all();
        }
        current = next_.load(std::memory_order_relaxed);
    }
}

void ThreadPool::worker_loop() {
    std::uint32_t seen = 0;
    for (;;) {
        // A short spin catches the next level of the same request without a sleep and a wake.
        const auto until = std::chrono::steady_clock::now() + kSpin;
        while (generation_.load(std::memory_order_acquire) == seen && std::chrono::steady_clock::now() < until) {
            cpu_relax();
        }
        TaskFn fn;
        void* context;
        std::size_t tasks;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || generation_.load(std::memory_order_relaxed) != seen; });
            if (stop_) {
                return;
            }
            seen = generation_.load(std::memory_order_relaxed);
            fn = fn_;
            context = context_;
            tasks = tasks_;
        }
        if (fn != nullptr) {
            drain(seen, tasks, fn, context);
        }
    }
}

void ThreadPool::run_erased(std::size_t tasks, TaskFn fn, void* context) {
    std::lock_guard<std::mutex> run_lock(run_mutex_);
    std::uint32_t generation;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        fn_ = fn;
        context_ = context;
        tasks_ = tasks;
        error_ = nullptr;
        finished_.store(0, std::memory_order_relaxed);
        generation = generation_.load(std::memory_order_relaxed) + 1;
        next_.store(std::uint64_t{generation} << 32, std::memory_order_relaxed);
        generation_.store(generation, std::memory_order_release);
    }
    wake_.notify_all();
    drain(generation, tasks, fn, context);
    const auto until = std::chrono::steady_clock::now() + kSpin;
    while (finished_.load(std::memory_order_acquire) != tasks && std::chrono::steady_clock::now() < until) {
        cpu_relax();
    }
    std::exception_ptr error;
    {
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [&] { return finished_.load(std::memory_order_acquire) == tasks; });
        error = error_;
        fn_ = nullptr;
        context_ = nullptr;
        tasks_ = 0;
    }
    if (error) {
        std::rethrow_exception(error);
    }
}

ThreadPool& cpu_pool() {
    static ThreadPool pool(
        []() -> unsigned { return static_cast<unsigned>(env_number("PPJ_CPU_THREADS", 1, 1024).value_or(0)); }());
    return pool;
}

}  // namespace ppj
