// The ThreadSanitizer run's canary (tests/CMakeLists.txt, MDLC_SANITIZE=thread): a data race that
// mdlc's code could make, two calls of a tbb::parallel_for body writing one variable, the way
// mdlc runs every parallel loop (core/fork_join.h). ctest expects TSan's report of it, with this
// file in the report. So the suppressions of scripts/sanitizers/tsan.supp (TBB's and Embree's
// internals) and the fork/join annotations are shown not to hide a race in mdlc's own code: if
// a suppression grew to match it, this test would fail.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "core/fork_join.h"

namespace {
long shared_total = 0;  // written by every call of the body, unsynchronised: the race
}

int main() {
    tbb::task_arena arena(2);
    std::atomic<int> started{0}, written{0};
    arena.execute([&] {
        mdlc::ForkJoin fj;
        tbb::parallel_for(0, 2, fj.body([&](int i) {
            // Each of the two calls waits (up to 2 s) until the other has started, so that
            // they run on two threads at once whatever the scheduler does.
            started.fetch_add(1, std::memory_order_relaxed);
            auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
            while (started.load(std::memory_order_relaxed) < 2 &&
                   std::chrono::steady_clock::now() < until)
                std::this_thread::yield();
            // Then one writes first and the other after it, ordered by a relaxed atomic only,
            // which gives no happens-before: the race TSan must report. (Two writes at the
            // same instant were missed on a quiet 2-core machine, 6 runs in 6: TSan checks an
            // access against the shadow the other thread has stored, and both were in flight.)
            if (i == 1)
                while (written.load(std::memory_order_relaxed) == 0 &&
                       std::chrono::steady_clock::now() < until + std::chrono::seconds(2))
                    std::this_thread::yield();
            shared_total += i + 1;
            written.store(1, std::memory_order_relaxed);
        }),
                          tbb::simple_partitioner());
        fj.join();
    });
    std::printf("tsan_canary: total %ld\n", shared_total);
    return 0;
}
