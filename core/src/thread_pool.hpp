// thread_pool.hpp - a fixed pool of worker threads, made once, for data-parallel loops.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ppj {

class ThreadPool {
  public:
    // threads = 0: one per hardware thread.
    explicit ThreadPool(unsigned threads = 0);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    // Workers plus the calling thread.
    unsigned size() const noexcept { return static_cast<unsigned>(workers_.size()) + 1; }

    // Runs task(i) for i in [0, tasks) on the workers and the calling thread; returns when all
    // are done. The first exception thrown by a task is rethrown here. Concurrent calls from
    // several threads are serialised.
    void run(std::size_t tasks, const std::function<void(std::size_t)>& task);

  private:
    void worker_loop();
    void drain(const std::function<void(std::size_t)>& task, std::size_t generation);

    std::vector<std::thread> workers_;
    std::mutex run_mutex_;  // one run() at a time
    std::mutex mutex_;
    std::condition_variable wake_;
    std::condition_variable done_;
    const std::function<void(std::size_t)>* task_ = nullptr;
    std::size_t tasks_ = 0;
    std::size_t next_ = 0;
    std::size_t finished_ = 0;
    std::size_t generation_ = 0;
    std::exception_ptr error_;
    bool stop_ = false;
};

// The process-wide pool of the cpu backend.
ThreadPool& cpu_pool();

}  // namespace ppj
