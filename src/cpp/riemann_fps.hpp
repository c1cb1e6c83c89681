// Farthest-point sampling of a 2-D grid under a Riemannian metric, in one core call.
//
// Each new sample is the grid point farthest from the samples so far (the largest
// distance of the map, ties to the lowest flat index); its march runs to that distance r
// (its Voronoi cell lies within it) and the map keeps the smaller distance, with the new
// label where the new one is smaller. Every march is the Riemannian solver's own fast march
// (riemann.hpp, 2-D: the full update on every dependent, the same queue and the same order
// of updates), from one point seed, with order, factoring and walls as given, so the map is
// what one march per sample gives (geodesia.sampling.fps, geodesia.meshing.image_samples),
// bit for bit. What is kept across samples: the march's arrays (distances, skip bytes,
// frozen flags; every march resets only the points it touched) and the largest distance of
// each tile of 16 x 16 points of the map (a march re-scans the tiles it lowered; the
// argmax reads the tiles only). With FpsState::prune the marches stop where they bring no
// point closer: less work, other samples.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "heap.hpp"
#include "progress.hpp"
#include "riemann_stencils.hpp"
#include "riemann_update.hpp"
#include "upwind.hpp"

namespace geodesia {

// The map and the samples (the field's own grid, no ghost cells: h x w, C order).
struct FpsState {
    double* distance = nullptr;  // (h w) in/out: the map of the samples so far (inf: unreached)
    int32_t* labels = nullptr;   // (h w) in/out: the sample nearest each point
    int64_t* points = nullptr;   // (n, 2) out: rows [first, n), grid indices
    double* radii = nullptr;     // (n) out: radii[k - 1], the largest distance with k samples, k in [first, n]
    int64_t first = 1, n = 1;
    bool stop_unreachable = false;  // stop when the largest distance is not > 0 and finite
    // A march stops at the points it does not bring closer: they keep the value it gives them
    // (their neighbours read it) but update no dependent. Not the same map as a march to r
    // (near the cells' sides a value may miss a term), and much less work.
    bool prune = false;
};

// The largest value of each tile of the map (non-finite values count as -1, as
// np.where(np.isfinite(d), d, -1) does), ties to the lowest flat index.
class TileMax {
public:
    static constexpr int64_t kTile = 16;
    TileMax(const double* d, int64_t h, int64_t w)
        : d_(d), h_(h), w_(w), th_((h + kTile - 1) / kTile), tw_((w + kTile - 1) / kTile) {
        val_.resize(static_cast<size_t>(th_ * tw_));
        idx_.resize(val_.size());
        dirty_.assign(val_.size(), 0);
        for (int64_t t = 0; t < th_ * tw_; ++t) rescan(t);
    }
    // the point at flat index i changed
    void touch(int64_t i) {
        const int64_t t = (i / w_) / kTile * tw_ + (i % w_) / kTile;
        if (!dirty_[t]) dirty_[t] = 1, pending_.push_back(t);
    }
    // the flat index of the largest value (the first one in C order)
    int64_t argmax() {
        for (const int64_t t : pending_) rescan(t), dirty_[t] = 0;
        pending_.clear();
        double best = -kInf;
        int64_t arg = -1;
        for (size_t t = 0; t < val_.size(); ++t)
            if (val_[t] > best || (val_[t] == best && idx_[t] < arg)) best = val_[t], arg = idx_[t];
        return arg;
    }

private:
    static double value(double v) { return std::isfinite(v) ? v : -1.0; }
    void rescan(int64_t t) {
        const int64_t r0 = t / tw_ * kTile, c0 = t % tw_ * kTile;
        double best = -kInf;
        int64_t arg = -1;
        for (int64_t r = r0; r < std::min(h_, r0 + kTile); ++r)
            for (int64_t c = c0; c < std::min(w_, c0 + kTile); ++c)
                if (value(d_[r * w_ + c]) > best) best = value(d_[r * w_ + c]), arg = r * w_ + c;
        val_[t] = best, idx_[t] = arg;
    }
    const double* d_;
    int64_t h_, w_, th_, tw_;
    std::vector<double> val_;
    std::vector<int64_t> idx_, pending_;
    std::vector<uint8_t> dirty_;
};

// The march's own distance array, allocated before the update state that points at it.
struct FpsBuffer {
    explicit FpsBuffer(int64_t n) : u(static_cast<size_t>(n), kInf) {}
    std::vector<double> u;
};

template <int D>
class RiemannFps : FpsBuffer, RiemannUpdate<D> {
    static_assert(D == 2, "farthest-point sampling in the core is 2-D (the 3-D march is layered)");
    using Base = RiemannUpdate<D>;

public:
    // in: the tensors, mask, order, factoring and progress (its seeds are ignored).
    RiemannFps(const RiemannStencils<D>& st, const RiemannInput& in)
        : FpsBuffer(st.g.size), Base(st, no_seeds(in), u.data(), nullptr, nullptr) {
        if (st_.compact) block_walls(st_.rec8.data());
        else block_walls(st_.rec16.data());
        skip_.resize(static_cast<size_t>(g_.size));
        for (int64_t i = 0; i < g_.size; ++i) skip_[i] = wall_[i] ? 1 : 0;
    }

