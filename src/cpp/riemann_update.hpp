// Riemannian solver, local update (riemann.hpp): the state a solve works on (distances,
// labels, walls, the seeds' frozen values and metrics), the wall sides of the stencils, and
// the local update shared by fast marching and sweeps (the one-sided first and second
// differences along each Selling offset, source factoring, the upwind quadratic).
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
#include "progress.hpp"
#include "riemann_seeds.hpp"
#include "riemann_stencils.hpp"
#include "seed_groups.hpp"
#include "state.hpp"
#include "upwind.hpp"

namespace geodesia {

struct RiemannInput {
    const double* tensors = nullptr;  // the field's own grid (no ghost cells), D x D per point: H
    const uint8_t* mask = nullptr;    // optional, nonzero inside
    const double* seeds = nullptr;    // (n, D) index coordinates
    const double* seed_values = nullptr;  // (n) initial distances
    int64_t n_seeds = 0;
    const int64_t* targets = nullptr;  // flat indices: stop once all are accepted
    int64_t n_targets = 0;
    double max_distance = kInf;
    bool factoring = true;
    int order = 2;
    bool iterative = false;  // Gauss-Seidel sweeps of U = Gamma(U) instead of fast marching
    double tol = 1e-12;
    int64_t max_sweeps = 1000;
    Progress* progress = nullptr;  // optional: progress to report, request to stop (Cancelled)
};

// The state and the local update of a RiemannSolver (its base).
template <int D>
class RiemannUpdate {
protected:
    static constexpr int M = D * (D + 1) / 2;

    RiemannUpdate(const RiemannStencils<D>& st, const RiemannInput& in, double* u, int32_t* labels, uint8_t* state)
        : st_(st), g_(st.g), in_(in), u_(u), lab_(labels), state_(state) {
        // labels kept (internally when not asked) with several factored seeds (the factoring
        // centre at x is the seed that labels x) or several seed groups (each gets its own
        // update, seed_groups.hpp, so the distances do not depend on `labels`)
        std::vector<int32_t> groups;
        if (in_.n_seeds > 1) groups = seed_groups<D>(g_, in_.seeds, in_.n_seeds);
        if (!lab_ && ((in_.factoring && in_.n_seeds > 1) || several_groups(groups))) {
            own_labels_.resize(static_cast<size_t>(g_.size));
            lab_ = own_labels_.data();
        }
        wall_.assign(static_cast<size_t>(g_.size), 0);
        if (in_.mask)
            for (int64_t i = 0; i < g_.size; ++i) wall_[i] = !in_.mask[i];
        for (int r = 0; r < D; ++r) inv_stride_[r] = 1.0 / static_cast<double>(g_.stride[r]);
        seed();
        if (lab_ && in_.n_seeds > 1) group_ = std::move(groups);
    }

    const RiemannStencils<D>& st_;
    const Grid<D>& g_;
    RiemannInput in_;
    double* u_;
    int32_t* lab_;
    uint8_t* state_;
    std::vector<uint8_t> wall_;
    std::vector<int64_t> frozen_;
    std::vector<uint8_t> frozen_flag_;
    std::vector<int32_t> own_labels_;
    std::vector<int32_t> group_;  // the seeds' groups (seed_groups.hpp), with labels and several seeds
    // Whether point y holds a label of group grp (any: grp < 0).
    GEODESIA_INLINE bool in_group(int64_t y, int32_t grp) const {
        if (grp < 0) return true;
        const int32_t l = lab_[y];
        return l >= 0 && group_[l] == grp;
    }
    double inv_stride_[D];
    RiemannSources<D> sources_;  // the seeds' metrics (source factoring) and their frozen values

    bool is_frozen(int64_t i) const { return frozen_flag_[i]; }
    // Whether y and z (= y + v) are seeds' given values with a seed's kink between them:
    // corners of sub-voxel seeds' cells (flag 2); no second difference there. The
    // factored scheme models its own seed's kink: for it only two seeds' values count.
    // (A region's points, a restart, are differenced as any.)
    GEODESIA_INLINE bool across_seed(int64_t y, int64_t z, bool fact) const {
        if (!frozen_flag_[y] || !frozen_flag_[z]) return false;
        return fact ? (lab_ && lab_[y] != lab_[z]) : ((frozen_flag_[y] & frozen_flag_[z]) & 2) != 0;
    }

