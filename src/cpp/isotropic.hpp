// Isotropic eikonal equation |grad u| = W on a Cartesian grid with per-axis spacing.
//
// Local solver (shared by fast marching and by the iterative scheme):
//   on each axis k the upwind one-sided difference is written alpha_k (u - w_k):
//     order 1:  alpha = 1/h,      w = u1
//     order 2:  alpha = 3/(2h),   w = (4 u1 - u2) / 3     (when u2 <= u1)
//   and the update solves sum_k alpha_k^2 (u - w_k)^2 = W^2 over the upwind axes
//   (those with w_k <= u), adding axes in increasing w.
// Source factoring: u = u0 + tau with u0 = W(s) |x - s| the exact distance of the metric
//   frozen at the seed s. Differences are taken on tau and the exact gradient of u0 is
//   added back; this only shifts w_k:
//     w_k = v_k + (u0(x) - v0_k) + sign * d_k u0(x) / alpha_k
//   where v0_k is the same finite-difference combination applied to u0. For constant
//   cost the scheme is then exact; otherwise it keeps its order near point sources.
//   With several seeds, the factoring centre at x is the seed that labels x.
//
// Memory layout: the solver's distance buffer is padded with kPad layers on every side and
// walls (mask, infinite cost, padding) hold NaN. A neighbour is "known" when its value is
// <= the current front value (fast marching: exactly the accepted points; NaN and inf
// compare false), so the inner loop reads one array and needs neither bounds checks nor a
// state array. At the end the distances, labels and states go to the caller's C-order
// arrays.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <sstream>
#include <string>
#include <vector>

#include "grid.hpp"
#include "heap.hpp"
#include "isotropic_setup.hpp"
#include "progress.hpp"
#include "seed_groups.hpp"
#include "state.hpp"
#include "upwind.hpp"

namespace geodesia {

// How far above a known neighbour's value plus its one-sided step W h a factored update may
// land before the plain update replaces it (see IsoSolver::local_one).
inline constexpr double kFactoredSlack = 1.5;

template <int D, class Idx>
class IsoSolver : IsoSetup<D> {
    using Base = IsoSetup<D>;

public:
    IsoSolver(const Grid<D>& g, const IsoInput& in, const IsoOutput& out, const IsoOptions& opt)
        : Base(g, in, out, opt) {
        if (need_labels_) group_ = std::move(Base::groups_);
    }

    MarchInfo run() {
        MarchInfo info;
        const bool f = opt_.factoring, l = need_labels_;
        if (opt_.order == 1) {
            info = f ? (l ? solve<1, true, true>() : solve<1, true, false>())
                     : (l ? solve<1, false, true>() : solve<1, false, false>());
        } else {
            info = f ? (l ? solve<2, true, true>() : solve<2, true, false>())
                     : (l ? solve<2, false, true>() : solve<2, false, false>());
        }
        finish(info);
        return info;
    }

private:
    using Base::g_;
    using Base::in_;
    using Base::out_;
    using Base::opt_;
    using Base::u_;
    using Base::lab_;
    using Base::frozen_;
    using Base::targets_;
    using Base::ih_;
    using Base::need_labels_;
    using Base::front_;
    using Base::wmin_;
    using Base::wmax_;
    using Base::sc_;
    using Base::scale_;
    using Base::open_;
    using Base::spos_;
    using Base::sw_;
    using Base::frac_;
    using Base::seeds_p_;
    using Base::is_frozen;
    using Base::across_seed;
    using Base::freeze;
    using Base::open;
    using Base::seed_cost;

    // ---- local solver ---------------------------------------------------------------
    // The distinct labels of the neighbours of padded q with a value <= lim, by increasing
    // neighbour value (at most 2 D); returns how many.
    GEODESIA_INLINE int known_labels(int64_t q, double lim, int32_t* out) const {
        const double* u = u_.get();
        double val[2 * D];
        int n = 0;
        for (int k = 0; k < D; ++k)
            for (int s = -1; s <= 1; s += 2) {
                const int64_t q1 = q + s * g_.pstride[k];
                const double v = u[q1];
                if (!(v <= lim)) continue;
                const int32_t l = lab_[q1];
                if (l < 0) continue;  // an inf value (the iterative scheme's first sweep)
                int m = 0;
                while (m < n && out[m] != l) ++m;
                if (m < n) {
                    if (v >= val[m]) continue;
                    for (; m > 0 && val[m - 1] > v; --m) val[m] = val[m - 1], out[m] = out[m - 1];
                } else {
                    for (m = n++; m > 0 && val[m - 1] > v; --m) val[m] = val[m - 1], out[m] = out[m - 1];
                }
                val[m] = v, out[m] = l;
            }
        return n;
    }

