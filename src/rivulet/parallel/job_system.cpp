#include "parallel/job_system.h"

namespace rivulet {

ThreadPoolJobSystem::ThreadPoolJobSystem(int threads) {
    if (threads <= 0) threads = static_cast<int>(std::thread::hardware_concurrency());
    if (threads <= 0) threads = 1;
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { worker_loop(); });
}

ThreadPoolJobSystem::~ThreadPoolJobSystem() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
}

// Claims tasks until none are left. Only called while fn_ and task_count_ are fixed: run() does not
// return, and so cannot start another run, until every worker that entered here has left.
void ThreadPoolJobSystem::drain() {
    size_t done_here = 0;
    for (;;) {
        const size_t t = next_task_.fetch_add(1, std::memory_order_relaxed);
        if (t >= task_count_) break;
        (*fn_)(t);
        ++done_here;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    finished_tasks_ += done_here;
}

void ThreadPoolJobSystem::run(size_t task_count, const std::function<void(size_t)>& fn) {
    if (task_count == 0) return;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        fn_ = &fn;
        task_count_ = task_count;
        finished_tasks_ = 0;
        next_task_.store(0, std::memory_order_relaxed);
        ++generation_;
    }
    wake_.notify_all();
    drain();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_tasks_ == task_count_ && active_workers_ == 0; });
    fn_ = nullptr;
}

void ThreadPoolJobSystem::worker_loop() {
    uint64_t seen = 0;
    for (;;) {
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || (generation_ != seen && fn_ != nullptr); });
            if (stop_) return;
            seen = generation_;
            ++active_workers_;
        }
        drain();
        {
            std::lock_guard<std::mutex> lock(mutex_);
            --active_workers_;
        }
        done_.notify_all();
    }
}

}  // namespace rivulet
