// Riemannian eikonal equation |grad u|_{D} = 1, D = H^-1, on a Cartesian grid.
//
// Scheme (Mirebeau 2014): with Selling's decomposition D_idx = sum_i rho_i v_i v_i^T of
// the dual metric in index coordinates,
//     sum_i rho_i max(0, u(x) - u(x - v_i), u(x) - u(x + v_i))^2 = 1,
// which is monotone and causal for any anisotropy, so fast marching applies. A point x
// depends on the points x +- v_i(x) of its own stencil, so accepting p must update the
// points whose stencils contain p: the reverse stencils, built once (CSR).
// Source factoring as in the isotropic solver, with u0(x) = |x - s|_{H(s)} (H interpolated
// at the seed); at order 2 the grid points within 4 grid units of a point source are given
// the distance up front (riemann_seeds.hpp).
// In 3D the march runs in two layers (see march()): a cheap incremental update orders the
// queue, the full update gives each point its value once, when it is accepted.
// Order 1 and 2 (one-sided second differences along each offset), fast marching, point
// seeds with initial values, walls (mask), targets, max_distance, progress and
// cancellation; and the iterative (Gauss-Seidel) scheme with the same local update, as a
// cross-check.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "grid.hpp"
#include "heap.hpp"
#include "progress.hpp"
#include "riemann_seeds.hpp"
#include "riemann_update.hpp"
#include "riemann_stencils.hpp"
#include "state.hpp"
#include "upwind.hpp"

namespace geodesia {

template <int D>
class RiemannSolver : RiemannUpdate<D> {
    using Base = RiemannUpdate<D>;

public:
    static constexpr int M = Base::M;

    RiemannSolver(const RiemannStencils<D>& st, const RiemannInput& in, double* u, int32_t* labels, uint8_t* state)
        : Base(st, in, u, labels, state) {}

    // Fast marching or sweeps: fills the distances, labels (when given) and states.
    MarchInfo run() {
        if (st_.compact) {
            block_walls(st_.rec8.data());
            return in_.iterative ? iterate(st_.rec8.data()) : march(st_.rec8.data());
        }
        block_walls(st_.rec16.data());
        return in_.iterative ? iterate(st_.rec16.data()) : march(st_.rec16.data());
    }

private:
    using Base::st_;
    using Base::g_;
    using Base::in_;
    using Base::u_;
    using Base::lab_;
    using Base::state_;
    using Base::wall_;
    using Base::frozen_;
    using Base::frozen_flag_;
    using Base::own_labels_;
    using Base::inv_stride_;
    using Base::sources_;
    using Base::is_frozen;
    using Base::across_seed;
    using Base::blocked_;
    using Base::blocked;
    using Base::blocked2;
    using Base::block_walls;
    using Base::seed;
    using Base::coords;
    using Base::known;
    using Base::centre;
    using Base::along;
    using Base::factored_shift;
    using Base::term;
    using Base::local;
    using Base::near_wall;

