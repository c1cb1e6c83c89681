// Selling stencils of a Riemannian metric field, stored once per metric: one compact record
// per grid point (weights, integer offsets, which neighbours lie inside the grid) and the
// reverse lists (CSR) that fast marching needs to update the points depending on an
// accepted one. The solver that uses them is in riemann.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "grid.hpp"
#include "progress.hpp"  // for_blocks
#include "selling.hpp"
#include "upwind.hpp"  // format_index
#include "walls.hpp"

namespace geodesia {

// One grid point's stencil: everything a local update reads (weights, offsets, which of
// x -+ v, x -+ 2 v lie in the grid), in one record so that an update touches one or two
// cache lines of stencil data. Offsets are int8 when the whole field allows it (2D: 32
// bytes, two records per cache line), else int16.
template <int D, class Off>
struct StencilRec {
    static constexpr int M = D * (D + 1) / 2;
    double rho[M];
    Off v[M][D];               // the integer offsets
    uint8_t bits4[(M + 1) / 2];  // 4 bits per offset: 1 x - v inside, 2 x + v, 4 x - 2 v, 8 x + 2 v (rho > 0)
    unsigned bits(int k) const { return (bits4[k >> 1] >> ((k & 1) * 4)) & 15u; }
};
template <int D, class Off>
struct alignas(sizeof(StencilRec<D, Off>) == 32 ? 32 : alignof(StencilRec<D, Off>)) AlignedRec : StencilRec<D, Off> {};

// What a 3D fast march keeps per point (RiemannSolver::march): the queue's value and the
// quadratic of the terms added so far.
struct MarchScratch {
    double key;
    double m, a, b, c;  // sum_k a_k (u - w_k)^2 = a t^2 - 2 b t + c, t = u - m (m: first w)
    uint32_t active;    // bit 2 k + t: side t of term k has been added
};
// In 3D a point's record is stored beside that scratch, in two adjacent cache lines (128
// bytes with int8 offsets): a march then reads one place per point, and needs no memory
// of its own for it. In 2D the records are stored alone (32 bytes).
template <class Rec>
struct alignas(sizeof(MarchScratch) + sizeof(Rec) <= 128 ? 128 : 64) Node {
    MarchScratch q;
    Rec r;
};
template <int D, class Rec>
using Slot = std::conditional_t<D == 3, Node<Rec>, Rec>;
template <class Rec>
const Rec& record(const Node<Rec>& s) { return s.r; }
template <class Rec>
const Rec& record(const Rec& s) { return s; }
template <class Rec>
Rec& record(Node<Rec>& s) { return s.r; }
template <class Rec>
Rec& record(Rec& s) { return s; }

// An allocator whose vectors leave their elements uninitialized on resize (for records that
// the threads fill: their pages are first touched, and zeroed by the kernel, in parallel).
template <class T>
struct UninitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitAllocator<U>;
    };
    UninitAllocator() = default;
    template <class U>
    UninitAllocator(const UninitAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... A>
    void construct(U* p, A&&... a) {
        ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
    }
};
template <class T>
using RecordVector = std::vector<T, UninitAllocator<T>>;

// The inverse of a D x D matrix (D = 2, 3), by cofactors.
template <int D>
void invert(const double* a, double* inv) {
    if constexpr (D == 2) {
        const double det = a[0] * a[3] - a[1] * a[2];
        inv[0] = a[3] / det, inv[1] = -a[1] / det, inv[2] = -a[2] / det, inv[3] = a[0] / det;
    } else {
        const double c00 = a[4] * a[8] - a[5] * a[7], c01 = a[5] * a[6] - a[3] * a[8],
                     c02 = a[3] * a[7] - a[4] * a[6];
        const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
        inv[0] = c00 / det;
        inv[1] = (a[2] * a[7] - a[1] * a[8]) / det;
        inv[2] = (a[1] * a[5] - a[2] * a[4]) / det;
        inv[3] = c01 / det;
        inv[4] = (a[0] * a[8] - a[2] * a[6]) / det;
        inv[5] = (a[2] * a[3] - a[0] * a[5]) / det;
        inv[6] = c02 / det;
        inv[7] = (a[1] * a[6] - a[0] * a[7]) / det;
        inv[8] = (a[0] * a[4] - a[1] * a[3]) / det;
    }
}

// The dual of H in index coordinates, S^-1 H^-1 S^-1 (S = diag(h)).
template <int D>
void index_dual(const double* H, const double* h, double* Dm) {
    invert<D>(H, Dm);
    for (int r = 0; r < D; ++r)
        for (int q = 0; q < D; ++q) Dm[r * D + q] /= h[r] * h[q];
}