    // The seeds' groups (seed_groups.hpp: a region, or a point), with labels and several
    // seeds; else empty.
    std::vector<int32_t> group_;
    // Whether padded q holds a label of group grp (any: grp < 0).
    GEODESIA_INLINE bool in_group(int64_t q, int32_t grp) const {
        if (grp < 0) return true;
        const int32_t l = lab_[q];
        return l >= 0 && group_[l] == grp;
    }

    // Source factoring at grid point c around seed lbl: u0 = W(s) |x - s|.
    struct Source {
        std::array<double, D> d{};  // x - s, physical
        double r2 = 0, ws = 0;      // |x - s|^2, W(s)
        double u0x = 0, ir = 0;     // u0(x), 1 / |x - s| (0 at the seed)
    };
    GEODESIA_INLINE Source source(int32_t lbl, const int64_t* c) const {
        Source f;
        f.ws = sw_[lbl];
        for (int k = 0; k < D; ++k) {
            f.d[k] = static_cast<double>(c[k]) * g_.h[k] - spos_[lbl * D + k];
            f.r2 += f.d[k] * f.d[k];
        }
        const double r = std::sqrt(f.r2);
        f.u0x = f.ws * r;
        f.ir = r > 0 ? 1.0 / r : 0.0;
        return f;
    }

    // The upwind term of axis k at padded q from the neighbours whose value is <= lim and,
    // when grp >= 0, whose label is a seed of group grp (its second neighbour too, at
    // order 2): w (inf when neither side is known), alpha, and the neighbour value u1.
    struct AxisTerm {
        double w, alpha, u1;
    };
    template <int Order, bool Fact, bool Loose>
    GEODESIA_INLINE AxisTerm axis_term(int64_t q, int k, double lim, int32_t grp, const Source& f) const {
        const double* u = u_.get();
        // unknown sides end as +inf; the data-dependent choices avoid branches
        double bw = kInf, ba = 0, bu = 0;
        for (int s = -1; s <= 1; s += 2) {
            const int64_t q1 = q + s * g_.pstride[k];
            const double u1 = u[q1];
            // false for NaN walls, unreached points and (grp >= 0) other groups' points
            const bool known = u1 <= lim && in_group(q1, grp);
            double alpha = ih_[k], v = u1;
            [[maybe_unused]] bool second = false;
            if constexpr (Order == 2) {
                // one-sided second order where the line is monotone; without factoring
                // strictly so, not to difference across the kink between two seeds of
                // equal value (the factored scheme corrects for the kink of the distance
                // to its own point source, as between the corners of a sub-voxel seed's
                // cell)
                const int64_t q2 = q1 + s * g_.pstride[k];
                const double u2 = u[q2];
                second = Loose ? u2 <= u1 : u2 < u1;
                second = second && in_group(q2, grp);
                // nor across a seed: two frozen corners of sub-voxel seeds' cells in a row
                // along k hold a seed between them, where the distance has its kink (the
                // factored scheme models the kink of its own seed: there only two seeds'
                // points count); a region's points (a restart) are differenced as any
                if (second && is_frozen(q1) && is_frozen(q2))
                    second = Fact ? !(lab_ && lab_[q1] != lab_[q2]) : !across_seed(q1, q2, k);
                alpha = second ? 1.5 * ih_[k] : alpha;
                v = second ? (4.0 * u1 - u2) * (1.0 / 3.0) : v;
            }
            if constexpr (Fact) {
                if (!known) continue;  // spare the square roots
                v += factored_shift<Order>(f, k, s, second);
            }
            v = known ? v : kInf;
            const bool take = v < bw;
            bw = take ? v : bw;
            ba = take ? alpha : ba;
            bu = take ? u1 : bu;
        }
        return AxisTerm{bw, ba, bu};
    }

    // What factoring adds to the side s of axis k: u0(x) minus the difference of u0 that
    // the term takes, minus the exact derivative of u0 along -s e_k divided by alpha.
    template <int Order>
    GEODESIA_INLINE double factored_shift(const Source& f, int k, int s, bool second) const {
        const double h = g_.h[k], sh = s * h;
        const double e1 = f.r2 + 2 * sh * f.d[k] + h * h;
        const double v1 = f.ws * std::sqrt(e1 > 0 ? e1 : 0.0);
        double v0 = v1;
        if constexpr (Order == 2) {
            const double e2 = f.r2 + 4 * sh * f.d[k] + 4 * h * h;
            const double v2 = f.ws * std::sqrt(e2 > 0 ? e2 : 0.0);
            v0 = second ? (4.0 * v1 - v2) * (1.0 / 3.0) : v1;
        }
        const double grad = -s * f.ws * f.d[k] * f.ir;
        return (f.u0x - v0) - grad * (second ? (2.0 / 3.0) * g_.h[k] : g_.h[k]);
    }