    // In 3D, fast marching runs in two layers (as HFM does): the queue is ordered by the
    // unfactored scheme (at order 2 with the second differences of accepted values), whose
    // update is incremental: each accepted neighbour adds its term to a per-point quadratic,
    // O(1), where the full update reads the 12 neighbours and their factoring terms again.
    // When a point is accepted its value is computed once with the full scheme, from the
    // accepted neighbours. Within kFullRadius grid units of a factored seed the queue value
    // is the full update itself (there the factoring terms are large, and ordering by the
    // unfactored scheme costs accuracy). In 2D the full update (3 terms) is cheaper than the
    // extra layer, and every update is a full one. (Figures: benchmarks/RESULTS_riemann.md.)
    // The queue value and quadratic of a point live in its slot, beside its stencil record
    // (MarchScratch, riemann_stencils.hpp), and the queue looks one entry ahead, so that the
    // next point's slot and reverse stencil are fetched while the current one is processed.
    static constexpr bool kLayered = D == 3;
    static constexpr double kFullRadius = 12.0;
    // x is within radius grid units of its factored seed s (always true in 2D)
    bool near_seed(int64_t x, int32_t s, double radius) const {
        if (!kLayered) return true;
        if (!in_.factoring || s < 0) return false;
        double cx[D], d2 = 0;
        coords(x, cx);
        for (int r = 0; r < D; ++r) d2 += (cx[r] - sources_.pos[s * D + r]) * (cx[r] - sources_.pos[s * D + r]);
        return d2 < radius * radius;
    }
    // The term of the accepted neighbour p in x's quadratic (up: p's value); false when p
    // brings none (the other side of its term came first).
    template <class Rec>
    bool add_term(const Rec& R, int64_t x, int64_t p, double up, MarchScratch& Q) const {
        bool changed = false;
        for (int k = 0; k < M; ++k) {
            const int64_t off = st_.offset(R, k);
            for (int t = 0; t < 2; ++t) {
                if (!(R.bits(k) & (1u << t)) || (t ? x + off : x - off) != p || (Q.active & (3u << (2 * k))) ||
                    blocked(x, k, t))
                    continue;
                Q.active |= 1u << (2 * k + t);
                double w = up, rho = R.rho[k];
                if (in_.order == 2 && (R.bits(k) & (4u << t)) && !blocked2(x, k, t)) {
                    const double uz = u_[2 * p - x];  // x -+ 2 v
                    if (uz <= up && !across_seed(p, 2 * p - x, false)) w = (4.0 * up - uz) * (1.0 / 3.0), rho *= 2.25;
                }
                if (Q.a == 0) Q.m = w;
                const double d = w - Q.m;
                Q.a += rho, Q.b += rho * d, Q.c += rho * d * d;
                changed = true;
            }
        }
        return changed;
    }

    // ---- fast marching ------------------------------------------------------------------
    // What a fast march works on, over the slots S (stencil records, and in 3D the queue
    // values and quadratics beside them).
    template <class S>
    struct Marcher {
        using Rec = std::remove_cv_t<std::remove_reference_t<decltype(record(std::declval<const S&>()))>>;
        const S* slots;     // the stencils' slots
        S* node = nullptr;  // 3D: the slots the march writes (MarchSlots: the stencils' own, or a copy)
        double* u;          // the distances (2D: the queue values too)
        std::unique_ptr<MarchSlots<D, S>> lease;
        RadixHeap<uint32_t> queue;
        // skip[x]: bits 0-2 wall, frozen, accepted (one byte array for the inner loop);
        // bits 3-7 count the entries pushed for x (mod 32), and each entry carries the count
        // at its push: a stale entry is told without reading the queue values
        std::vector<uint8_t> skip;
        std::vector<int64_t> targets;  // sorted, unique
        std::vector<uint32_t> deps;    // the dependents of the point being accepted

        Marcher(const RiemannStencils<D>& st, const S* s, double* dist) : slots(s), u(dist) {
            if constexpr (kLayered) {
                lease = std::make_unique<MarchSlots<D, S>>(st, slots);
                node = lease->slots;
            }
        }
        // the queue value of i: in its slot's scratch in 3D (u then holds accepted values only)
        GEODESIA_INLINE double& key(int64_t i) {
            if constexpr (kLayered) return node[i].q.key;
            else return u[i];
        }
        GEODESIA_INLINE const Rec& rec(int64_t i) const {
            if constexpr (kLayered) return node[i].r;
            else return slots[i];
        }
        // the slot of i, where its queue value is in 3D (in 2D: its record)
        GEODESIA_INLINE const char* slot(int64_t i) const {
            return reinterpret_cast<const char*>(kLayered ? node + i : slots + i);
        }
        GEODESIA_INLINE bool stale(uint32_t count, uint32_t i) const { return (skip[i] >> 3) != count; }
        GEODESIA_INLINE void push(int64_t x, double nv) {
            key(x) = nv;
            skip[x] = static_cast<uint8_t>(skip[x] + 8);
            queue.push(nv, static_cast<uint32_t>(skip[x] >> 3), static_cast<uint32_t>(x));
        }
    };

    template <class S>
    MarchInfo march(const S* slots) {
        Marcher<S> m(st_, slots, u_);
        start(m);
        MarchInfo info;
        size_t left = m.targets.size();
        double front = -kInf;
        while (!m.queue.empty()) {
            const Entry<uint32_t> e = m.queue.pop();
            const int64_t p = e.i;
            if (!live(m, e)) continue;
            if (e.key > in_.max_distance) {
                info.stop = kMaxDistance;
                break;
            }
            accept(m, p, e.key, front);
            if ((++info.accepted & 0x3fff) == 0 && in_.progress) in_.progress->report(info.accepted);
            if (left && std::binary_search(m.targets.begin(), m.targets.end(), p) && --left == 0) {
                info.stop = kTargets;
                break;
            }
            relax_dependents(m, p, front);
        }
        info.queue_peak = static_cast<int64_t>(m.queue.peak());
        info.accepted = export_march(m, info.accepted);
        return info;
    }

