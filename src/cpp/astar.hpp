// Goal-directed ("A*") fast marching for point-to-point legs on isotropic grids.
//
// Points are accepted in increasing u(x) + lambda * h(x), where h(x) = W_min |x - t| is a
// lower bound of the remaining distance to the target t (W_min the smallest cost): the
// front grows toward the target instead of in every direction, as in the heuristic
// option of Peyre's Toolbox Fast Marching. Unlike Dijkstra's A* on a graph, the result is
// not exact away from the optimal path: a point may be accepted before a neighbour that
// would have lowered it (the update then used fewer upwind terms, so its value is an upper
// bound). lambda in [0, 1] trades that error for speed; benchmarks/bench_astar.py measures
// both. The state is explicit (accepted / trial / far / wall): the value-ordered known set
// of the exact solver (isotropic.hpp) does not hold here.
//
// Scope: order 1 or 2, walls (inf cost or mask), one or more sub-voxel seeds (their cell
// corners start from the exact cone of the cost at the seed), targets (stop once all are
// accepted), the goal point h measures to. No labels, factoring or max_distance.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "grid.hpp"
#include "heap.hpp"
#include "progress.hpp"
#include "state.hpp"
#include "upwind.hpp"

namespace geodesia {

struct AStarInput {
    const double* cost = nullptr;
    const uint8_t* mask = nullptr;  // 1 inside the domain, or nullptr
    const double* seeds = nullptr;  // (n, D) index coordinates
    const double* seed_values = nullptr;
    int64_t n_seeds = 0;
    const double* goal = nullptr;      // (D,) index coordinates: where h measures to
    const int64_t* targets = nullptr;  // unpadded indices: stop once all are accepted
    int64_t n_targets = 0;
    double weight = 1.0;             // lambda
    int order = 2;
    Progress* progress = nullptr;  // optional: progress to report, request to stop (Cancelled)
};

template <int D>
class AStarMarcher {
   public:
    AStarMarcher(const Grid<D>& g, const AStarInput& in) : g_(g), in_(in) {}

    // Fills distance (unpadded, inf where not accepted) and state; stop: kTargets once
    // every target is accepted, else kComplete.
    MarchInfo run(double* distance, uint8_t* state) {
        u_.assign(static_cast<size_t>(g_.psize), kNaN);
        st_.assign(static_cast<size_t>(g_.psize), kWall);
        g_.for_each([&](int64_t i, int64_t p, const int64_t*) {
            const double w = in_.cost[i];
            if (w < kInf && !(in_.mask && !in_.mask[i])) {
                u_[p] = kInf;
                st_[p] = kFar;
                wmin_ = std::min(wmin_, w);
            }
        });
        for (int k = 0; k < D; ++k) {
            t_[k] = in_.goal[k];
            ih2_[k] = 1.0 / (g_.h[k] * g_.h[k]);
        }
        lambda_wmin_ = in_.weight * (wmin_ < kInf ? wmin_ : 0.0);
        QuadHeap<int64_t> heap;
        seed(heap);
        std::vector<uint8_t> want(static_cast<size_t>(g_.size), 0);
        size_t left = 0;
        for (int64_t t = 0; t < in_.n_targets; ++t) {
            std::array<int64_t, D> c;
            g_.coords(in_.targets[t], c.data());
            if (st_[g_.padded(c.data())] != kWall && !want[in_.targets[t]]) {
                want[in_.targets[t]] = 1;
                ++left;
            }
        }
        MarchInfo r;
        double front = -kInf;
        while (!heap.empty() && left > 0) {
            const Entry<int64_t> e = heap.pop();
            const int64_t p = e.p;
            if (st_[p] == kAccepted || e.key != u_[p] + heuristic(e.i)) continue;  // stale
            st_[p] = kAccepted;
            front = std::max(front, u_[p]);
            if ((++r.accepted & 0x3fff) == 0 && in_.progress) in_.progress->report(r.accepted);
            if (want[e.i]) --left;
            for (int k = 0; k < D; ++k)
                for (int s = -1; s <= 1; s += 2) {
                    const int64_t q = p + s * g_.pstride[k];
                    if (st_[q] == kAccepted || st_[q] == kWall) continue;
                    const int64_t j = e.i + s * g_.stride[k];
                    // the value from the current accepted set, even if it went up (the
                    // order-2 update is not monotone in it), never below the front when
                    // the order is exact (lambda = 0): the exact solver's semantics
                    double v = update(q, in_.cost[j]);
                    if (lambda_wmin_ == 0) v = std::max(v, front);
                    if (v != u_[q] && v < kInf) {
                        u_[q] = v;
                        st_[q] = kTrial;
                        heap.push(v + heuristic(j), q, j);
                    }
                }
        }
        r.stop = left == 0 ? kTargets : kComplete;
        r.queue_peak = static_cast<int64_t>(heap.peak());
        g_.for_each([&](int64_t i, int64_t p, const int64_t*) {
            distance[i] = st_[p] == kAccepted ? u_[p] : kInf;
            state[i] = st_[p];
        });
        return r;
    }