// Ghost cells for a tensor field: pad[2 r] and pad[2 r + 1], how far the Selling offsets
// (rho > 0) of the points on the first and last faces of axis r reach along r. The faces
// are shared among up to 8 threads; false (pad unset) when a decomposition does not settle.
template <int D>
bool edge_reach(const double* tensors, const int64_t* shape, const double* spacing, int64_t* pad) {
    std::atomic<bool> ok{true};
    for_blocks(2 * D, 8, [&](int64_t f) {
        const int ax = static_cast<int>(f / 2);
        int64_t strides[D], face = 1;
        strides[D - 1] = 1;
        for (int r = D - 2; r >= 0; --r) strides[r] = strides[r + 1] * shape[r + 1];
        for (int r = 0; r < D; ++r) face *= r == ax ? 1 : shape[r];
        const int64_t fixed = (f % 2) ? shape[ax] - 1 : 0;
        Superbase<D> sb = canonical_superbase<D>();
        int64_t reach = 0;
        for (int64_t t = 0; t < face; ++t) {
            int64_t q = t, i = fixed * strides[ax];
            for (int r = D - 1; r >= 0; --r) {
                if (r == ax) continue;
                i += (q % shape[r]) * strides[r];
                q /= shape[r];
            }
            double Dm[D * D];
            index_dual<D>(tensors + i * D * D, spacing, Dm);
            SellingStencil<D> st;
            if (selling<D>(Dm, st, sb) < 0) {
                ok = false;
                return false;
            }
            for (int k = 0; k < D * (D + 1) / 2; ++k)
                if (st.rho[k] > 0) reach = std::max<int64_t>(reach, std::abs(st.v[k][ax]));
        }
        pad[f] = reach;
        return true;
    });
    return ok;
}

// Selling stencils of a tensor field and their reverse lists, built once per metric and
// reused by every march on it (walls are applied per march).
template <int D>
struct RiemannStencils {
    static constexpr int kDim = D;
    static constexpr int M = D * (D + 1) / 2;
    using Rec8 = AlignedRec<D, int8_t>;
    using Rec16 = AlignedRec<D, int16_t>;
    Grid<D> g;
    using Slot8 = Slot<D, Rec8>;
    using Slot16 = Slot<D, Rec16>;
    bool compact = true;         // int8 offsets (rec8), else int16 (rec16)
    RecordVector<Slot8> rec8;    // (size)
    RecordVector<Slot16> rec16;  // (size)
    // a 3D march is using the slots' scratch (another one at the same time takes a copy)
    mutable std::atomic<bool> scratch_busy{false};
    // Reverse stencils: the points whose stencils hold p, in one cache line per point at a
    // fixed place (line p), so that accepting p can load it together with p's own data
    // instead of after a list start. The line holds up to kLine - 1 of them and, last,
    // their count; a point with more keeps kLine - 2 there and the others in `spill`,
    // from the index in slot kLine - 2 on (grids < 2^32 points; how many spill:
    // benchmarks/RESULTS_riemann.md).
    static constexpr int kLine = D == 2 ? 8 : 16;  // uint32 slots: 32 or 64 bytes
    struct alignas(4 * kLine) RevLine {
        uint32_t slot[kLine];
    };
    std::unique_ptr<RevLine[]> rev;  // (size), filled in parallel (no serial zeroing)
    std::vector<uint32_t> spill;     // the rest of the longer lists

    // f(x) for each point x whose stencil holds p
    template <class F>
    void for_each_dependent(int64_t p, F&& f) const {
        const uint32_t* s = rev[p].slot;
        const uint32_t count = s[kLine - 1];
        if (count < kLine) {
            for (uint32_t j = 0; j < count; ++j) f(static_cast<int64_t>(s[j]));
            return;
        }
        for (int j = 0; j < kLine - 2; ++j) f(static_cast<int64_t>(s[j]));
        const uint32_t* o = spill.data() + s[kLine - 2];
        for (uint32_t j = 0; j < count - (kLine - 2); ++j) f(static_cast<int64_t>(o[j]));
    }

    // The field's own grid (shape0) inside a margin of ghost cells (lo[r] before and
    // hi[r] after it on axis r), which hold the tensor of the nearest edge point: the
    // solver's grid g. Without ghost cells (lo = hi = 0) g is the field's grid.
    int64_t lo[D] = {}, n0[D] = {};
    double reach = 0;  // the longest offset with a neighbour in the grid, in grid units