    // ---- walls across stencils (walls.hpp) ------------------------------------------------
    // blocked_[x] (only with walls): bit 2 k + t, side t of term k (x -+ v) lies behind a
    // wall voxel; bit 16 + 2 k + t, so does x -+ 2 v from x -+ v (no second difference).
    std::vector<uint32_t> blocked_;
    GEODESIA_INLINE bool blocked(int64_t x, int k, int t) const {
        return !blocked_.empty() && ((blocked_[x] >> (2 * k + t)) & 1u);
    }
    GEODESIA_INLINE bool blocked2(int64_t x, int k, int t) const {
        return !blocked_.empty() && ((blocked_[x] >> (16 + 2 * k + t)) & 1u);
    }
    // The blocked sides of the stencils (riemann_stencils.hpp's blocked_sides): a wall
    // holds whatever the offsets' length.
    template <class S>
    void block_walls(const S* slots) {
        blocked_ = blocked_sides<D>(g_, wall_, st_.reach, slots);
    }

    void seed() {
        const int64_t n = g_.size;
        std::fill(u_, u_ + n, kInf);
        if (lab_) std::fill(lab_, lab_ + n, -1);
        frozen_flag_.assign(n, 0);
        sources_.place(st_, in_.tensors, in_.seeds, in_.seed_values, in_.n_seeds, in_.factoring && in_.order == 2,
                       wall_, u_, lab_, frozen_, frozen_flag_);
    }

    // Coordinates of x without integer divisions (a double reciprocal, then exact
    // correction): the local update is the solver's inner loop.
    void coords(int64_t x, double* cx) const {
        for (int r = 0; r < D - 1; ++r) {
            const int64_t st = g_.stride[r];
            int64_t c = static_cast<int64_t>(static_cast<double>(x) * inv_stride_[r]);
            if (c * st > x) --c;
            else if ((c + 1) * st <= x) ++c;
            x -= c * st;
            cx[r] = static_cast<double>(c);
        }
        cx[D - 1] = static_cast<double>(x);
    }

    // ---- local update ------------------------------------------------------------------
    // The known neighbours of x in its stencil (value <= lim), read once: per term k the
    // values of its two sides (inf: unknown), the terms with a known side (live[0, n)), and
    // the smallest known neighbour (arg, -1: none): its seed is x's label and factoring centre.
    struct Known {
        int64_t off[M];
        double un[M][2];
        int64_t y[M][2];
        int live[M], n = 0;
        int64_t arg = -1;
    };
    template <class Rec>
    GEODESIA_INLINE void known(const Rec& R, int64_t x, double lim, Known& K) const {
        double best = kInf;
        for (int k = 0; k < M; ++k) {
            K.off[k] = st_.offset(R, k);
            for (int t = 0; t < 2; ++t) {
                K.un[k][t] = kInf;
                if (!(R.bits(k) & (1u << t)) || blocked(x, k, t)) continue;
                const int64_t y = t ? x + K.off[k] : x - K.off[k];
                const double uy = u_[y];
                if (!(uy <= lim)) continue;
                K.un[k][t] = uy;
                K.y[k][t] = y;
                if (uy < best) best = uy, K.arg = y;
            }
            K.live[K.n] = k;
            K.n += (K.un[k][0] < kInf) | (K.un[k][1] < kInf);
        }
    }

    // Source factoring at x around seed lbl: u0 = |x - s|_A with A the seed's index-space
    // metric; along an offset, |x + t v - s|_A^2 = q + 2 t <A d, v> + t^2 <v, A v> with
    // d = x - s, q = <d, A d>.
    struct Centre {
        double q = 0, u0x = 0, inv_u0x = 0, Ad[D] = {};
        const double* As = nullptr;  // A's upper triangle, off-diagonal doubled (v^T A v)
    };
    GEODESIA_INLINE void centre(int64_t x, int32_t lbl, Centre& f) const {
        double cx[D], d[D];
        coords(x, cx);
        const double* A = sources_.metric(lbl);
        for (int r = 0; r < D; ++r) d[r] = cx[r] - sources_.pos[lbl * D + r];
        for (int r = 0; r < D; ++r) {
            double g = 0;
            for (int c = 0; c < D; ++c) g += A[r * D + c] * d[c];
            f.Ad[r] = g;
            f.q += d[r] * g;
        }
        f.q = std::max(0.0, f.q);
        f.u0x = std::sqrt(f.q);
        f.inv_u0x = f.u0x > 0 ? 1.0 / f.u0x : 0.0;
        f.As = sources_.sym(lbl);
    }
    // <A d, v> and <v, A v> for offset k
    template <class Rec>
    GEODESIA_INLINE void along(const Rec& R, int k, const Centre& f, double& dv, double& vav) const {
        double v[D];
        const double* As = f.As;
        for (int r = 0; r < D; ++r) v[r] = R.v[k][r], dv += f.Ad[r] * v[r];
        if constexpr (D == 2) vav = v[0] * (As[0] * v[0] + As[1] * v[1]) + As[2] * v[1] * v[1];
        else
            vav = v[0] * (As[0] * v[0] + As[1] * v[1] + As[2] * v[2]) + v[1] * (As[3] * v[1] + As[4] * v[2]) +
                  As[5] * v[2] * v[2];
    }
    // What factoring adds to a side sg of a term (alpha: 1, or 3/2 at second order): the
    // difference is taken on tau = u - u0, plus the exact derivative of u0 along the offset.
    GEODESIA_INLINE double factored_shift(const Centre& f, double sg, double dv, double vav, double alpha) const {
        const double u0y = std::sqrt(std::max(0.0, f.q + 2 * sg * dv + vav));
        double v0 = u0y, slope = sg * dv * f.inv_u0x;
        if (alpha != 1.0) {
            v0 = (4.0 * u0y - std::sqrt(std::max(0.0, f.q + 4 * sg * dv + 4 * vav))) * (1.0 / 3.0);
            slope *= 2.0 / 3.0;
        }
        return (f.u0x - v0) + slope;
    }