    // Samples first..n - 1 into s (see FpsState); returns how many samples there are (n,
    // or fewer with stop_unreachable).
    int64_t run(FpsState& s) {
        const int64_t h = st_.n0[0], w = st_.n0[1];
        TileMax tiles(s.distance, h, w);
        for (int64_t k = s.first;; ++k) {
            const int64_t idx = tiles.argmax();
            const double r = s.distance[idx];
            s.radii[k - 1] = r;
            if (k == s.n) return k;
            if (s.stop_unreachable && !(r > 0 && std::isfinite(r))) return k;
            if (in_.progress) in_.progress->done.store(k - s.first, std::memory_order_relaxed);
            check();
            s.points[2 * k] = idx / w, s.points[2 * k + 1] = idx % w;
            const double seed[2] = {static_cast<double>(idx / w + st_.lo[0]), static_cast<double>(idx % w + st_.lo[1])};
            if (s.prune && !bound_) {  // the map on the solver's grid (ghost cells: what the marches gave)
                best_.assign(static_cast<size_t>(g_.size), kInf);
                for (int64_t i = 0; i < h * w; ++i) best_[(i / w + st_.lo[0]) * g_.stride[0] + i % w + st_.lo[1]] = s.distance[i];
                bound_ = best_.data();
            }
            if (st_.compact) march(st_.rec8.data(), seed, r);
            else march(st_.rec16.data(), seed, r);
            merge(s, k, tiles);
        }
    }

private:
    using Base::st_;
    using Base::g_;
    using Base::in_;
    using Base::u_;
    using Base::wall_;
    using Base::frozen_;
    using Base::frozen_flag_;
    using Base::sources_;
    using Base::blocked_;
    using Base::block_walls;
    using Base::local;
    using Base::near_wall;

    // Ctrl-C or a cancel request: throws Cancelled
    void check() const {
        if (in_.progress && in_.progress->stop_requested()) throw Cancelled();
    }

    static RiemannInput no_seeds(RiemannInput in) {
        in.seeds = nullptr, in.seed_values = nullptr, in.n_seeds = 0;
        in.targets = nullptr, in.n_targets = 0;
        return in;
    }

