// Priority queues for fronts.
//
// Fast marching only ever lowers tentative values, so instead of an indexed heap with
// decrease-key (an extra int per grid point) the queues take a new entry on every decrease
// and the marches drop stale entries when they surface ("lazy deletion"): memory is
// proportional to the front, not to the grid. RadixHeap is the marches' exact queue (their
// keys come out in increasing order); QuadHeap, a 4-ary heap (the children of a node in one
// cache line), serves keys that are not monotone (A*: u + h); UntidyQueue is the bucket
// queue of the bucket_width option.
#pragma once

#include <cstdint>
#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

namespace geodesia {

// A queued point: its key, and two indices for the caller (the grid marches: the padded
// and the C-order index; the Riemannian march: the push count and the index).
template <class Idx>
struct Entry {
    double key;
    Idx p;
    Idx i;
};

template <class Idx>
class QuadHeap {
public:
    using E = Entry<Idx>;

    bool empty() const { return a_.empty(); }
    size_t peak() const { return peak_; }

    void push(double key, Idx p, Idx i) {
        size_t k = a_.size();
        a_.push_back(E{key, p, i});
        if (a_.size() > peak_) peak_ = a_.size();
        E e = a_[k];
        while (k > 0) {
            size_t parent = (k - 1) >> 2;
            if (!(e.key < a_[parent].key)) break;
            a_[k] = a_[parent];
            k = parent;
        }
        a_[k] = e;
    }

    E pop() {
        E out = a_.front();
        E last = a_.back();
        a_.pop_back();
        const size_t n = a_.size();
        if (n == 0) return out;
        size_t k = 0;
        for (;;) {
            size_t c = 4 * k + 1;
            if (c >= n) break;
            size_t best = c;
            double bk = a_[c].key;
            size_t end = c + 4 < n ? c + 4 : n;
            for (size_t j = c + 1; j < end; ++j)
                if (a_[j].key < bk) {
                    bk = a_[j].key;
                    best = j;
                }
            if (!(bk < last.key)) break;
            a_[k] = a_[best];
            k = best;
        }
        a_[k] = last;
        return out;
    }

private:
    std::vector<E> a_;
    size_t peak_ = 0;
};

// Radix heap (Ahuja, Mehlhorn, Orlin and Tarjan 1990) on the IEEE bit patterns of the
// keys: an exact monotone priority queue. Fast marching pops keys in increasing order, so
// every pushed key is >= the last popped one (a key below it, which a non-causal update
// could produce, is queued as equal to it and comes out next). Bucket b holds the keys whose
// highest bit differing from the last key is bit b - 1; popping from an empty bucket 0
// redistributes the lowest non-empty bucket around its minimum, which becomes the last key.
// Each entry moves down a few buckets over its life, in sequential memory: no sift loops.
// Entries of bucket 0 come out last in, first out: they are equal, or below the last key.
// top() looks ahead: it may redistribute before the entries of the current key are all
// pushed; those (below the new last key) then wait in a small binary heap that comes out
// first, in the order bucket 0 would have given them.
template <class Idx>
class RadixHeap {
public:
    using E = Entry<Idx>;

    bool empty() const { return size_ == 0; }
    size_t peak() const { return peak_; }

    void push(double key, Idx p, Idx i) {
        const uint64_t b = order_bits(key);
        if (b < last_ && ahead_) {
            under_.push_back(Under{b, ++seq_, p, i});
            std::push_heap(under_.begin(), under_.end());
        } else {
            put(Item{b, p, i});
        }
        if (++size_ > peak_) peak_ = size_;
    }

    E pop() {
        if (!under_.empty()) {
            std::pop_heap(under_.begin(), under_.end());
            const Under u = under_.back();
            under_.pop_back();
            --size_;
            return E{key_of(u.bits), u.p, u.i};
        }
        if (buckets_[0].empty()) redistribute();
        ahead_ = false;
        const Item it = buckets_[0].back();
        buckets_[0].pop_back();
        --size_;
        return E{key_of(it.bits), it.p, it.i};
    }

