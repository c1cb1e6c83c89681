// What a solve shares with the threads around it: Progress (counts to report, a request to
// stop, answered by throwing Cancelled) and for_blocks (work shared among a few threads).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

namespace geodesia {

struct Cancelled : std::runtime_error {
    Cancelled() : std::runtime_error("cancelled") {}
};

// Shared with the thread that waits for a solve: progress to report, and a request to stop.
// A solve run in the calling thread gets one with a poll hook instead (the bindings' Ctrl-C
// check): stop_requested calls it on the thread that set it, at most every kPollInterval, so
// a solve shorter than that never calls it and a longer one calls it ten times a second.
struct Progress {
    static constexpr std::chrono::milliseconds kPollInterval{100};

    std::atomic<int64_t> done{0};   // accepted points (fast marching) or sweeps (iterative)
    std::atomic<int64_t> total{0};  // open grid points (fast marching) or 0
    std::atomic<bool> cancel{false};

    // Polls poll() (true: stop) from this thread from now on; other threads see only cancel.
    void set_poll(bool (*poll)()) {
        poll_ = poll;
        owner_ = std::this_thread::get_id();
        next_poll_ = std::chrono::steady_clock::now() + kPollInterval;
    }

    // True once cancel is set or the poll hook answers true (which then sets cancel, so that
    // the other threads of the solve stop too).
    bool stop_requested() {
        if (cancel.load(std::memory_order_relaxed)) return true;
        if (!poll_ || std::this_thread::get_id() != owner_) return false;
        const auto now = std::chrono::steady_clock::now();
        if (now < next_poll_) return false;
        next_poll_ = now + kPollInterval;
        if (!poll_()) return false;
        cancel.store(true);
        return true;
    }

    // Called by the solvers every so often: publish the count, stop if asked to.
    void report(int64_t n) {
        done.store(n, std::memory_order_relaxed);
        if (stop_requested()) throw Cancelled();
    }

   private:
    bool (*poll_)() = nullptr;
    std::thread::id owner_{};
    std::chrono::steady_clock::time_point next_poll_{};
};

// Runs work(b) for b in [0, blocks) on up to max_threads threads (fewer when the machine has
// fewer cores or no thread can be started); work returns false to stop the others early.
template <class Work>
void for_blocks(int64_t blocks, unsigned max_threads, Work&& work) {
    std::atomic<int64_t> next{0};
    std::atomic<bool> stop{false};
    const auto run = [&] {
        for (int64_t b; !stop.load(std::memory_order_relaxed) && (b = next.fetch_add(1)) < blocks;)
            if (!work(b)) stop = true;
    };
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const unsigned nt = static_cast<unsigned>(std::min<int64_t>({hw, max_threads, blocks}));
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < nt; ++t) {
        try {
            pool.emplace_back(run);
        } catch (const std::system_error&) {
            break;
        }
    }
    run();
    for (auto& t : pool) t.join();
}

// for_blocks, stopping between blocks when progress asks (then Cancelled is thrown once
// every thread is back); work(b) returns nothing.
template <class Work>
void for_blocks_cancellable(int64_t blocks, unsigned max_threads, Progress* progress, Work&& work) {
    std::atomic<bool> cancelled{false};
    for_blocks(blocks, max_threads, [&](int64_t b) {
        if (progress && progress->stop_requested()) {
            cancelled = true;
            return false;
        }
        work(b);
        return true;
    });
    if (cancelled) throw Cancelled();
}

}  // namespace geodesia