    RiemannStencils(const int64_t* shape0, const double* spacing, const double* tensors, const int64_t* pad = nullptr)
        : g(padded(shape0, pad).data(), spacing) {
        for (int r = 0; r < D; ++r) lo[r] = pad ? pad[2 * r] : 0, n0[r] = shape0[r];
        compact = fill(tensors, rec8);  // int8 unless an offset does not fit (then redone)
        if (!compact) {
            RecordVector<Slot8>().swap(rec8);
            fill(tensors, rec16);
        }
    }

    // the field's tensor at solver-grid coordinates c (ghost cells: the nearest edge point)
    const double* tensor(const double* tensors, const int64_t* c) const {
        int64_t i = 0;
        for (int r = 0; r < D; ++r) i = i * n0[r] + std::clamp<int64_t>(c[r] - lo[r], 0, n0[r] - 1);
        return tensors + i * D * D;
    }

    template <class Rec>
    int64_t offset(const Rec& r, int k) const {  // linear index offset of v_k
        int64_t o = 0;
        for (int q = 0; q < D; ++q) o += r.v[k][q] * g.stride[q];
        return o;
    }
    size_t bytes() const {
        return rec8.size() * sizeof(Slot8) + rec16.size() * sizeof(Slot16) + static_cast<size_t>(g.size) * sizeof(RevLine) +
               spill.size() * sizeof(uint32_t);
    }

private:
    static std::array<int64_t, D> padded(const int64_t* shape0, const int64_t* pad) {
        std::array<int64_t, D> n{};
        for (int r = 0; r < D; ++r) n[r] = shape0[r] + (pad ? pad[2 * r] + pad[2 * r + 1] : 0);
        return n;
    }

    // Selling's decomposition of the index-space dual at every point, into records;
    // false when an offset does not fit the record's type. Blocks of kBlock points, each
    // warm-started from the canonical superbase (so the records do not depend on the number
    // of threads), are shared among up to kThreads threads; the first error by point index
    // is thrown.
    static constexpr int64_t kBlock = int64_t(1) << 15;
    static constexpr unsigned kThreads = 8;
    template <class Rec>
    bool fill(const double* tensors, RecordVector<Rec>& rec) {
        const int64_t n = g.size, blocks = (n + kBlock - 1) / kBlock;
        rec.resize(static_cast<size_t>(n));
        std::atomic<bool> narrow{false};  // an offset did not fit
        std::vector<std::string> errors(static_cast<size_t>(blocks));
        std::vector<Reach> reaches(static_cast<size_t>(blocks));  // per block: the longest offsets
        for_blocks(blocks, kThreads, [&](int64_t b) {
            const int fit = fill_block(tensors, rec, b * kBlock, std::min(n, (b + 1) * kBlock), &reaches[b], &errors[b]);
            if (!fit) narrow = true;
            return fit > 0;  // on an error, or a narrow offset, the other blocks stop
        });
        for (const auto& e : errors)
            if (!e.empty()) throw std::invalid_argument(e);
        if (narrow) return false;
        Reach all;
        for (const Reach& r : reaches) all.linear = std::max(all.linear, r.linear), all.len2 = std::max(all.len2, r.len2);
        reach = std::sqrt(static_cast<double>(all.len2));
        build_reverse(rec, all.linear);
        return true;
    }