    // The frozen points queued (3D: the others' distances reset, the queue values are in
    // the slots), the skip bytes, the targets and the progress total.
    template <class S>
    void start(Marcher<S>& m) {
        const int64_t n = g_.size;
        for (int64_t i : frozen_) {
            m.key(i) = u_[i];
            m.queue.push(u_[i], 0, static_cast<uint32_t>(i));
        }
        if (kLayered)
            for (int64_t i = 0; i < n; ++i)
                if (!frozen_flag_[i]) u_[i] = kInf;
        m.skip.resize(static_cast<size_t>(n));
        for (int64_t i = 0; i < n; ++i) m.skip[i] = (wall_[i] ? 1 : 0) | (frozen_flag_[i] ? 2 : 0);
        m.targets.assign(in_.targets, in_.targets + in_.n_targets);
        std::sort(m.targets.begin(), m.targets.end());
        m.targets.erase(std::unique(m.targets.begin(), m.targets.end()), m.targets.end());
        if (in_.progress) {
            int64_t open = 0;
            for (int64_t i = 0; i < n; ++i) open += !wall_[i];
            in_.progress->total.store(open, std::memory_order_relaxed);
        }
        m.deps.reserve(64);
    }

    // What accepting i reads first: its reverse stencil, its slot (3D) or value (2D).
    template <class S>
    GEODESIA_INLINE void prefetch_point(const Marcher<S>& m, int64_t i) const {
        __builtin_prefetch(&st_.rev[i]);
        const char* line = kLayered ? m.slot(i) : reinterpret_cast<const char*>(u_ + i);
        __builtin_prefetch(line);
        if (kLayered && sizeof(S) > 64) __builtin_prefetch(line + 64);
    }

    // Whether the popped entry e is live. Every decrease pushes a new entry; the live one
    // has the latest push count (and, against the count wrapping, the current value). A
    // live entry's point, and the next live entry's, are prefetched: the next one's data
    // arrives while this one is processed.
    template <class S>
    GEODESIA_INLINE bool live(Marcher<S>& m, const Entry<uint32_t>& e) const {
        const int64_t p = e.i;
        if ((m.skip[p] >> 3) != e.p) return false;
        prefetch_point(m, p);  // (usually done already, below)
        if (e.key != m.key(p)) return false;
        Entry<uint32_t> next;
        if (m.queue.top(&next, [&](uint32_t count, uint32_t i) { return m.stale(count, i); })) prefetch_point(m, next.i);
        return true;
    }

    // p is accepted at its queue value key; in 3D its distance is then the full update.
    template <class S>
    GEODESIA_INLINE void accept(Marcher<S>& m, int64_t p, double key, double& front) const {
        m.skip[p] |= 4;
        front = std::max(front, key);
        if (kLayered && !(m.skip[p] & 2)) {
            int32_t lbl;
            u_[p] = local(m.rec(p), p, front, &lbl);
            if (lab_) lab_[p] = lbl;
        }
    }

    // The dependents of the accepted p not yet accepted, into m.deps; scattered over the
    // grid, so all their loads start at once.
    template <class S>
    GEODESIA_INLINE void gather_dependents(Marcher<S>& m, int64_t p) const {
        m.deps.clear();
        st_.for_each_dependent(p, [&](int64_t x) {
            if (m.skip[x] & 7) return;
            m.deps.push_back(static_cast<uint32_t>(x));
            const char* line = m.slot(x);
            __builtin_prefetch(line);
            if (sizeof(S) > 64) __builtin_prefetch(line + 64);
        });
    }