    // The entry that pop() returns next unless a push comes before it, for prefetching what
    // its point will need; entries that stale(p, i) calls stale (the caller would skip them)
    // are dropped on the way. False when none is left. Pop order is as without it.
    template <class Stale>
    bool top(E* out, Stale&& stale) {
        while (size_) {
            if (!under_.empty()) {
                const Under& u = under_.front();
                if (!stale(u.p, u.i)) {
                    *out = E{key_of(u.bits), u.p, u.i};
                    return true;
                }
                std::pop_heap(under_.begin(), under_.end());
                under_.pop_back();
            } else {
                if (buckets_[0].empty()) redistribute(), ahead_ = true;
                const Item& it = buckets_[0].back();
                if (!stale(it.p, it.i)) {
                    *out = E{key_of(it.bits), it.p, it.i};
                    return true;
                }
                buckets_[0].pop_back();
            }
            --size_;
        }
        return false;
    }

private:
    struct Item {  // 16 bytes with 32-bit indices: the key is kept as its bit pattern
        uint64_t bits;
        Idx p, i;
    };
    struct Under {  // max-heap order: the lowest key first, the last pushed first among equal ones
        uint64_t bits, seq;
        Idx p, i;
        bool operator<(const Under& o) const { return bits != o.bits ? bits > o.bits : seq < o.seq; }
    };
    // order-preserving map of doubles to unsigned integers, and back
    static uint64_t order_bits(double x) {
        uint64_t u;
        std::memcpy(&u, &x, sizeof u);
        return (u >> 63) ? ~u : (u | (uint64_t(1) << 63));
    }
    static double key_of(uint64_t b) {
        const uint64_t u = (b >> 63) ? (b & ~(uint64_t(1) << 63)) : ~b;
        double x;
        std::memcpy(&x, &u, sizeof x);
        return x;
    }
    // keys below the last popped one (non-causal updates) are queued as equal to it
    int bucket(uint64_t b) const { return b <= last_ ? 0 : 64 - __builtin_clzll(b ^ last_); }

    void put(const Item& it) {
        const int b = bucket(it.bits);
        buckets_[b].push_back(it);
        if (b) used_ |= uint64_t(1) << (b - 1);
    }
    void redistribute() {  // bucket 0 is empty: the lowest non-empty bucket, around its minimum
        const int j = 1 + __builtin_ctzll(used_);
        auto& src = buckets_[j];
        used_ &= ~(uint64_t(1) << (j - 1));
        uint64_t m = src[0].bits;
        for (const Item& it : src) m = it.bits < m ? it.bits : m;
        if (m > last_) last_ = m;
        for (const Item& it : src) put(it);
        src.clear();
    }

    std::vector<Item> buckets_[65];
    std::vector<Under> under_;  // pushed below last_ after top() redistributed ahead of pop()
    bool ahead_ = false;        // top() has redistributed, pop() has not taken from bucket 0 since
    uint64_t used_ = 0;  // bit b - 1: bucket b (b >= 1) is not empty
    uint64_t last_ = 0;
    uint64_t seq_ = 0;
    size_t size_ = 0, peak_ = 0;
};

// Untidy priority queue (Yatziv, Bartesaghi and Sapiro 2006): buckets of width delta,
// first in first out inside a bucket, O(1) per operation. Points whose keys differ by less
// than delta may come out of order, which adds an error of the order of delta: an option,
// not the default.
template <class Idx>
class UntidyQueue {
public:
    using E = Entry<Idx>;

    explicit UntidyQueue(double delta) : inv_(1.0 / delta), buckets_(1024) {}

    bool empty() const { return size_ == 0; }
    size_t peak() const { return peak_; }

    void push(double key, Idx p, Idx i) {
        int64_t k = slot(key);
        if (!started_) {
            cur_ = k;
            started_ = true;
        }
        if (k < cur_) k = cur_;
        while (k - cur_ >= static_cast<int64_t>(buckets_.size())) grow();
        buckets_[static_cast<size_t>(k) & (buckets_.size() - 1)].items.push_back(E{key, p, i});
        if (++size_ > peak_) peak_ = size_;
    }

    E pop() {
        for (;;) {
            Bucket& b = buckets_[static_cast<size_t>(cur_) & (buckets_.size() - 1)];
            if (b.head < b.items.size()) {
                E e = b.items[b.head++];
                if (b.head == b.items.size()) {
                    b.items.clear();
                    b.head = 0;
                }
                --size_;
                return e;
            }
            ++cur_;
        }
    }

private:
    struct Bucket {
        std::vector<E> items;
        size_t head = 0;
    };
    int64_t slot(double key) const {
        const double k = key * inv_;
        return k < 9e18 ? static_cast<int64_t>(k) : int64_t(9e18);
    }
    void grow() {  // double the ring of buckets, keeping every bucket's order
        std::vector<Bucket> next(buckets_.size() * 2);
        for (size_t t = 0; t < buckets_.size(); ++t) {
            Bucket& b = buckets_[static_cast<size_t>(cur_ + static_cast<int64_t>(t)) & (buckets_.size() - 1)];
            for (size_t j = b.head; j < b.items.size(); ++j) {
                const int64_t k = std::max(cur_, slot(b.items[j].key));
                next[static_cast<size_t>(k) & (next.size() - 1)].items.push_back(b.items[j]);
            }
        }
        buckets_.swap(next);
    }

    double inv_;
    std::vector<Bucket> buckets_;
    int64_t cur_ = 0;
    bool started_ = false;
    size_t size_ = 0, peak_ = 0;
};

}  // namespace geodesia