    struct Reach {  // of the offsets with a neighbour in the grid: the longest, as a linear index and squared
        int64_t linear = 0, len2 = 0;
    };
    // Records of the points [i0, i1) and how far their offsets reach (*reach): 1, or 0 when
    // an offset does not fit the record's type, or -1 with *error set (the tensor fails).
    template <class Rec>
    int fill_block(const double* tensors, RecordVector<Rec>& rec, int64_t i0, int64_t i1, Reach* reach,
                   std::string* error) const {
        using Off = std::remove_reference_t<decltype(record(rec[0]).v[0][0])>;
        std::array<int64_t, D> c{};
        Superbase<D> sb = canonical_superbase<D>();  // warm start from the previous point
        Reach far;
        for (int64_t i = i0; i < i1; ++i) {
            g.coords(i, c.data());
            // dual in index coordinates: S^-1 H^-1 S^-1
            const double* H = tensor(tensors, c.data());
            double Dm[D * D];
            index_dual<D>(H, g.h.data(), Dm);
            SellingStencil<D> st;
            if (selling<D>(Dm, st, sb) < 0) {
                *error = "tensors: Selling's algorithm did not settle at point " + format_index<D>(c.data());
                return -1;
            }
            auto& R = record(rec[i]);
            std::fill(R.bits4, R.bits4 + (M + 1) / 2, uint8_t(0));
            for (int k = 0; k < M; ++k) {
                R.rho[k] = st.rho[k];
                for (int r = 0; r < D; ++r) {
                    if (std::abs(st.v[k][r]) > 32767) {
                        *error = "tensors: stencil offsets exceed 32767 at point " + format_index<D>(c.data()) +
                                 " (anisotropy too large)";
                        return -1;
                    }
                    if (std::abs(st.v[k][r]) > std::numeric_limits<Off>::max()) return 0;
                    R.v[k][r] = static_cast<Off>(st.v[k][r]);
                }
                unsigned bits = 0;
                if (st.rho[k] > 0)
                    for (int m = 1; m <= 2; ++m)
                        for (int sg = -1; sg <= 1; sg += 2) {
                            std::array<int64_t, D> y{};
                            for (int r = 0; r < D; ++r) y[r] = c[r] + sg * m * st.v[k][r];
                            if (g.inside(y.data())) bits |= (sg < 0 ? 1u : 2u) << (2 * (m - 1));
                        }
                R.bits4[k >> 1] |= static_cast<uint8_t>(bits << ((k & 1) * 4));
                if (bits) {
                    int64_t len2 = 0;
                    for (int r = 0; r < D; ++r) len2 += int64_t(st.v[k][r]) * st.v[k][r];
                    far.linear = std::max(far.linear, std::abs(offset(R, k)));
                    far.len2 = std::max(far.len2, len2);
                }
            }
        }
        *reach = far;  // once: the blocks' results share cache lines
        return 1;
    }

    // The reverse lines, on up to kThreads threads: each owns a range of the grid and scans
    // the points whose stencils can reach it (within `reach`), in increasing order, so the
    // lines do not depend on the number of threads.
    template <class Rec>
    void build_reverse(const RecordVector<Rec>& rec, int64_t reach) {
        const int64_t n = g.size;
        const int64_t hw = std::max(1u, std::thread::hardware_concurrency());
        const int64_t parts = std::clamp<int64_t>(n / std::max<int64_t>(1, 4 * reach), 1, std::min<int64_t>(hw, kThreads));
        const int64_t len = (n + parts - 1) / parts;
        const auto scan = [&](int64_t y0, int64_t y1, auto&& f) {
            for (int64_t x = std::max<int64_t>(0, y0 - reach); x < std::min(n, y1 + reach); ++x) {
                const auto& R = record(rec[x]);
                for (int k = 0; k < M; ++k) {
                    const unsigned b = R.bits(k);
                    if (!(b & 3)) continue;
                    const int64_t o = offset(R, k);
                    if ((b & 1) && x - o >= y0 && x - o < y1) f(x, x - o);
                    if ((b & 2) && x + o >= y0 && x + o < y1) f(x, x + o);
                }
            }
        };
        // counts first, in a compact array (the lines would be written at 2 x reach points'
        // distance, more than a core's cache holds), then the lines, each by its own thread
        std::vector<uint32_t> count(static_cast<size_t>(n), 0);
        rev.reset(new RevLine[static_cast<size_t>(n)]);
        std::vector<int64_t> spilled(static_cast<size_t>(parts) + 1, 0);  // spill sizes, then starts
        for_blocks(parts, kThreads, [&](int64_t b) {
            const int64_t y0 = b * len, y1 = std::min(n, y0 + len);
            scan(y0, y1, [&](int64_t, int64_t y) { ++count[y]; });
            int64_t more = 0;  // (summed here: the parts' totals share a cache line)
            for (int64_t y = y0; y < y1; ++y)
                if (count[y] >= kLine) more += count[y] - (kLine - 2);
            spilled[b + 1] = more;
            return true;
        });
        for (int64_t b = 0; b < parts; ++b) spilled[b + 1] += spilled[b];
        if (spilled[parts] > int64_t(UINT32_MAX)) throw std::invalid_argument("tensors: too many long reverse stencils");
        spill.resize(static_cast<size_t>(spilled[parts]));
        for_blocks(parts, kThreads, [&](int64_t b) {
            const int64_t y0 = b * len, y1 = std::min(n, y0 + len);
            int64_t at = spilled[b];
            for (int64_t y = y0; y < y1; ++y) {
                uint32_t* s = rev[y].slot;
                std::fill(s, s + kLine, 0u);
                s[kLine - 1] = count[y];
                if (count[y] >= kLine) s[kLine - 2] = static_cast<uint32_t>(at), at += count[y] - (kLine - 2);
                count[y] = 0;  // now: how many are in place
            }
            scan(y0, y1, [&](int64_t x, int64_t y) {
                uint32_t* s = rev[y].slot;
                const uint32_t j = count[y]++;
                if (s[kLine - 1] < kLine || j < kLine - 2) s[j] = static_cast<uint32_t>(x);
                else spill[s[kLine - 2] + j - (kLine - 2)] = static_cast<uint32_t>(x);
            });
            return true;
        });
    }
};