   private:
    const Grid<D>& g_;
    const AStarInput& in_;
    std::vector<double> u_;
    std::vector<uint8_t> st_;
    std::array<double, D> t_{}, ih2_{};
    double wmin_ = kInf, lambda_wmin_ = 0;

    double heuristic(int64_t i) const {
        if (lambda_wmin_ == 0) return 0;
        std::array<int64_t, D> c;
        g_.coords(i, c.data());
        double r2 = 0;
        for (int k = 0; k < D; ++k) {
            const double d = (static_cast<double>(c[k]) - t_[k]) * g_.h[k];
            r2 += d * d;
        }
        return lambda_wmin_ * std::sqrt(r2);
    }

    // The grid points of the cell holding x (one per axis where x is on the grid).
    template <class F>
    void corners(const double* x, F&& f) const {
        std::array<int64_t, D> base;
        if (!g_.cell_base(x, base)) throw std::invalid_argument("point outside the grid");
        g_.for_each_cell_corner(x, base, f);
    }

    void seed(QuadHeap<int64_t>& heap) {
        for (int64_t s = 0; s < in_.n_seeds; ++s) {
            const double* x = in_.seeds + s * D;
            const double v0 = in_.seed_values ? in_.seed_values[s] : 0.0;
            // cost at the seed: the mean over the open corners of its cell
            double ws = 0;
            int n = 0;
            corners(x, [&](const int64_t* c) {
                if (st_[g_.padded(c)] == kWall) return;
                ws += in_.cost[g_.index(c)];
                ++n;
            });
            if (n == 0) throw std::invalid_argument("seeds[" + std::to_string(s) + "] lies in a wall");
            ws /= n;
            corners(x, [&](const int64_t* c) {
                const int64_t p = g_.padded(c);
                if (st_[p] == kWall) return;
                double r2 = 0;
                for (int k = 0; k < D; ++k) {
                    const double d = (static_cast<double>(c[k]) - x[k]) * g_.h[k];
                    r2 += d * d;
                }
                const double v = v0 + 0.5 * (ws + in_.cost[g_.index(c)]) * std::sqrt(r2);
                if (v < u_[p]) {
                    u_[p] = v;
                    st_[p] = kTrial;
                    heap.push(v + heuristic(g_.index(c)), p, g_.index(c));
                }
            });
        }
    }

    // Upwind update at padded q from its accepted neighbours, as the exact solver's
    // (isotropic.hpp, without factoring): per axis the side with the smaller value, one-
    // sided second order where the point behind is accepted and strictly lower.
    double update(int64_t q, double w) const {
        Terms<D> t;
        for (int k = 0; k < D; ++k) {
            double bw = kInf, ba = 0, bu = 0;
            for (int s = -1; s <= 1; s += 2) {
                const int64_t q1 = q + s * g_.pstride[k];
                if (st_[q1] != kAccepted) continue;
                const double u1 = u_[q1];
                double v = u1, alpha2 = ih2_[k];
                if (in_.order == 2) {
                    const int64_t q2 = q1 + s * g_.pstride[k];
                    if (st_[q2] == kAccepted && u_[q2] < u1) {
                        v = (4.0 * u1 - u_[q2]) * (1.0 / 3.0);
                        alpha2 = 2.25 * ih2_[k];
                    }
                }
                if (v < bw) {
                    bw = v;
                    ba = alpha2;
                    bu = u1;
                }
            }
            t.w[k] = bw;
            t.a2[k] = ba;
            t.u1[k] = bu;
        }
        double umax;
        return solve_terms<D>(t, w * w, &umax);
    }
};

inline MarchInfo march_astar(int d, const int64_t* shape, const double* spacing, const AStarInput& in,
                             double* distance, uint8_t* state) {
    switch (d) {
        case 1: {
            Grid<1> g(shape, spacing);
            return AStarMarcher<1>(g, in).run(distance, state);
        }
        case 2: {
            Grid<2> g(shape, spacing);
            return AStarMarcher<2>(g, in).run(distance, state);
        }
        default: {
            Grid<3> g(shape, spacing);
            return AStarMarcher<3>(g, in).run(distance, state);
        }
    }
}

}  // namespace geodesia