    // New queue values for the dependents of the accepted p: the full update near a
    // factored seed (always in 2D), else p's term added to the quadratic (3D).
    template <class S>
    GEODESIA_INLINE void relax_dependents(Marcher<S>& m, int64_t p, double front) const {
        const double up = u_[p];
        const int32_t seed = lab_ ? lab_[p] : 0;
        // a dependent can only be near the seed when p is (reach: the longest offset)
        const bool near = near_seed(p, seed, kFullRadius + st_.reach);
        gather_dependents(m, p);
        for (const uint32_t x : m.deps) {
            if (near && near_seed(x, seed, kFullRadius)) full_update(m, x, front);
            else if constexpr (kLayered) incremental_update(m, x, p, up, front);
        }
        if (!blocked_.empty()) relax_face_steps(m, p, front);
    }

    // Beside walls the points also take face steps (RiemannUpdate::face_steps): p's face
    // neighbours there that p's acceptance may lower get the full update, with p known
    // even where its final value lies above the front (3D: the layered scheme accepts by
    // the unfactored key, and the final value may exceed it).
    template <class S>
    void relax_face_steps(Marcher<S>& m, int64_t p, double front) const {
        const double lim = std::max(front, u_[p]);
        this->for_face_steps(p, m.skip.data(), [&](int64_t x) { full_update(m, x, front, lim); });
    }

    // x's full update, from its neighbours known below lim (the front, by default)
    template <class S>
    GEODESIA_INLINE void full_update(Marcher<S>& m, int64_t x, double front, double lim = -1.0) const {
        int32_t lbl;
        const double nv = std::max(front, local(m.rec(x), x, lim < front ? front : lim, &lbl));
        if (nv < m.key(x)) {
            if (!kLayered && lab_) lab_[x] = lbl;
            m.push(x, nv);
        }
    }

    // 3D: p's term joins x's quadratic; it only lowers x's value if it is below it (at
    // order 2, w >= up).
    template <class S>
    GEODESIA_INLINE void incremental_update(Marcher<S>& m, int64_t x, int64_t p, double up, double front) const {
        MarchScratch& Q = m.node[x].q;
        if (Q.key <= up || !add_term(m.node[x].r, x, p, up, Q)) return;
        const double nv = std::max(front, quadratic_root(Q.m, Q.a, Q.b, Q.c));
        if (nv < Q.key) m.push(x, nv);
    }

    // The states; distances and labels of the points not accepted reset. Returns the
    // accepted count (3D: without the points whose full value is past max_distance).
    template <class S>
    int64_t export_march(Marcher<S>& m, int64_t accepted) {
        for (int64_t i = 0; i < g_.size; ++i) {
            uint8_t s = wall_[i] ? kWall : ((m.skip[i] & 4) ? kAccepted : (m.key(i) < kInf ? kTrial : kFar));
            if (kLayered && s == kAccepted && u_[i] > in_.max_distance) s = kTrial, --accepted;  // its value is past it
            if (s != kAccepted) {
                u_[i] = kInf;
                if (lab_) lab_[i] = -1;
            }
            state_[i] = s;
        }
        return accepted;
    }

    // ---- iterative scheme ------------------------------------------------------------------
    // Sweeps in the 2^D axis orders; "known" neighbours are those not above the point's
    // current value, as for the isotropic iterative scheme.
    template <class S>
    MarchInfo iterate(const S* slots) {
        const SweepResult r = gauss_seidel<D>(
            in_.tol, in_.max_sweeps,
            [&](int dir) {
                double change = 0;
                g_.sweep(dir, [&](const int64_t* c) {
                    const int64_t x = g_.index(c);
                    if (wall_[x] || is_frozen(x)) return;
                    int32_t lbl;
                    const auto solve = [&](double lim, int32_t* l) { return local(record(slots[x]), x, lim, l); };
                    if (gauss_seidel_update(u_[x], solve, &lbl, &change) && lab_) lab_[x] = lbl;
                });
                return change;
            },
            [&](int64_t sweeps) {
                if (in_.progress) in_.progress->report(sweeps);
            });
        MarchInfo info;
        info.sweeps = r.sweeps;
        info.residual = r.residual;
        info.stop = r.converged ? kComplete : kMaxSweeps;
        for (int64_t i = 0; i < g_.size; ++i) {
            const bool ok = !wall_[i] && u_[i] < kInf && u_[i] <= in_.max_distance;  // unreached: inf
            if (!ok) {
                u_[i] = kInf;
                if (lab_) lab_[i] = -1;
            }
            state_[i] = wall_[i] ? kWall : (ok ? kAccepted : kFar);
            info.accepted += ok;
        }
        return info;
    }
};

}  // namespace geodesia