    // One march from the point seed, to max_distance r, as RiemannSolver::march (2-D):
    // the seed's values frozen and queued, then accept, update the dependents.
    template <class S>
    void march(const S* slots, const double* seed, double r) {
        in_.seeds = seed, in_.n_seeds = 1, in_.max_distance = r;
        frozen_.clear();
        sources_.place(st_, in_.tensors, seed, nullptr, 1, in_.factoring && in_.order == 2, wall_, u_, nullptr, frozen_,
                       frozen_flag_);
        RadixHeap<uint32_t> queue;
        for (const int64_t i : frozen_) {
            skip_[i] |= 2;
            touched_.push_back(i);
            queue.push(u_[i], 0, static_cast<uint32_t>(i));
        }
        const auto stale = [&](uint32_t count, uint32_t i) { return (skip_[i] >> 3) != count; };
        double front = -kInf;
        int64_t accepted = 0;
        while (!queue.empty()) {
            const Entry<uint32_t> e = queue.pop();
            const int64_t p = e.i;
            if ((skip_[p] >> 3) != e.p || e.key != u_[p]) continue;
            Entry<uint32_t> next;  // what the next point reads, fetched while this one is processed
            if (queue.top(&next, stale)) __builtin_prefetch(&st_.rev[next.i]), __builtin_prefetch(u_ + next.i);
            if (e.key > in_.max_distance) break;
            skip_[p] |= 4;
            front = std::max(front, e.key);
            if (bound_ && !(e.key < bound_[p])) continue;  // pruned: not brought closer
            if ((++accepted & 0x3fff) == 0) check();
            deps_.clear();
            st_.for_each_dependent(p, [&](int64_t x) {  // (scattered: all their loads start at once)
                if (skip_[x] & 7) return;
                deps_.push_back(static_cast<uint32_t>(x));
                __builtin_prefetch(slots + x);
            });
            for (const uint32_t x : deps_) update(slots, queue, x, front);
            if (!blocked_.empty()) face_steps(slots, queue, p, front);
        }
    }

    // x's full update from its neighbours known below lim (the front, by default)
    template <class S>
    GEODESIA_INLINE void update(const S* slots, RadixHeap<uint32_t>& queue, int64_t x, double front, double lim = -1.0) {
        int32_t lbl;
        const double nv = std::max(front, local(record(slots[x]), x, lim < front ? front : lim, &lbl));
        if (!(nv < u_[x])) return;
        if (u_[x] == kInf) touched_.push_back(x);
        u_[x] = nv;
        skip_[x] = static_cast<uint8_t>(skip_[x] + 8);
        queue.push(nv, static_cast<uint32_t>(skip_[x] >> 3), static_cast<uint32_t>(x));
    }

    // Beside walls: p's face neighbours that p's acceptance may lower (as RiemannSolver).
    template <class S>
    void face_steps(const S* slots, RadixHeap<uint32_t>& queue, int64_t p, double front) {
        const double lim = std::max(front, u_[p]);
        this->for_face_steps(p, skip_.data(), [&](int64_t x) { update(slots, queue, x, front, lim); });
    }

    // The accepted points of the field's grid that the march brought closer take its
    // distance and label k; every touched point is reset for the next march.
    void merge(FpsState& s, int64_t k, TileMax& tiles) {
        const int64_t w = st_.n0[1];
        for (const int64_t x : touched_) {
            const int64_t r = x / g_.stride[0] - st_.lo[0], c = x % g_.stride[0] - st_.lo[1];
            const bool inner = r >= 0 && r < st_.n0[0] && c >= 0 && c < w;
            if ((skip_[x] & 4) && inner && u_[x] < s.distance[r * w + c]) {
                s.distance[r * w + c] = u_[x];
                s.labels[r * w + c] = static_cast<int32_t>(k);
                tiles.touch(r * w + c);
            }
            if (bound_ && (skip_[x] & 4)) bound_[x] = std::min(bound_[x], u_[x]);
            u_[x] = kInf;
            skip_[x] = wall_[x] ? 1 : 0;
            frozen_flag_[x] = 0;
        }
        touched_.clear();
    }

    std::vector<uint8_t> skip_;  // as RiemannSolver's: wall, frozen, accepted, push count
    std::vector<int64_t> touched_;  // the points the march gave a value
    std::vector<uint32_t> deps_;
    std::vector<double> best_;  // with prune: the map on the solver's grid
    double* bound_ = nullptr;   // best_.data() once pruning
};

}  // namespace geodesia
