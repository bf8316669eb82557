// SPDX-License-Identifier: MIT
#pragma once
// A plain std::thread pool and the executor adapter that runs anim's multi-controller calls
// (evaluate_bones, update_controllers, update_and_evaluate_bones) on it (docs/executors.md).
// Optional: the umbrella header does not include it. It needs only the standard library
// (and a thread library to link, e.g. CMake's Threads::Threads), and none of anim's own
// headers, so it also works next to the single header.
//
// No allocation per call: the pool keeps a pointer to the caller's job and a plain function
// that knows its type (the job lives on the caller's stack and outlives the call, because
// run() waits for every worker). A std::function would allocate once per frame as soon as
// the job's captures exceed its small-buffer size.
//
// A job that throws (built with exceptions): the jobs not started yet are skipped, the call
// waits for the running ones and then rethrows the first exception on the calling thread,
// and the pool stays usable. Without this a throw on the calling thread would leave the
// workers running a job that no longer exists, and one on a worker would end the program.

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace anim {

class thread_pool {
public:
    /// Starts `workers` threads; the thread that calls parallel_for works too, so a pool of
    /// one worker runs jobs on two threads and a pool of none runs them on the caller alone.
    explicit thread_pool(unsigned workers = std::max(1u, std::thread::hardware_concurrency())) {
        threads_.reserve(workers);
#if defined(__cpp_exceptions)
        try {
            for (unsigned i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
        } catch (...) {
            stop();  // the threads already started must be joined before they are destroyed
            throw;
        }
#else
        for (unsigned i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
#endif
    }
    ~thread_pool() { stop(); }
    thread_pool(const thread_pool&) = delete;
    thread_pool& operator=(const thread_pool&) = delete;

    std::size_t size() const noexcept { return threads_.size(); }

    /// Runs job(i) for i in [0, count) on the workers and the calling thread; blocks until
    /// done. Calls from several threads take turns. A job that calls parallel_for of the pool
    /// that runs it gets the inner loop run in place, on its own thread (the workers are
    /// busy with the outer call, waiting for them would never end).
    template <class Job>
    void parallel_for(std::size_t count, const Job& job) {
        if (count == 0) return;
        if (running_here() == this) {
            for (std::size_t i = 0; i < count; ++i) job(i);
            return;
        }
        const erased_job erased{std::addressof(job),
                                [](const void* j, std::size_t i) { (*static_cast<const Job*>(j))(i); }};
        const std::lock_guard turn(call_mutex_);
        {
            std::lock_guard lock(mutex_);
            job_ = &erased;
            count_ = count;
            next_.store(0);
            failed_.store(false);
            pending_ = count;
            ++generation_;
        }
        wake_.notify_all();
        const std::size_t finished = drain(erased, count);
        std::unique_lock lock(mutex_);
        pending_ -= finished;
        // Also wait for workers still inside drain(), so none can touch `job` after we return.
        done_.wait(lock, [this] { return pending_ == 0 && active_ == 0; });
        job_ = nullptr;
#if defined(__cpp_exceptions)
        if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
#endif
    }

private:
    /// The caller's job without its type: an object pointer and a function that restores it.
    struct erased_job {
        const void* object;
        void (*call)(const void*, std::size_t);
    };

    /// Runs the indices it claims; returns how many it claimed, run or skipped after a throw,
    /// so that the pending count still reaches zero.
    std::size_t drain(const erased_job& job, std::size_t count) noexcept {
        const thread_pool* const outer = std::exchange(running_here(), this);
        std::size_t finished = 0;
        for (std::size_t i; (i = next_.fetch_add(1)) < count;) {
            if (!failed_.load(std::memory_order_relaxed)) run_one(job, i);
            ++finished;
        }
        running_here() = outer;
        return finished;
    }

    /// The pool whose job this thread is running, if any.
    static const thread_pool*& running_here() noexcept {
        thread_local const thread_pool* pool = nullptr;
        return pool;
    }

    void stop() noexcept {
        {
            std::lock_guard lock(mutex_);
            stopping_ = true;
        }
        wake_.notify_all();
        for (auto& t : threads_) t.join();
    }

    void run_one(const erased_job& job, std::size_t i) noexcept {
#if defined(__cpp_exceptions)
        try {
            job.call(job.object, i);
        } catch (...) {
            failed_.store(true, std::memory_order_relaxed);
            std::lock_guard lock(mutex_);
            if (!error_) error_ = std::current_exception();
        }
#else
        job.call(job.object, i);
#endif
    }

    void work() {
        std::size_t seen = 0;
        for (;;) {
            const erased_job* job;
            std::size_t count;
            {
                std::unique_lock lock(mutex_);
                wake_.wait(lock, [&] { return stopping_ || (generation_ != seen && job_ != nullptr); });
                if (stopping_) return;
                seen = generation_;
                job = job_;
                count = count_;
                ++active_;
            }
            const std::size_t finished = drain(*job, count);
            std::lock_guard lock(mutex_);
            pending_ -= finished;
            --active_;
            if (pending_ == 0 && active_ == 0) done_.notify_all();
        }
    }

    std::vector<std::thread> threads_;
    std::mutex call_mutex_;  ///< held for the whole of one parallel_for
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const erased_job* job_ = nullptr;
    std::size_t count_ = 0;
    std::atomic<std::size_t> next_{0};
    std::atomic<bool> failed_{false};  ///< a job of the current call threw: skip the rest
    std::exception_ptr error_;         ///< the first exception of the current call (guarded by mutex_)
    std::size_t pending_ = 0;
    std::size_t active_ = 0;
    std::size_t generation_ = 0;
    bool stopping_ = false;
};

/// The executor over a pool: anim::evaluate_bones(controllers, anim::thread_pool_executor{pool}).
/// It splits [0, count) into contiguous chunks, so each job index runs exactly once, and
/// forwards the first exception of a job to the caller.
struct thread_pool_executor {
    thread_pool& pool;

    template <class Job>
    void run(std::size_t count, Job&& job) const {
        // A few chunks per thread: one indirect call and one atomic per chunk rather than
        // per skeleton, while still balancing uneven skeletons.
        const std::size_t chunks = std::min(count, (pool.size() + 1) * 4);
        if (chunks == 0) return;
        const std::size_t per_chunk = (count + chunks - 1) / chunks;
        const auto f = [&](std::size_t c) {
            const std::size_t end = std::min(count, (c + 1) * per_chunk);
            for (std::size_t i = c * per_chunk; i < end; ++i) job(i);
        };
        pool.parallel_for(chunks, f);
    }
};

}  // namespace anim
