#include "thread_pool.hpp"

#include <exception>

namespace ppj {

ThreadPool::ThreadPool(unsigned threads) {
    if (threads == 0) {
        threads = std::thread::hardware_concurrency();
    }
    if (threads == 0) {
        threads = 1;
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
    }
    wake_.notify_all();
    for (auto& worker : workers_) {
        worker.join();
    }
}

// Takes tasks until none are left. Called with mutex_ unlocked.
// `generation` is the run the caller joined: a worker never takes a task of a later run with
// the function of an earlier one.
void ThreadPool::drain(const std::function<void(std::size_t)>& task, std::size_t generation) {
    for (;;) {
        std::size_t index;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (generation != generation_ || next_ >= tasks_) {
                return;
            }
            index = next_++;
        }
        try {
            task(index);
        } catch (...) {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!error_) {
                error_ = std::current_exception();
            }
        }
        std::lock_guard<std::mutex> lock(mutex_);
        if (++finished_ == tasks_) {
            done_.notify_all();
        }
    }
}

void ThreadPool::worker_loop() {
    std::size_t seen = 0;
    for (;;) {
        const std::function<void(std::size_t)>* task;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
            if (stop_) {
                return;
            }
            seen = generation_;
            task = task_;
        }
        if (task != nullptr) {
            drain(*task, seen);
        }
    }
}

void ThreadPool::run(std::size_t tasks, const std::function<void(std::size_t)>& task) {
    if (tasks == 0) {
        return;
    }
    if (tasks == 1 || workers_.empty()) {
        for (std::size_t i = 0; i < tasks; ++i) {
            task(i);
        }
        return;
    }
    std::lock_guard<std::mutex> run_lock(run_mutex_);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        task_ = &task;
        tasks_ = tasks;
        next_ = 0;
        finished_ = 0;
        error_ = nullptr;
        ++generation_;
    }
    wake_.notify_all();
    drain(task, generation_);
    std::exception_ptr error;
    {
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [&] { return finished_ == tasks_; });
        error = error_;
        tasks_ = 0;
        task_ = nullptr;
    }
    if (error) {
        std::rethrow_exception(error);
    }
}

ThreadPool& cpu_pool() {
    static ThreadPool pool;
    return pool;
}

}  // namespace ppj