    // Term k's upwind side: factored (w, a, up) and plain (wp, ap).
    struct Term {
        double w, a, up, wp, ap;
    };
    // (grp >= 0: the sides labelled by group grp, with at order 2 their second point.)
    template <class Rec>
    GEODESIA_INLINE Term term(const Rec& R, int k, int64_t x, const Known& K, bool fact, const Centre& f,
                              int32_t grp) const {
        double dv = 0, vav = 0;
        if (fact) along(R, k, f, dv, vav);
        double bw = kInf, bp = kInf, aw = 1.0, apk = 1.0, bu = 0.0;
        for (int t = 0; t < 2; ++t) {
            const double uy = K.un[k][t];
            if (uy == kInf) continue;
            if (!in_group(K.y[k][t], grp)) continue;
            const double sg = t ? 1.0 : -1.0;
            // second order along the offset where x + 2 sg v is inside, known and the
            // values are monotone: alpha (u - v) with alpha = 3/2, v = (4 u(y) - u(z)) / 3
            double alpha = 1.0, v = uy;
            if (in_.order == 2 && (R.bits(k) & (4u << t)) && !blocked2(x, k, t)) {
                const int64_t y = t ? x + K.off[k] : x - K.off[k], z = t ? y + K.off[k] : y - K.off[k];
                const double uz = u_[z];
                if (uz <= uy && !across_seed(y, z, fact) && in_group(z, grp)) {
                    alpha = 1.5;
                    v = (4.0 * uy - uz) * (1.0 / 3.0);
                }
            }
            if (v < bp) bp = v, apk = alpha;
            if (fact) v += factored_shift(f, sg, dv, vav, alpha);
            if (v < bw) bw = v, bu = uy, aw = alpha;
        }
        return Term{bw, R.rho[k] * aw * aw, bu, bp, R.rho[k] * apk * apk};
    }

    // Local update of x from its known stencil neighbours (value <= lim), and its label.
    // Walls are never known: their value stays inf. With labels and several seeds, each
    // group of seeds (seed_groups.hpp: a region, or a point) among the known neighbours'
    // labels gets its own update from its own neighbours only, and the smallest wins with
    // the label of its nearest neighbour (as on grids, isotropic.hpp: an update mixing two
    // seeds' neighbours across their Voronoi boundary fell below both seeds' distances,
    // and its label travelled on along the characteristics into the other cell).
    template <class Rec>
    double local(const Rec& R, int64_t x, double lim, int32_t* label) const {
        const double v = local_scheme(R, x, lim, label);
        return near_wall(x) ? face_steps(R, x, lim, v, label) : v;
    }

    // Whether a side of x's stencil is blocked by a wall (walls.hpp).
    GEODESIA_INLINE bool near_wall(int64_t x) const { return !blocked_.empty() && blocked_[x] != 0; }

    // f(x) for p's face neighbours x beside walls that a march has not settled (skip[x]'s
    // bits 0-2: wall, frozen, accepted): the points p's acceptance may lower by face steps.
    template <class F>
    void for_face_steps(int64_t p, const uint8_t* skip, F&& f) const {
        int64_t c[D];
        g_.coords(p, c);
        for (int r = 0; r < D; ++r)
            for (int t = 0; t < 2; ++t) {
                if (t ? c[r] + 1 >= g_.n[r] : c[r] < 1) continue;
                const int64_t x = t ? p + g_.stride[r] : p - g_.stride[r];
                if (!(skip[x] & 7) && near_wall(x)) f(x);
            }
    }

