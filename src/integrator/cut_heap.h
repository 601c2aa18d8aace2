#pragma once
// The bookkeeping of a cut shared by lightcuts and MDLC: a max-heap of the inexact nodes keyed
// by the luminance of their error bound, the exact part of the estimate (leaves and nodes whose
// bound is exactly zero), the running estimate and, for the rss rule, the running Σ bound². The
// stopping test is relative to the running estimate plus the emission seen directly, and to
// at least the stop's floor (CutStop::floor).
//
// Entry: any struct with `float key` (bound luminance) and `Rgb est` (the node's estimate),
// and optionally `float rho`, the node's variance ratio for the variance rule (cut_rule.h; 0
// when absent): the heap keeps Σ rho · key² over its nodes.
//
// Deferred keys (addDeferred): a node's key may first be a cheaper upper bound of its
// contribution than its own bound, e.g. a child's bound made of its parent's material bound
// (which holds for the child's directions too) at the child's own distance (mdlc/
// pair_bounds.h). done() computes a deferred node's own bound only when the node is at the top
// of the heap and the cut is not done with it there, and keeps the smaller of the two: with
// the max-bound rules every other key is at most the top one, so the cut refines the same
// nodes in the same order as it would with every node keyed up front by min(deferred, own),
// and stops at the same node; the own bounds of the nodes that end in the cut below the top
// are never computed. Under the rss rule, whose test sums every key, all deferred keys are
// resolved before each test. Measured (#12, micro_bench): MDLC's pair bounds are dear enough
// that deferring them is 7% faster on the roulette frame (747 → 695 ns per pair);
// lightcuts' cluster bounds are not (4-8% slower: two thirds of the deferred nodes reach the
// top anyway, and each then costs a sift down the heap), so the lightcut kernel computes its
// bounds up front.
//
// Non-finite values: a bound of +inf is a true bound that promises nothing, what the bounds
// give by design when a gather point lies inside an omni or oriented cluster's box (distance 0,
// light/bounds.h); such a node is counted as unbounded and keyed as the largest float, so it is
// refined first. A NaN (or −inf) bound is not a bound at all, a defect: it is counted as
// non-finite and keyed the same way, and never counted as exact (a NaN fails `key > 0`, which
// would otherwise have summed it as exact). A non-finite estimate is counted as non-finite and
// dropped, so that one degenerate pair cannot turn its pixel into NaN. Both counts reach the
// statistics (PixelCounters::unbounded, PixelCounters::nonFinite).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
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
        sumSq_ = sumVar_ = 0;
        size_ = 0;
        deferred_ = 0;
        pendingPop_ = false;
        nonFinite_ = 0;
        unbounded_ = 0;
    }

    /// Adds a node to the cut: to the heap when its bound is positive, else to the exact sum.
    void add(const Entry& e) {
        countKey(e.key);
        insert(e, 0);
    }

    /// Adds a node whose e.key is an upper bound of its contribution but not yet its own bound
    /// (see the header): done() asks for the node's own bound if the node reaches the top. A
    /// key of exactly 0 is exact (nothing in the node contributes). A key that is not finite
    /// only means the node's own bound is needed first; it is not counted as non-finite.
    void addDeferred(const Entry& e) { insert(e, kDeferred); }

    /// True when the cut satisfies `stop` (or nothing is left to refine). The rss rule's
    /// running sum is replaced by an exact one whenever it would decide (cut_rule.h).
    /// ownBound(Entry&) -> float computes a deferred node's own bound luminance (it may update
    /// the entry's other fields, e.g. what its children's deferred keys derive from); it is
    /// called only for nodes added with addDeferred, at most once each.
    template <class OwnBound>
    bool done(const CutStop& stop, OwnBound&& ownBound) {
        settle();
        if (stop.sumsEveryKey() && deferred_ > 0) resolveAll(ownBound);
        for (;;) {
            if (heap_.empty()) return true;
            const float total = std::max((known_ + exact_ + heapSum_).luminance(), stop.floor);
            const float top = heap_.front().key;
            if (stop.needsExactSum(top, sumSq_, sumVar_, total, size_)) {
                sumSq_ = sumVar_ = 0;
                for (const Slot& h : heap_) {
                    const double k2 = static_cast<double>(h.key) * h.key;
                    sumSq_ += k2;
                    sumVar_ += rhoOf(entries_[h.slot & kSlotMask]) * k2;
                }
            }
            if (stop.done(top, sumSq_, sumVar_, total, size_)) return true;
            if (!(heap_.front().slot & kDeferred)) return false;
            resolveTop(ownBound);
        }
    }
    /// done() for a cut without deferred nodes.
    bool done(const CutStop& stop) {
        return done(stop, [](Entry& e) { return e.key; });
    }

    /// Removes the node with the largest bound; the caller adds its children (the node counts
    /// as replaced: the cut size grows by one per refinement of two children).
    /// Never a deferred one: done() has resolved the top when it returned false.
    /// The node leaves the heap's top as a hole that the next inexact node added fills (its
    /// storage too), with one sift down instead of a pop and a push: a refinement's first
    /// inexact child usually ranks near the top, where a push would climb the whole heap.
    Entry pop() {
        settle();
        const Entry e = entries_[heap_.front().slot & kSlotMask];
        pendingPop_ = true;
        heapSum_ -= e.est;
        const double k2 = static_cast<double>(e.key) * e.key;
        sumSq_ -= k2;
        sumVar_ -= rhoOf(e) * k2;
        --size_;
        return e;
    }

    size_t size() const { return size_; }
    /// Nodes added since clear() with a NaN or −inf bound or a non-finite estimate (defects).
    uint64_t nonFinite() const { return nonFinite_; }
    /// Nodes added since clear() whose bound is +inf (see the header: refined first).
    uint64_t unbounded() const { return unbounded_; }

    /// Σ key over the nodes still in the heap: the luminance of the sum of the bounds left in
    /// the cut, what the cut can promise with visibility ignored (summed afresh). A node whose
    /// key is still deferred counts with it (an upper bound too, only a looser one).
    float boundLeft() const {
        double sum = 0;
        for (size_t i = firstLive(); i < heap_.size(); ++i) sum += heap_[i].key;
        return static_cast<float>(sum);
    }

    /// Σ rho · key² over the nodes still in the heap (summed afresh): the variance rule's
    /// estimate of the cut's variance (cut_rule.h); 0 for entries without rho.
    double varianceLeft() const {
        double sum = 0;
        for (size_t i = firstLive(); i < heap_.size(); ++i) {
            const double k = heap_[i].key;
            sum += rhoOf(entries_[heap_[i].slot & kSlotMask]) * k * k;
        }
        return sum;
    }

    /// Calls f(entry) for every node still in the heap (the cut's inexact nodes), in heap order.
    template <class F>
    void forEachInexact(F&& f) const {
        for (size_t i = firstLive(); i < heap_.size(); ++i) f(entries_[heap_[i].slot & kSlotMask]);
    }

    /// Replaces the estimate of every node still in the heap with f(entry) (a non-finite one is
    /// counted and dropped), once the cut is final: MDLC's fresh estimates of moving-light
    /// pairs, independent of the stop (mdlc/product_cut.h). The running sum is left as it was.
    template <class F>
    void reestimateInexact(F&& f) {
        for (size_t i = firstLive(); i < heap_.size(); ++i) {
            Entry& e = entries_[heap_[i].slot & kSlotMask];
            const Rgb est = f(static_cast<const Entry&>(e));
            const bool finite =
                std::isfinite(est.r) && std::isfinite(est.g) && std::isfinite(est.b);
            if (!finite) ++nonFinite_;
            e.est = finite ? est : Rgb(0.f);
        }
    }

    /// The estimate: the exact part plus the remaining clusters, summed afresh (the running
    /// sum only steers the stopping test).
    Rgb estimate() const {
        Rgb total = exact_;
        for (size_t i = firstLive(); i < heap_.size(); ++i)
            total += entries_[heap_[i].slot & kSlotMask].est;
        return total;
    }

  private:
    struct Slot {
        float key;
        uint32_t slot;  ///< index into entries_, | kDeferred while the key is a deferred one
        bool operator<(const Slot& o) const { return key < o.key; }
    };
    static constexpr uint32_t kDeferred = 0x80000000u;
    static constexpr uint32_t kSlotMask = ~kDeferred;

    /// Counts a node's own bound when it is not finite: +inf as unbounded, NaN or −inf as
    /// non-finite (see the header).
    void countKey(float key) {
        if (std::isfinite(key)) return;
        if (key > 0.f)
            ++unbounded_;
        else
            ++nonFinite_;
    }

    /// add() and addDeferred(): a non-finite estimate is counted and dropped, a key that is not
    /// finite becomes the largest float (refined, or resolved, first), and a node keyed 0 is
    /// exact. The entry is taken by reference and copied once, into its slot: a by-value entry
    /// built field by field and then copied whole stalls on store forwarding (measured in
    /// `perf` on lightcuts' add).
    void insert(const Entry& e, uint32_t flag) {
        ++size_;
        const bool finiteEst =
            std::isfinite(e.est.r) && std::isfinite(e.est.g) && std::isfinite(e.est.b);
        if (!finiteEst) ++nonFinite_;
        const Rgb est = finiteEst ? e.est : Rgb(0.f);
        const float key = std::isfinite(e.key) ? e.key : std::numeric_limits<float>::max();
        if (key > 0.f) {
            push(e, key, est, flag);
            if (flag) ++deferred_;
        } else {
            exact_ += est;
        }
    }

    /// Stores e with its sanitised key and estimate (insert()).
    void push(const Entry& e, float key, const Rgb& est, uint32_t flag) {
        heapSum_ += est;
        const double k2 = static_cast<double>(key) * key;
        sumSq_ += k2;
        sumVar_ += rhoOf(e) * k2;
        if (pendingPop_) {  // into the popped node's place (see pop())
            const uint32_t slot = heap_.front().slot & kSlotMask;
            store(entries_[slot], e, key, est);
            heap_.front() = {key, slot | flag};
            pendingPop_ = false;
            siftDownTop();
            return;
        }
        // The heap orders small (key, slot) pairs; the entries stay put in `entries_`, so a
        // sift moves 8 bytes instead of the whole entry (the heap is the cut's hot loop).
        if (entries_.size() >= kSlotMask) throw std::length_error("cut larger than 2^31 nodes");
        heap_.push_back({key, static_cast<uint32_t>(entries_.size()) | flag});
        store(entries_.emplace_back(), e, key, est);
        std::push_heap(heap_.begin(), heap_.end());
    }
    static void store(Entry& slot, const Entry& e, float key, const Rgb& est) {
        slot = e;
        slot.key = key;
        slot.est = est;
    }

    /// The node's variance ratio (the variance rule, cut_rule.h), 0 for entries without one.
    static double rhoOf(const Entry& e) {
        if constexpr (requires { e.rho; })
            return e.rho;
        else
            return 0.0;
    }

    /// Completes a pop that no push filled.
    void settle() {
        if (!pendingPop_) return;
        pendingPop_ = false;
        std::pop_heap(heap_.begin(), heap_.end());
        heap_.pop_back();
    }
    /// The first heap position holding a node of the cut (the top is a hole after a pop).
    size_t firstLive() const { return pendingPop_ ? 1 : 0; }

    /// Restores the heap after the top's key changed. The new key is usually far below the
    /// top, so, as libstdc++'s pop_heap does, the hole at the top goes down to a leaf by the
    /// larger child (a select, no branch to mispredict) and the slot then rises from there (a
    /// step or two); the layout is std's (children of i at 2i + 1 and 2i + 2).
    void siftDownTop() {
        const Slot moving = heap_[0];
        const size_t n = heap_.size();
        // Often still the largest: then it stays where it is.
        if (n < 2 || (!(moving < heap_[1]) && (n < 3 || !(moving < heap_[2])))) return;
        size_t i = 0;
        while (2 * i + 2 < n) {
            const size_t c = 2 * i + 1 + static_cast<size_t>(heap_[2 * i + 1] < heap_[2 * i + 2]);
            heap_[i] = heap_[c];
            i = c;
        }
        if (2 * i + 2 == n) {
            heap_[i] = heap_[2 * i + 1];
            i = 2 * i + 1;
        }
        while (i > 0) {
            const size_t parent = (i - 1) / 2;
            if (!(heap_[parent] < moving)) break;
            heap_[i] = heap_[parent];
            i = parent;
        }
        heap_[i] = moving;
    }

    /// The node's own key in place of its deferred one, or the deferred one when that is
    /// smaller: both bound the node, so the smaller does too (a gather cluster's own cones need
    /// not lie inside its parent's, so its own bound can exceed the one made of the parent's).
    /// A node whose key is then 0 stays in the heap with key 0 (it never decides a stop, and a
    /// record of the cut still lists it with its bound).
    template <class OwnBound>
    float ownKey(Slot& h, OwnBound& ownBound) {
        Entry& e = entries_[h.slot & kSlotMask];
        float k = ownBound(e);
        if (!std::isfinite(k)) {
            countKey(k);
            k = std::numeric_limits<float>::max();
        }
        k = std::max(std::min(k, h.key), 0.f);
        const double dk2 = static_cast<double>(k) * k - static_cast<double>(h.key) * h.key;
        sumSq_ += dk2;
        sumVar_ += rhoOf(e) * dk2;
        e.key = h.key = k;
        h.slot &= kSlotMask;
        --deferred_;
        return k;
    }

    /// Resolves the top's deferred key and restores the heap.
    template <class OwnBound>
    void resolveTop(OwnBound& ownBound) {
        ownKey(heap_[0], ownBound);
        siftDownTop();
    }

    template <class OwnBound>
    void resolveAll(OwnBound& ownBound) {
        for (Slot& h : heap_)
            if (h.slot & kDeferred) ownKey(h, ownBound);
        std::make_heap(heap_.begin(), heap_.end());
    }

    std::vector<Slot> heap_;
    std::vector<Entry> entries_;  ///< every entry added to the heap since clear()
    Rgb known_{0.f}, exact_{0.f}, heapSum_{0.f};
    double sumSq_ = 0;
    double sumVar_ = 0;        // Σ rho · key² over the heap (the variance rule)
    size_t size_ = 0;          // nodes in the cut, exact ones included
    size_t deferred_ = 0;      // heap entries whose key is still a deferred one
    bool pendingPop_ = false;  // heap_[0] is the popped node's hole (pop())
    uint64_t nonFinite_ = 0;
    uint64_t unbounded_ = 0;
};

}  // namespace mdlc::integrator
