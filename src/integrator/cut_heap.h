#pragma once
// The bookkeeping of a cut shared by lightcuts and MDLC: a max-heap of the inexact nodes keyed
// by the luminance of their error bound, the exact part of the estimate (leaves and nodes whose
// bound is exactly zero), the running estimate and, for the rss rule, the running Σ bound². The
// stopping test is relative to the running estimate plus the emission seen directly, and to
// at least the stop's floor (CutStop::floor).
//
// Entry: any struct with `float key` (bound luminance) and `Rgb est` (the node's estimate).
//
// Non-finite values: a NaN or infinite bound is not a bound. Such a node is counted and keyed
// as the largest float, so it is refined first, and never counted as exact (a NaN fails
// `key > 0`, which would otherwise have summed it as exact). A non-finite estimate is counted
// and dropped, so that one degenerate pair cannot turn its pixel into NaN; the count reaches
// the statistics (PixelCounters::nonFinite).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/color.h"
#include "integrator/cut_rule.h"

namespace mdlc::integrator {

template <class Entry>
class CutHeap {
  public:
    /// Starts a new cut. known: radiance of the pixel (or gather point) that is known exactly
    /// and is not part of the cut, i.e. emission seen directly. It counts in the total the
    /// threshold is relative to (the error target is relative to what the pixel shows), not in
    /// estimate(). Without it, a gather point on an emitter that the other lights barely reach
    /// (a ceiling panel, in the plane of the others) is refined against a reflected estimate
    /// far below what its pixel shows.
    void clear(const Rgb& known = Rgb(0.f)) {
        heap_.clear();
        entries_.clear();
        known_ = known;
        exact_ = heapSum_ = Rgb(0.f);
        sumSq_ = 0;
        size_ = 0;
        nonFinite_ = 0;
    }

    /// Adds a node to the cut: to the heap when its bound is positive, else to the exact sum.
    void add(Entry e) {
        ++size_;
        if (!std::isfinite(e.est.r) || !std::isfinite(e.est.g) || !std::isfinite(e.est.b)) {
            ++nonFinite_;
            e.est = Rgb(0.f);
        }
        if (!std::isfinite(e.key)) {
            ++nonFinite_;
            e.key = std::numeric_limits<float>::max();
        }
        if (e.key > 0.f) {
            // The heap orders small (key, slot) pairs; the entries stay put in `entries_`, so a
            // sift moves 8 bytes instead of the whole entry (the heap is the cut's hot loop).
            heap_.push_back({e.key, static_cast<uint32_t>(entries_.size())});
            entries_.push_back(e);
            std::push_heap(heap_.begin(), heap_.end());
            heapSum_ += e.est;
            sumSq_ += static_cast<double>(e.key) * e.key;
        } else {
            exact_ += e.est;
        }
    }

    /// True when the cut satisfies `stop` (or nothing is left to refine). The rss rule's
    /// running sum is replaced by an exact one whenever it would decide (cut_rule.h).
    bool done(const CutStop& stop) {
        if (heap_.empty()) return true;
        const float total = std::max((known_ + exact_ + heapSum_).luminance(), stop.floor);
        const float top = heap_.front().key;
        if (stop.needsExactSum(top, sumSq_, total, size_)) {
            sumSq_ = 0;
            for (const Slot& h : heap_) sumSq_ += static_cast<double>(h.key) * h.key;
        }
        return stop.done(top, sumSq_, total, size_);
    }

    /// Removes the node with the largest bound; the caller adds its children (the node counts
    /// as replaced: the cut size grows by one per refinement of two children).
    Entry pop() {
        std::pop_heap(heap_.begin(), heap_.end());
        const Entry e = entries_[heap_.back().slot];
        heap_.pop_back();
        heapSum_ -= e.est;
        sumSq_ -= static_cast<double>(e.key) * e.key;
        --size_;
        return e;
    }

    size_t size() const { return size_; }
    /// Nodes added since clear() with a non-finite bound or estimate.
    uint64_t nonFinite() const { return nonFinite_; }

    /// Σ key over the nodes still in the heap: the luminance of the sum of the bounds left in
    /// the cut, what the cut can promise with visibility ignored (summed afresh).
    float boundLeft() const {
        double sum = 0;
        for (const Slot& h : heap_) sum += h.key;
        return static_cast<float>(sum);
    }

    /// Calls f(entry) for every node still in the heap (the cut's inexact nodes), in heap order.
    template <class F>
    void forEachInexact(F&& f) const {
        for (const Slot& h : heap_) f(entries_[h.slot]);
    }

    /// The estimate: the exact part plus the remaining clusters, summed afresh (the running
    /// sum only steers the stopping test).
    Rgb estimate() const {
        Rgb total = exact_;
        for (const Slot& h : heap_) total += entries_[h.slot].est;
        return total;
    }

  private:
    struct Slot {
        float key;
        uint32_t slot;  ///< index into entries_
        bool operator<(const Slot& o) const { return key < o.key; }
    };
    std::vector<Slot> heap_;
    std::vector<Entry> entries_;  ///< every entry added to the heap since clear()
    Rgb known_{0.f}, exact_{0.f}, heapSum_{0.f};
    double sumSq_ = 0;
    size_t size_ = 0;  // nodes in the cut, exact ones included
    uint64_t nonFinite_ = 0;
};

}  // namespace mdlc::integrator
