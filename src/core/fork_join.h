#pragma once
// ForkJoin: tells ThreadSanitizer what a tbb::parallel_for guarantees. A no-op in any other build.
//
// Debian's libtbb is not built with TSan, so TSan does not see the synchronisation inside it:
// that the caller's writes before tbb::parallel_for happen before every call of the body, and
// that every call of the body happens before parallel_for returns. Without that, each worker's
// first read of data the caller prepared, and the caller's read of what the workers wrote, is
// reported as a race (google/sanitizers#1004, oneTBB#358: TSan needs an instrumented TBB). The
// calls below are TSan's own annotations (__tsan_release/__tsan_acquire) of exactly these two
// edges, no more, so a race between two calls of the body is still reported. What TBB does
// inside its own headers (splitting ranges, its task objects) is suppressed in
// scripts/sanitizers/tsan.supp, for the same reason.
//
// Use, around every tbb::parallel_for over mdlc's data:
//     ForkJoin fj;                                       // the fork: the caller's writes so far
//     tbb::parallel_for(a, b, fj.body([&](int i) {...}));
//     fj.join();                                         // the join: the body's writes
// body() must be called after the caller's last write the body reads (the fork is there).

#if defined(__SANITIZE_THREAD__)
#define MDLC_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define MDLC_TSAN 1
#endif
#endif

#ifdef MDLC_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace mdlc {

class ForkJoin {
  public:
    /// The body to give tbb::parallel_for: f, after the fork and before the join.
    template <class F>
    auto body(F&& f) {
#ifdef MDLC_TSAN
        __tsan_release(&fork_);
        return [this, &f](auto&&... args) {
            __tsan_acquire(&fork_);
            f(static_cast<decltype(args)&&>(args)...);
            __tsan_release(&join_);
        };
#else
        return [&f](auto&&... args) { f(static_cast<decltype(args)&&>(args)...); };
#endif
    }
    /// After parallel_for has returned: the caller now sees every write of the body.
    void join() {
#ifdef MDLC_TSAN
        __tsan_acquire(&join_);
#endif
    }

  private:
    // Only their addresses are used (TSan's synchronisation objects); unused in other builds.
    [[maybe_unused]] char fork_ = 0;
    [[maybe_unused]] char join_ = 0;
};

}  // namespace mdlc