    // Beside a wall a stencil can lose every side that leads on (in a one-cell gap no offset
    // of a strongly anisotropic stencil may pass without touching a wall's corner), and the
    // points behind it would stay unreached. There x also takes the straight steps from its
    // known face neighbours y, u(y) + |e|_H(x) (e the axis step; a face step never crosses a
    // wall), which bound the distance from above: the march reaches every point
    // face-connected to a seed. v: the scheme's value; the label follows the step taken.
    template <class Rec>
    double face_steps(const Rec& R, int64_t x, double lim, double v, int32_t* label) const {
        double h[D];
        axis_lengths(R, h);
        double cx[D];
        coords(x, cx);
        for (int r = 0; r < D; ++r)
            for (int t = 0; t < 2; ++t) {
                if (t ? cx[r] + 1 >= static_cast<double>(g_.n[r]) : cx[r] < 1) continue;
                const int64_t y = t ? x + g_.stride[r] : x - g_.stride[r];
                if (wall_[y] || !(u_[y] <= lim)) continue;
                const double c = u_[y] + h[r];
                if (c < v) v = c, *label = lab_ ? lab_[y] : 0;
            }
        return v;
    }
    // |e_r|_H for each axis r, H = D^-1 and D = sum rho_k v_k v_k^T the stencil's dual metric
    template <class Rec>
    static void axis_lengths(const Rec& R, double* h) {
        double d[D][D] = {};
        for (int k = 0; k < M; ++k)
            for (int a = 0; a < D; ++a)
                for (int b = 0; b < D; ++b)
                    d[a][b] += R.rho[k] * static_cast<double>(R.v[k][a]) * static_cast<double>(R.v[k][b]);
        if constexpr (D == 2) {
            const double det = d[0][0] * d[1][1] - d[0][1] * d[1][0];
            h[0] = std::sqrt(d[1][1] / det), h[1] = std::sqrt(d[0][0] / det);
        } else {
            const double c0 = d[1][1] * d[2][2] - d[1][2] * d[2][1], c1 = d[0][0] * d[2][2] - d[0][2] * d[2][0],
                         c2 = d[0][0] * d[1][1] - d[0][1] * d[1][0];
            const double det = d[0][0] * c0 - d[0][1] * (d[1][0] * d[2][2] - d[1][2] * d[2][0]) +
                               d[0][2] * (d[1][0] * d[2][1] - d[1][1] * d[2][0]);
            h[0] = std::sqrt(c0 / det), h[1] = std::sqrt(c1 / det), h[2] = std::sqrt(c2 / det);
        }
    }

    // The scheme's update of x (inf: no known side).
    template <class Rec>
    double local_scheme(const Rec& R, int64_t x, double lim, int32_t* label) const {
        Known K;
        known(R, x, lim, K);
        if (K.arg < 0) {
            *label = 0;
            return kInf;
        }
        const int32_t lbl = lab_ ? lab_[K.arg] : 0;
        *label = lbl;
        if (group_.empty() || lbl < 0) return local_one(R, x, K, lbl, -1);
        // the groups by their nearest neighbour: the one of K.arg first
        int32_t grp[2 * M], lab[2 * M];
        double val[2 * M];
        int ng = 0;
        for (int k = 0; k < M; ++k)
            for (int t = 0; t < 2; ++t) {
                const double v = K.un[k][t];
                if (v == kInf) continue;
                const int32_t l = lab_[K.y[k][t]];
                if (l < 0) continue;
                const int32_t gl = group_[l];
                int m = 0;
                while (m < ng && grp[m] != gl) ++m;
                if (m == ng) grp[ng] = gl, lab[ng] = l, val[ng++] = v;
                else if (v < val[m]) lab[m] = l, val[m] = v;
            }
        if (ng == 1) return local_one(R, x, K, lbl, grp[0]);
        double best = kInf;
        for (int m = 0; m < ng; ++m) {
            const int32_t l = grp[m] == group_[lbl] ? lbl : lab[m];
            const double v = local_one(R, x, K, l, grp[m]);
            if (v < best || (v == best && l == lbl)) best = v, *label = l;
        }
        return best;
    }

    // The update of x from the known neighbours K labelled by group grp (any: grp < 0),
    // with the factoring centre lbl.
    template <class Rec>
    double local_one(const Rec& R, int64_t x, const Known& K, int32_t lbl, int32_t grp) const {
        const bool fact = in_.factoring && lbl >= 0;
        Centre f;
        if (fact) centre(x, lbl, f);
        double w[M], a[M], up[M], wp[M], ap[M];
        for (int j = 0; j < K.n; ++j) {
            const Term t = term(R, K.live[j], x, K, fact, f, grp);
            w[j] = t.w, up[j] = t.up, a[j] = t.a;
            wp[j] = t.wp, ap[j] = t.ap;
        }
        double umax;
        if (!fact) return solve_upwind(ap, wp, up, K.n, &umax);
        const double r = solve_upwind(a, w, up, K.n, &umax);
        if (r >= umax) return r;
        return solve_upwind(ap, wp, up, K.n, &umax);
    }
};

}  // namespace geodesia