    // New value at padded q / unpadded j / coordinates c from the neighbours whose value
    // is <= lim (the known ones), and its label in *label. With labels, each group of
    // seeds among the known neighbours' labels (seed_groups.hpp: a region, or a point) gets
    // its own update from its own neighbours only, and the smallest wins with its label.
    // An update that mixed the neighbours of two seeds across their Voronoi boundary
    // (where their distances meet at a kink) fell below both seeds' distances, and its
    // label, taken from one neighbour, drifted from its value: the wrong label then
    // travelled on along that seed's characteristics, away from the boundary. A region's
    // points still share their updates (their distances meet smoothly).
    template <int Order, bool Fact, bool Lab>
    double local(int64_t q, int64_t j, const int64_t* c, double lim, int32_t* label) const {
        if constexpr (Lab) {
            int32_t lbls[2 * D];
            const int n = known_labels(q, lim, lbls);
            *label = n ? lbls[0] : -1;
            if (n == 0) return kInf;
            if (group_.empty()) return local_one<Order, Fact>(q, j, c, lim, lbls[0], -1);
            // one update per group, labelled by the seed of its nearest neighbour
            double best = kInf;
            for (int m = 0; m < n; ++m) {
                const int32_t gm = group_[lbls[m]];
                bool seen = false;
                for (int i = 0; i < m; ++i) seen |= group_[lbls[i]] == gm;
                if (seen) continue;
                const double v = local_one<Order, Fact>(q, j, c, lim, lbls[m], gm);
                if (v < best) best = v, *label = lbls[m];
            }
            return best;
        } else {
            *label = 0;
            return local_one<Order, Fact>(q, j, c, lim, 0, -1);
        }
    }

    // The update at q from the known neighbours labelled by the seeds of group grp (any:
    // grp < 0) with the factoring centre lbl.
    template <int Order, bool Fact, bool Loose = Fact>
    double local_one(int64_t q, int64_t j, const int64_t* c, double lim, int32_t lbl, int32_t grp) const {
        [[maybe_unused]] Source f;
        if constexpr (Fact) f = source(lbl, c);
        Terms<D> t;
        [[maybe_unused]] double extra = 0;
        for (int k = 0; k < D; ++k) {
            const AxisTerm a = axis_term<Order, Fact, Loose>(q, k, lim, grp, f);
            t.w[k] = a.w;
            t.a2[k] = a.alpha * a.alpha;
            t.u1[k] = a.u1;
            if constexpr (Fact) {
                // No known neighbour on this axis, next to a sub-voxel seed: the point is
                // a discrete minimum along k although u0 is not, so take d_k tau = 0 and
                // keep the exact d_k u0 (otherwise its square is lost, an O(h) error).
                if (a.w == kInf && std::fabs(f.d[k]) < g_.h[k]) {
                    const double gk = f.ws * f.d[k] * f.ir;
                    extra += gk * gk;
                }
            }
        }
        const double W = in_.cost[j] * sc_;
        double umax;
        if constexpr (Fact) {
            // The factored update is kept only when it is causal (not below the known
            // neighbours it uses): it is wherever the cost is smooth around the seed. A
            // cost that jumps near the seed makes u0 a poor model; the plain update then
            // takes over, so distances never decrease along the front.
            // Nor may it exceed the one-sided step from a known neighbour by much (a cost
            // that jumps by orders of magnitude between cells gave values up to 30x the
            // plain scheme's): 1.5 W h above the neighbour leaves smooth costs untouched.
            double ub = kInf;
            for (int k = 0; k < D; ++k)
                if (t.w[k] < kInf) ub = std::min(ub, t.u1[k] + kFactoredSlack * W * g_.h[k]);
            const double r = solve_terms(t, std::max(0.0, W * W - extra), &umax);
            if (r >= umax && r <= ub) return r;
            return local_one<Order, false, true>(q, j, c, lim, lbl, grp);
        } else {
            return solve_terms(t, W * W, &umax);
        }
    }

    template <int Order, bool Fact, bool Lab>
    MarchInfo solve() {
        return opt_.iterative ? iterate<Order, Fact, Lab>() : march<Order, Fact, Lab>();
    }