// Per march with walls: for each point within 2 reach + 1 (inf-norm) of a wall, the sides
// of its stencil whose segment meets a wall voxel (walls.hpp): bit 2 k + t, side t of term
// k (x -+ v); bit 16 + 2 k + t, x -+ 2 v from x -+ v (no second difference). Empty without
// walls. A march then reads no value across a wall, whatever the offsets' length.
template <int D, class S>
std::vector<uint32_t> blocked_sides(const Grid<D>& g, const std::vector<uint8_t>& wall, double reach, const S* slots) {
    constexpr int M = D * (D + 1) / 2;
    const int64_t n = g.size;
    std::vector<uint32_t> out;
    if (std::find(wall.begin(), wall.end(), uint8_t(1)) == wall.end()) return out;
    // the points near a wall: a separable dilation per axis (running counts along lines)
    const int64_t R = static_cast<int64_t>(std::ceil(2 * reach)) + 1;
    std::vector<uint8_t> near(wall.begin(), wall.end()), next(static_cast<size_t>(n));
    std::vector<int64_t> run;
    for (int r = 0; r < D; ++r) {
        const int64_t len = g.n[r], sr = g.stride[r];
        run.assign(static_cast<size_t>(len + 1), 0);
        for (int64_t i = 0; i < n; ++i) {
            if ((i / sr) % len) continue;  // a line's first point
            for (int64_t j = 0; j < len; ++j) run[j + 1] = run[j] + near[i + j * sr];
            for (int64_t j = 0; j < len; ++j)
                next[i + j * sr] = run[std::min(len, j + R + 1)] - run[std::max<int64_t>(0, j - R)] > 0;
        }
        near.swap(next);
    }
    out.assign(static_cast<size_t>(n), 0u);
    const auto is_wall = [&](const int64_t* c) { return wall[g.index(c)] != 0; };
    for (int64_t x = 0; x < n; ++x) {
        if (wall[x] || !near[x]) continue;
        const auto& R_ = record(slots[x]);
        int64_t c[D];
        g.coords(x, c);
        uint32_t b = 0;
        for (int k = 0; k < M; ++k)
            for (int t = 0; t < 2; ++t) {
                const unsigned bits = R_.bits(k);
                if (!(bits & (1u << t))) continue;
                const double sg = t ? 1.0 : -1.0;
                double a[D], y[D], z[D];
                for (int r = 0; r < D; ++r) {
                    a[r] = static_cast<double>(c[r]);
                    y[r] = a[r] + sg * R_.v[k][r];
                    z[r] = a[r] + 2 * sg * R_.v[k][r];
                }
                if (segment_meets_wall<D>(a, y, g.n.data(), is_wall)) b |= 1u << (2 * k + t);
                else if ((bits & (4u << t)) && segment_meets_wall<D>(y, z, g.n.data(), is_wall))
                    b |= 1u << (16 + 2 * k + t);
            }
        out[x] = b;
    }
    return out;
}

// The slots a 3D march works on, their queue values reset: the stencils' own (only the
// scratch is written) unless another march holds them, then a copy. Released when destroyed.
template <int D, class S>
struct MarchSlots {
    const RiemannStencils<D>& st;
    S* slots;
    std::unique_ptr<S[]> copy;
    bool own;
    MarchSlots(const RiemannStencils<D>& s, const S* shared) : st(s) {
        const int64_t n = st.g.size;
        own = !st.scratch_busy.exchange(true, std::memory_order_acquire);
        if (own) slots = const_cast<S*>(shared);  // the stencils are not a const object
        else copy.reset(new S[static_cast<size_t>(n)]), slots = copy.get();
        constexpr int64_t kBlock = int64_t(1) << 15;  // on up to 8 threads (memory-bound)
        for_blocks((n + kBlock - 1) / kBlock, 8, [&](int64_t b) {
            for (int64_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
                if (!own) slots[i].r = shared[i].r;
                slots[i].q = MarchScratch{kInf, 0, 0, 0, 0, 0};
            }
            return true;
        });
    }
    MarchSlots(const MarchSlots&) = delete;
    MarchSlots& operator=(const MarchSlots&) = delete;
    ~MarchSlots() {
        if (own) st.scratch_busy.store(false, std::memory_order_release);
    }
};

}  // namespace geodesia
