// The mesh codec's range encoder (geodesia.meshing.rangecoder: LZMA's binary coder, 11-bit
// probabilities adapted by a shift of 5, carry through a cached byte) and the symbol
// streams of geodesia.meshing.streams that the encoder spends its time in: the kd-tree
// counts of the positions, the predicted values, runs of flip bits. Each continues the
// state of a Python RangeEncoder and does what the Python code does, bit for bit.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace geodesia {

class RangeCoder {
public:
    uint64_t low = 0;         // < 2^33 (a carry pending)
    uint64_t range = 0xFFFFFFFFu;
    uint64_t cache = 0;
    int64_t cache_size = 1;
    std::vector<uint8_t> out;  // the bytes written by this coder

    void bit(int32_t& p, int b) {
        const uint64_t bound = (range >> 11) * static_cast<uint64_t>(p);
        if (b) low += bound, range -= bound, p -= p >> 5;
        else range = bound, p += (2048 - p) >> 5;
        normalize();
    }
    void raw(uint64_t value, int nbits) {
        for (int k = nbits - 1; k >= 0; --k) {
            range >>= 1;
            if ((value >> k) & 1) low += range;
            normalize();
        }
    }
    // Exp-Golomb value >= 0: the unary prefix under probs[base..n) (the last one shared)
    void uint_at(uint64_t value, int32_t* probs, int n, int base) {
        const uint64_t v = value + 1;
        const int k = 63 - __builtin_clzll(v);
        for (int j = 0; j < k; ++j) bit(probs[std::min(base + j, n - 1)], 1);
        bit(probs[std::min(base + k, n - 1)], 0);
        raw(v - (uint64_t(1) << k), k);
    }
    // zero flag probs[0], sign probs[1], |value| - 1 under probs[2..n)
    void sint(int64_t value, int32_t* probs, int n) {
        bit(probs[0], value != 0);
        if (!value) return;
        bit(probs[1], value < 0);
        uint_at(static_cast<uint64_t>(value < 0 ? -value : value) - 1, probs, n, 2);
    }

private:
    static constexpr uint64_t kTop = uint64_t(1) << 24, kMask = 0xFFFFFFFFu;
    void normalize() {
        while (range < kTop) range = (range << 8) & kMask, shift();
    }
    void shift() {
        if (low < 0xFF000000u || low > kMask) {
            const uint64_t carry = low >> 32;
            uint64_t temp = cache;
            do {
                out.push_back(static_cast<uint8_t>((temp + carry) & 0xFF));
                temp = 0xFF;
            } while (--cache_size != 0);
            cache = (low >> 24) & 0xFF;
        }
        ++cache_size;
        low = (low << 8) & kMask;
    }
};

// Bits values[j] under probs[ctx[j]] (streams.encode_connectivity).
inline void code_bits(RangeCoder& rc, int32_t* probs, const int64_t* ctx, const int64_t* values, int64_t n) {
    for (int64_t j = 0; j < n; ++j) rc.bit(probs[ctx[j]], values[j] != 0);
}

// Integer values in index order, each predicted by the median (the upper one) of its
// neighbours coded before it (CSR indptr, indices), else the value before it (start for the
// first); the residual as a signed integer under one of 4 context sets of 24 by the spread
// of those neighbours: 0, <= 2, <= 6, more or none (streams.encode_values).
inline void code_values(RangeCoder& rc, const int64_t* q, int64_t n, const int64_t* indptr, const int64_t* indices,
                        int64_t start) {
    std::vector<int32_t> probs(4 * 24, 1024);
    std::vector<int64_t> v;
    int64_t last = start;
    for (int64_t i = 0; i < n; ++i) {
        v.clear();
        for (int64_t e = indptr[i]; e < indptr[i + 1]; ++e)
            if (indices[e] < i) v.push_back(q[indices[e]]);
        int64_t pred = last;
        int ctx = 3;
        if (!v.empty()) {
            std::sort(v.begin(), v.end());
            const int64_t spread = v.back() - v.front();
            pred = v[v.size() / 2];
            ctx = (spread > 0) + (spread > 2) + (spread > 6);
        }
        rc.sint(q[i] - pred, probs.data() + 24 * ctx, 24);
        last = q[i];
    }
}

// Distinct grid points (n, 2) of an h x w grid by recursive halving (the longer side first):
// a cell codes how many of its points lie in its first half (streams.encode_points). The
// order the points come out in (depth first) goes to order (n).
inline void code_points(RangeCoder& rc, const int64_t* pts, int64_t n, int64_t h, int64_t w, int64_t* order) {
    constexpr int kCap = 15;
    std::vector<int32_t> one(2, 1024), diff((kCap + 1) * 24, 1024);
    std::vector<int64_t> idx(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) idx[i] = i;
    struct Cell {
        int64_t r0, r1, c0, c1, b, e;  // the cell and its points idx[b, e)
    };
    std::vector<Cell> stack{{0, h, 0, w, 0, n}};
    int64_t done = 0;
    while (!stack.empty()) {
        const Cell s = stack.back();
        stack.pop_back();
        const int64_t c = s.e - s.b;
        if (c == 0) continue;
        if (s.r1 - s.r0 == 1 && s.c1 - s.c0 == 1) {
            if (c != 1) throw std::invalid_argument("points must be distinct");
            order[done++] = idx[s.b];
            continue;
        }
        const bool rows = s.r1 - s.r0 >= s.c1 - s.c0;
        const int64_t mid = rows ? (s.r0 + s.r1) / 2 : (s.c0 + s.c1) / 2;
        const auto split = std::stable_partition(idx.begin() + s.b, idx.begin() + s.e,
                                                 [&](int64_t i) { return pts[2 * i + (rows ? 0 : 1)] < mid; });
        const int64_t k = split - (idx.begin() + s.b);
        const Cell a = rows ? Cell{s.r0, mid, s.c0, s.c1, s.b, s.b + k} : Cell{s.r0, s.r1, s.c0, mid, s.b, s.b + k};
        const Cell b = rows ? Cell{mid, s.r1, s.c0, s.c1, s.b + k, s.e} : Cell{s.r0, s.r1, mid, s.c1, s.b + k, s.e};
        const int64_t area1 = (a.r1 - a.r0) * (a.c1 - a.c0), area2 = (b.r1 - b.r0) * (b.c1 - b.c0);
        if (std::max<int64_t>(0, c - area2) != std::min(c, area1)) {
            if (c == 1) rc.bit(one[area1 == area2 ? 0 : 1], static_cast<int>(k));
            else rc.sint(k - c / 2, diff.data() + 24 * std::min<int64_t>(c, kCap), 24);
        }
        stack.push_back(b);
        stack.push_back(a);
    }
}

}  // namespace geodesia