    // ---- fast marching ----------------------------------------------------------------
    template <int Order, bool Fact, bool Lab>
    MarchInfo march() {
        if (opt_.bucket_width > 0) {
            double hmin = g_.h[0], hmax = g_.h[0];
            for (int k = 1; k < D; ++k) hmin = std::min(hmin, g_.h[k]), hmax = std::max(hmax, g_.h[k]);
            const double delta = opt_.bucket_width * wmin_ * hmin;
            check_buckets(delta, hmax);
            UntidyQueue<Idx> queue(delta);
            return march_with<Order, Fact, Lab>(queue);
        }
        RadixHeap<Idx> queue;
        return march_with<Order, Fact, Lab>(queue);
    }

    // The untidy queue holds the keys between the front and the front plus the largest
    // step of an update (about W_max h_max sqrt(D)), or the seeds' spread of values, in
    // buckets of delta: refused up front when that needs more than 2^24 buckets (a
    // bucket_width far below the cost's range grew the queue to gigabytes).
    void check_buckets(double delta, double hmax) const {
        constexpr double kMaxBuckets = 16777216.0;
        double lo = kInf, hi = -kInf;
        for (int64_t s = 0; s < in_.n_seeds; ++s) {
            const double v = (in_.seed_values ? in_.seed_values[s] : 0.0) * scale_;
            lo = std::min(lo, v), hi = std::max(hi, v);
        }
        const double span = (in_.n_seeds ? hi - lo : 0.0) + 2.0 * wmax_ * sc_ * hmax * std::sqrt(double(D));
        const double need = span / delta;
        if (!(need <= kMaxBuckets)) {
            std::ostringstream msg;
            msg << "bucket_width: " << opt_.bucket_width << " would need about " << need
                << " buckets (the cost spans " << wmax_ * sc_ / wmin_ << " x its minimum); use at least "
                << opt_.bucket_width * need / kMaxBuckets << ", or the exact queue (bucket_width=None)";
            throw std::invalid_argument(msg.str());
        }
    }

    template <int Order, bool Fact, bool Lab, class Queue>
    MarchInfo march_with(Queue& queue) {
        MarchInfo info;
        double* u = u_.get();
        std::array<int64_t, D> c{};
        for (int64_t p : seeds_p_) {
            // seeds are pushed with their unpadded index
            std::array<int64_t, D> pc{};
            int64_t r = p;
            for (int k = 0; k < D; ++k) {
                pc[k] = r / g_.pstride[k] - kPad;
                r %= g_.pstride[k];
            }
            queue.push(u[p], static_cast<Idx>(p), static_cast<Idx>(g_.index(pc.data())));
        }
        size_t targets_left = targets_.size();
        std::vector<uint8_t> hit(targets_.size(), 0);
        while (!queue.empty()) {
            const Entry<Idx> e = queue.pop();
            const int64_t p = e.p, i = e.i;
            if (e.key != u[p]) continue;  // stale: a lower value was queued since
            if (e.key > opt_.max_distance) {
                info.stop = kMaxDistance;
                break;
            }
            if (e.key > front_) front_ = e.key;
            if ((++info.accepted & 0xffff) == 0 && opt_.progress) opt_.progress->report(info.accepted);
            if (targets_left) {
                auto it = std::lower_bound(targets_.begin(), targets_.end(), i);
                if (it != targets_.end() && *it == i && !hit[it - targets_.begin()]) {
                    hit[it - targets_.begin()] = 1;
                    if (--targets_left == 0) {
                        info.stop = kTargets;
                        break;
                    }
                }
            }
            if constexpr (Fact) g_.coords(i, c.data());
            const double lim = front_;
            for (int k = 0; k < D; ++k)
                for (int s = -1; s <= 1; s += 2) {
                    const int64_t q = p + s * g_.pstride[k];
                    const double uq = u[q];
                    if (!(uq > lim)) continue;  // known, or a wall (NaN)
                    const int64_t j = i + s * g_.stride[k];
                    c[k] += s;
                    int32_t lbl;
                    // never below the front: acceptance stays in increasing order even
                    // where adding a known neighbour switches the update to another branch
                    const double nv = std::max(lim, local<Order, Fact, Lab>(q, j, c.data(), lim, &lbl));
                    c[k] -= s;
                    // the value from the current known set, even if it went up (the
                    // order-2 update is not monotone in its known set): fast marching then
                    // solves exactly the discrete system that the iterative scheme does
                    if (nv != uq && !is_frozen(q)) {
                        u[q] = nv;
                        if constexpr (Lab) lab_[q] = lbl;
                        queue.push(nv, static_cast<Idx>(q), static_cast<Idx>(j));
                    }
                }
        }
        if (info.stop == kComplete) front_ = kInf;  // everything reachable was reached
        info.queue_peak = static_cast<int64_t>(queue.peak());
        return info;
    }

