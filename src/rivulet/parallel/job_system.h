// Injected parallelism. Every parallel loop in Rivulet goes through a JobSystem, so the same code runs
// single-threaded (the WebAssembly build without threads), on a native thread pool, or on Emscripten
// pthreads.
//
//     rivulet::ThreadPoolJobSystem pool(2);
//     rivulet::parallel_for(pool, n, 256, [&](size_t begin, size_t end) {
//         for (size_t i = begin; i < end; ++i) out[i] = f(i);
//     });
//
// Work is cut into fixed chunks of `grain` items that do not depend on the thread count, so a reduction
// that combines per-chunk partial results in chunk order gives the same answer with 1 or N threads.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rivulet {

/// Runs `task_count` independent tasks, numbered 0..task_count-1, and returns when all are done.
class JobSystem {
public:
    virtual ~JobSystem() = default;
    /// Number of threads that execute tasks (1 for the serial implementation).
    virtual int thread_count() const = 0;
    /// Runs fn(task) for every task in [0, task_count); blocks until all have finished.
    virtual void run(size_t task_count, const std::function<void(size_t)>& fn) = 0;
};

/// Runs every task on the calling thread, in order. Bit-for-bit deterministic.
class SerialJobSystem final : public JobSystem {
public:
    int thread_count() const override { return 1; }
    void run(size_t task_count, const std::function<void(size_t)>& fn) override {
        for (size_t t = 0; t < task_count; ++t) fn(t);
    }
};

/// A fixed pool of worker threads; the calling thread takes tasks too.
class ThreadPoolJobSystem final : public JobSystem {
public:
    /// Starts `threads` - 1 workers (threads <= 0 means std::thread::hardware_concurrency()).
    explicit ThreadPoolJobSystem(int threads);
    ~ThreadPoolJobSystem() override;
    ThreadPoolJobSystem(const ThreadPoolJobSystem&) = delete;
    ThreadPoolJobSystem& operator=(const ThreadPoolJobSystem&) = delete;

    int thread_count() const override { return static_cast<int>(workers_.size()) + 1; }
    void run(size_t task_count, const std::function<void(size_t)>& fn) override;

private:
    void worker_loop();
    void drain();

    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::condition_variable done_;
    const std::function<void(size_t)>* fn_ = nullptr;
    size_t task_count_ = 0;
    std::atomic<size_t> next_task_{0};
    size_t finished_tasks_ = 0;
    int active_workers_ = 0;  // workers inside drain() for the current run
    uint64_t generation_ = 0;
    bool stop_ = false;
};

/// Calls body(begin, end) over [0, n) in chunks of `grain` items, in parallel through `jobs`.
template <class Body>
void parallel_for(JobSystem& jobs, size_t n, size_t grain, Body&& body) {
    if (n == 0) return;
    if (grain == 0) grain = 1;
    const size_t chunks = (n + grain - 1) / grain;
    if (chunks == 1 || jobs.thread_count() == 1) {
        for (size_t c = 0; c < chunks; ++c) body(c * grain, c * grain + grain < n ? c * grain + grain : n);
        return;
    }
    const std::function<void(size_t)> fn = [&](size_t c) {
        const size_t begin = c * grain;
        const size_t end = begin + grain < n ? begin + grain : n;
        body(begin, end);
    };
    jobs.run(chunks, fn);
}

/// Number of chunks parallel_for uses for n items: the size of a per-chunk partial-result array.
inline size_t chunk_count(size_t n, size_t grain) { return n == 0 ? 0 : (n + grain - 1) / grain; }

}  // namespace rivulet
