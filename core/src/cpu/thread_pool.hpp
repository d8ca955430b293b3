// thread_pool.hpp - a fixed pool of worker threads, made once, for data-parallel loops.
//
// run() hands out task indices through one atomic counter (no lock per task) and passes the
// task by reference (no allocation). Workers spin for a few tens of microseconds after a run
// before they sleep, so back-to-back runs (the levels of one request) do not pay a wake-up each.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace ppj {

class ThreadPool {
  public:
    // threads = 0: one per processor this process may run on.
    explicit ThreadPool(unsigned threads = 0);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    // Workers plus the calling thread.
    unsigned size() const noexcept { return static_cast<unsigned>(workers_.size()) + 1; }

    // Runs task(i) for i in [0, tasks) on the workers and the calling thread; returns when all
    // are done. The first exception thrown by a task is rethrown here. Concurrent calls from
    // several threads are serialised. One task, or a pool of one thread, runs inline.
    template <typename F>
    void run(std::size_t tasks, F&& task) {
        if (tasks == 0) {
            return;
        }
        if (tasks == 1 || workers_.empty()) {
            for (std::size_t i = 0; i < tasks; ++i) {
                task(i);
            }
            return;
        }
        using Fn = std::remove_reference_t<F>;
        run_erased(
            tasks, [](void* context, std::size_t i) { (*static_cast<Fn*>(context))(i); },
            const_cast<void*>(static_cast<const void*>(&task)));
    }

  private:
    using TaskFn = void (*)(void*, std::size_t);

    void run_erased(std::size_t tasks, TaskFn fn, void* context);
    void worker_loop();
    // Takes tasks of run `generation` until none are left.
    void drain(std::uint32_t generation, std::size_t tasks, TaskFn fn, void* context);

    std::vector<std::thread> workers_;
    std::mutex run_mutex_;  // one run() at a time
    std::mutex mutex_;      // guards the run's description below and the sleeping
    std::condition_variable wake_;
    std::condition_variable done_;
    TaskFn fn_ = nullptr;
    void* context_ = nullptr;
    std::size_t tasks_ = 0;
    std::exception_ptr error_;
    bool stop_ = false;
    // (generation << 32) | next task index: a worker of an earlier run cannot take a task of a
    // later one.
    std::atomic<std::uint64_t> next_{0};
    std::atomic<std::uint32_t> generation_{0};
    std::atomic<std::size_t> finished_{0};
};

// The process-wide pool of the cpu backend: PPJ_CPU_THREADS threads (1..1024) when set,
// else one per processor this process may run on.
ThreadPool& cpu_pool();

}  // namespace ppj