    // ---- iterative scheme: Gauss-Seidel sweeps of U = Gamma(U) --------------------------
    // The same local solver, with "known" meaning a neighbour value <= the current value
    // at the point, which at the fixed point is the set fast marching accepted first.
    template <int Order, bool Fact, bool Lab>
    MarchInfo iterate() {
        double* u = u_.get();
        const SweepResult r = gauss_seidel<D>(
            opt_.tol, opt_.max_sweeps,
            [&](int dir) {
                double change = 0;
                g_.sweep(dir, [&](const int64_t* c) {
                    const int64_t p = g_.padded(c);
                    if (std::isnan(u[p]) || is_frozen(p)) return;
                    int32_t lbl;
                    const auto solve = [&](double lim, int32_t* l) {
                        return local<Order, Fact, Lab>(p, g_.index(c), c, lim, l);
                    };
                    if (gauss_seidel_update(u[p], solve, &lbl, &change)) {
                        if constexpr (Lab) lab_[p] = lbl;
                    }
                });
                return change;
            },
            [&](int64_t sweeps) {
                if (opt_.progress) opt_.progress->report(sweeps);
            });
        front_ = opt_.max_distance;
        MarchInfo info;
        info.sweeps = r.sweeps;
        info.residual = r.residual;
        info.stop = r.converged ? kComplete : kMaxSweeps;
        return info;
    }

    // The caller's arrays from the padded buffers: states, distances (unreached: inf) and
    // labels (unreached: -1).
    void finish(MarchInfo& info) {
        const double* u = u_.get();
        const int32_t* lab = lab_.get();
        const double lim = std::min(front_, opt_.max_distance);
        const double inv = 1.0 / scale_;  // exact: a power of two
        int64_t accepted = 0;
        bool overflow = false;  // an accepted distance beyond the largest double
        const int64_t row = g_.n[D - 1];
        for (int64_t i = 0; i < g_.size; i += row) {
            std::array<int64_t, D> c{};
            g_.coords(i, c.data());
            const int64_t p = g_.padded(c.data());
            for (int64_t x = 0; x < row; ++x) {
                double v = u[p + x];
                uint8_t s;
                if (std::isnan(v)) {
                    s = kWall;
                    v = kInf;
                } else if (v <= lim && v < kInf) {
                    s = kAccepted;
                    ++accepted;
                } else {
                    s = v < kInf ? kTrial : kFar;
                    v = kInf;
                }
                out_.state[i + x] = s;
                out_.distance[i + x] = v * inv;
                overflow |= s == kAccepted && !(v * inv < kInf);
                if (out_.labels) out_.labels[i + x] = s == kAccepted ? lab[p + x] : -1;
            }
        }
        info.accepted = accepted;
        if (overflow)
            throw std::invalid_argument(
                "cost: distances exceed the floating-point range (1.8e308): rescale the cost or the spacing");
    }
};

template <int D>
MarchInfo solve_isotropic(const int64_t* shape, const double* spacing, const IsoInput& in,
                        const IsoOutput& out, const IsoOptions& opt) {
    // spacing far from 1 is scaled by a power of two, like the cost (see build())
    double hmin = spacing[0], hmax = spacing[0];
    for (int k = 1; k < D; ++k) hmin = std::min(hmin, spacing[k]), hmax = std::max(hmax, spacing[k]);
    IsoOptions o = opt;
    double scaled[D];
    if (hmax / hmin > 1e100) throw std::invalid_argument("spacing spans more than 100 orders of magnitude");
    if (hmax > 0x1p50 || hmin < 0x1p-50)
        o.spacing_scale = std::ldexp(1.0, -pow2_exponent(hmin, hmax));
    for (int k = 0; k < D; ++k) scaled[k] = spacing[k] * o.spacing_scale;
    Grid<D> g(shape, scaled);
    if (g.psize < static_cast<int64_t>(std::numeric_limits<uint32_t>::max())) {
        IsoSolver<D, uint32_t> s(g, in, out, o);
        return s.run();
    }
    IsoSolver<D, uint64_t> s(g, in, out, o);
    return s.run();
}

}  // namespace geodesia
