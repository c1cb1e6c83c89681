// Geodesic backtracking: descend a solved distance map u from a start point to a seed.
//
// The path integrates gamma' = -V(gamma) with V = D grad u the geodesic flow (in index
// coordinates), built at the grid points on the stencils of the schemes: for an isotropic
// cost V_k = d_k u / (W^2 h_k^2); for a tensor field, from Selling's decomposition of the
// index-space dual D = sum_i rho_i v_i v_i^T, V = sum_i rho_i (d_{v_i} u) v_i. The
// derivatives d_v u are centred where u is monotone through the point along v (second
// order), and upwind one-sided at ridges, minima and next to unreached points (where the
// centred difference would average two fronts). V is interpolated multilinearly
// (unreached corners left out), and the path advances by midpoint (RK2) steps of fixed
// length in index units along -V/|V|.
//
// Robustness: a step is kept only if it lowers the interpolated distance. Otherwise it is
// halved (down to 1/16), and then replaced by a discrete step: from a point off the grid
// to the lowest corner of its cell (not above the interpolated value), from a grid point
// to the lowest of its 3^D neighbours and, for tensors, the ends of its Selling offsets
// (the scheme's own stencil: a fast-marching value always has a lower neighbour there,
// however long the offsets), never across a wall voxel (walls.hpp), the neighbours the
// Riemannian stencils skip. From a grid point the step must lower u, so the path cannot
// loop; a cap on the number of continuous steps switches to pure discrete descent, which
// ends after at most two steps per grid point. A discrete step longer than two cells is
// cut into pieces of at most two cells. The path ends exactly at a seed once it is within
// two cells of it. At the grid's edge a tensor value may come from the ghost cells beyond
// it: a stuck descent there steps to the lowest point within the stencil's reach; next to
// walls it may step past the corner of a wall voxel (the value came around it). If it
// meets a discrete local minimum of u elsewhere, seed stays -1 and the caller raises.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "progress.hpp"
#include "selling.hpp"
#include "state.hpp"
#include "walls.hpp"

namespace geodesia {

struct BacktrackInput {
    const double* u = nullptr;       // distance, C order, inf where not reached
    const uint8_t* state = nullptr;  // state codes (state.hpp), C order
    const double* cost = nullptr;    // isotropic cost W (or nullptr)
    const double* tensors = nullptr; // physical metric tensors H, (N, d, d) (or nullptr)
    const double* spacing = nullptr;
    const double* seeds = nullptr;   // (n_seeds, d) index coordinates
    int64_t n_seeds = 0;
    double step = 0.25;              // index units
    int64_t max_steps = 0;           // continuous steps before pure discrete descent
    Progress* progress = nullptr;    // optional: request to stop (Cancelled)
};

struct BacktrackResult {
    std::vector<double> points;  // flattened (n, d)
    int64_t seed = -1;           // seed the path ended at (-1: a local minimum elsewhere)
    int64_t discrete_steps = 0;  // steps taken by the discrete fallback
};

template <int D>
class Backtracker {
   public:
    static constexpr double kEndRadius = 2.0;  // cells: the path ends with a segment to a seed this close
    // cells: the disc around a point source whose values the Riemannian solver gives up
    // front (riemann_seeds.hpp: segment lengths, with local minima on a rough field); a
    // descent stuck there ends with a straight segment, in pieces of kEndRadius at most
    static constexpr double kDiscRadius = 4.5;
    Backtracker(const int64_t* shape, const BacktrackInput& in) : in_(in) {
        int64_t s = 1;
        for (int k = D - 1; k >= 0; --k) {
            shape_[k] = shape[k];
            stride_[k] = s;
            s *= shape[k];
        }
        for (int64_t i = 0; i < s && !walls_; ++i) walls_ = in_.state[i] == kWall;
    }

    BacktrackResult run(const double* start) {
        BacktrackResult r;
        std::array<double, D> p;
        for (int k = 0; k < D; ++k) p[k] = start[k];
        push(r, p);
        double up = interp_u(p);
        if (!std::isfinite(up)) return r;
        int64_t cont = 0;
        double floor_u = std::numeric_limits<double>::infinity();  // the last discrete step's value
        const int64_t max_total = in_.max_steps + 4 * total() + 16;
        for (int64_t it = 0; it < max_total; ++it) {
            if ((it & 0xfff) == 0xfff && in_.progress) in_.progress->report(it);
            const int64_t s = near_seed(p);
            if (s >= 0) {
                std::array<double, D> q;
                for (int k = 0; k < D; ++k) q[k] = in_.seeds[s * D + k];
                if (dist2(p, q) > 0) push(r, q);
                r.seed = s;
                return r;
            }
            bool moved = false;
            if (cont < in_.max_steps) {
                for (double h = in_.step; h >= in_.step / 16 && !moved; h *= 0.5) {
                    std::array<double, D> q;
                    if (!rk2(p, h, q)) break;
                    const double uq = interp_u(q);
                    if (uq < up) {
                        p = q;
                        up = uq;
                        moved = true;
                        ++cont;
                    }
                }
            }
            if (!moved) {
                std::array<double, D> q;
                double uq;
                // off the grid a corner may equal the interpolated value (to rounding), but
                // the grid points the discrete steps reach strictly decrease: no loop
                const bool grid = on_grid(p);
                if (!discrete(p, q, uq) || !(uq < floor_u) ||
                    !(uq < up || (!grid && uq <= up + 1e-12 * std::fabs(up)))) {
                    const int64_t s = near_seed(p, kDiscRadius);  // a local minimum
                    if (s >= 0) {
                        std::array<double, D> e;
                        for (int k = 0; k < D; ++k) e[k] = in_.seeds[s * D + k];
                        segment(r, p, e);
                        r.seed = s;
                        return r;
                    }
                    // else, at the grid's edge, a lower point within reach; else a neighbour
                    // past the corner of a wall voxel (the closed test refuses those)
                    const double lim = std::min(up, floor_u);
                    if (!grid || !(beyond_edge(p, lim, q, uq, true) || (discrete(p, q, uq, false) && uq < lim) ||
                                   beyond_edge(p, lim, q, uq, false)))
                        return r;
                }
                floor_u = uq;
                segment(r, p, q);
                p = q;
                up = uq;
                ++r.discrete_steps;
                continue;
            }
            push(r, p);
        }
        return r;
    }

   private:
    const BacktrackInput& in_;
    std::array<int64_t, D> shape_{}, stride_{};
    bool walls_ = false;  // the domain has walls

    static bool on_grid(const std::array<double, D>& p) {
        for (int k = 0; k < D; ++k)
            if (p[k] != std::round(p[k])) return false;
        return true;
    }
    // Whether the segment a -> b meets a wall voxel (walls.hpp).
    bool crosses_wall(const std::array<double, D>& a, const std::array<double, D>& b, bool closed = true) const {
        if (!walls_) return false;
        return segment_meets_wall<D>(
            a.data(), b.data(), shape_.data(), [&](const int64_t* c) { return in_.state[flat_ptr(c)] == kWall; },
            closed);
    }
    int64_t flat_ptr(const int64_t* c) const {
        int64_t i = 0;
        for (int k = 0; k < D; ++k) i += c[k] * stride_[k];
        return i;
    }
    // u at c + sg e, inf outside the grid, unreached, or behind a wall (tensor offsets).
    double u_side(const std::array<int64_t, D>& c, const std::array<int64_t, D>& e, int sg) const {
        std::array<int64_t, D> y;
        for (int k = 0; k < D; ++k) y[k] = c[k] + sg * e[k];
        const double v = u_at(y);
        if (!walls_ || !in_.tensors || !std::isfinite(v)) return v;
        std::array<double, D> a, b;
        for (int k = 0; k < D; ++k) a[k] = static_cast<double>(c[k]), b[k] = static_cast<double>(y[k]);
        return crosses_wall(a, b) ? std::numeric_limits<double>::infinity() : v;
    }

    int64_t total() const {
        int64_t n = 1;
        for (int k = 0; k < D; ++k) n *= shape_[k];
        return n;
    }
    static void push(BacktrackResult& r, const std::array<double, D>& p) {
        r.points.insert(r.points.end(), p.begin(), p.end());
    }
    // the points of the segment p -> q after p, in pieces of at most kEndRadius cells
    static void segment(BacktrackResult& r, const std::array<double, D>& p, const std::array<double, D>& q) {
        const int pieces = std::max(1, static_cast<int>(std::ceil(std::sqrt(dist2(p, q)) / kEndRadius - 1e-12)));
        for (int j = 1; j < pieces; ++j) {
            std::array<double, D> m;
            for (int k = 0; k < D; ++k) m[k] = p[k] + (q[k] - p[k]) * j / pieces;
            push(r, m);
        }
        if (dist2(p, q) > 0) push(r, q);
    }
    static double dist2(const std::array<double, D>& a, const std::array<double, D>& b) {
        double s = 0;
        for (int k = 0; k < D; ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
        return s;
    }
    bool inside(const std::array<int64_t, D>& c) const {
        for (int k = 0; k < D; ++k)
            if (c[k] < 0 || c[k] >= shape_[k]) return false;
        return true;
    }
    int64_t flat(const std::array<int64_t, D>& c) const {
        int64_t i = 0;
        for (int k = 0; k < D; ++k) i += c[k] * stride_[k];
        return i;
    }
    double u_at(const std::array<int64_t, D>& c) const {
        return inside(c) ? in_.u[flat(c)] : std::numeric_limits<double>::infinity();
    }

    // The nearest seed within kEndRadius cells (Euclidean, index units), or -1. Closer
    // than that the distance is the cone of the metric frozen at the seed (what source
    // factoring assumes), whose geodesics are straight: the path ends with a segment.
    int64_t near_seed(const std::array<double, D>& p, double radius = kEndRadius) const {
        int64_t best = -1;
        double bd = radius * radius;
        for (int64_t s = 0; s < in_.n_seeds; ++s) {
            double d2 = 0;
            for (int k = 0; k < D; ++k) {
                const double t = p[k] - in_.seeds[s * D + k];
                d2 += t * t;
            }
            if (d2 <= bd) {
                bd = d2;
                best = s;
            }
        }
        return best;
    }

    // Cell base and multilinear weights of p; the cell is clamped into the grid.
    void cell(const std::array<double, D>& p, std::array<int64_t, D>& base, std::array<double, D>& frac) const {
        for (int k = 0; k < D; ++k) {
            const double x = std::clamp(p[k], 0.0, static_cast<double>(shape_[k] - 1));
            int64_t b = static_cast<int64_t>(std::floor(x));
            if (b > shape_[k] - 2) b = std::max<int64_t>(shape_[k] - 2, 0);
            base[k] = b;
            frac[k] = shape_[k] > 1 ? x - static_cast<double>(b) : 0.0;
        }
    }

    template <class F>
    void corners(const std::array<double, D>& p, F&& f) const {
        std::array<int64_t, D> base;
        std::array<double, D> frac;
        cell(p, base, frac);
        for (int m = 0; m < (1 << D); ++m) {
            std::array<int64_t, D> c;
            double w = 1;
            for (int k = 0; k < D; ++k) {
                const int bit = (m >> k) & 1;
                c[k] = std::min(base[k] + bit, shape_[k] - 1);
                w *= bit ? frac[k] : 1 - frac[k];
            }
            f(c, w);
        }
    }

    // Interpolated distance at p over the corners of its cell, walls left out; inf if a
    // corner inside the domain was not reached (the path must not cut through a cell the
    // march did not finish) or if only walls have weight.
    double interp_u(const std::array<double, D>& p) const {
        double s = 0, ws = 0;
        bool open = false;
        corners(p, [&](const std::array<int64_t, D>& c, double w) {
            if (!(w > 0)) return;
            const int64_t i = flat(c);
            if (in_.state[i] == kWall) return;
            const double v = in_.u[i];
            if (!std::isfinite(v)) open = true;
            s += w * v;
            ws += w;
        });
        return ws > 1e-12 && !open ? s / ws : std::numeric_limits<double>::infinity();
    }

    // Derivative of u along e at c (index units): the centred difference where u is
    // monotone through c along e (second order on smooth maps), else the upwind one-sided
    // difference (at ridges, local minima and next to unreached points), else 0.
    double derivative(const std::array<int64_t, D>& c, double uc, const std::array<int64_t, D>& e) const {
        const double ua = u_side(c, e, -1), ub = u_side(c, e, 1);  // inf where unreached
        if (std::isfinite(ua) && std::isfinite(ub) && (ua - uc) * (uc - ub) >= 0) return 0.5 * (ub - ua);
        const double dm = uc - ua, dp = uc - ub;  // -inf where unreached
        if (dm >= dp && dm > 0) return dm;
        if (dp > 0) return -dp;
        return 0;
    }

    // Flow V at grid point c (index coordinates); false where u(c) is not finite.
    bool flow_at(const std::array<int64_t, D>& c, std::array<double, D>& v) const {
        const int64_t i = flat(c);
        const double uc = in_.u[i];
        v.fill(0);
        if (!std::isfinite(uc)) return false;
        if (in_.cost) {
            const double w = in_.cost[i];
            for (int k = 0; k < D; ++k) {
                std::array<int64_t, D> e{};
                e[k] = 1;
                v[k] = derivative(c, uc, e) / (w * w * in_.spacing[k] * in_.spacing[k]);
            }
            return true;
        }
        if constexpr (D >= 2) {
            double dual[D * D];
            index_dual(in_.tensors + i * D * D, dual);
            SellingStencil<D> st;
            if (selling<D>(dual, st) < 0) return false;
            for (int t = 0; t < SellingStencil<D>::M; ++t) {
                if (!(st.rho[t] > 0)) continue;
                std::array<int64_t, D> e;
                for (int k = 0; k < D; ++k) e[k] = st.v[t][k];
                const double g = derivative(c, uc, e);
                for (int k = 0; k < D; ++k) v[k] += st.rho[t] * g * static_cast<double>(e[k]);
            }
            return true;
        }
        return false;
    }

    // D = H^-1 in index coordinates: S^-1 H^-1 S^-1 with S = diag(spacing).
    void index_dual(const double* h, double* out) const {
        if constexpr (D == 2) {
            const double det = h[0] * h[3] - h[1] * h[2];
            out[0] = h[3] / det;
            out[1] = -h[1] / det;
            out[2] = -h[2] / det;
            out[3] = h[0] / det;
        } else if constexpr (D == 3) {
            const double a = h[0], b = h[1], c = h[2], d = h[4], e = h[5], f = h[8];
            const double A = d * f - e * e, B = c * e - b * f, C = b * e - c * d;
            const double det = a * A + b * B + c * C;
            const double inv[9] = {A, B, C, B, a * f - c * c, b * c - a * e, C, b * c - a * e, a * d - b * b};
            for (int k = 0; k < 9; ++k) out[k] = inv[k] / det;
        }
        for (int r = 0; r < D; ++r)
            for (int q = 0; q < D; ++q) out[r * D + q] /= in_.spacing[r] * in_.spacing[q];
    }

    // Unit descent direction -V/|V| at p (index coordinates); false if V vanishes there.
    bool direction(const std::array<double, D>& p, std::array<double, D>& dir) const {
        std::array<double, D> acc{};
        double ws = 0;
        corners(p, [&](const std::array<int64_t, D>& c, double w) {
            if (!(w > 0)) return;
            std::array<double, D> v;
            if (!flow_at(c, v)) return;
            for (int k = 0; k < D; ++k) acc[k] += w * v[k];
            ws += w;
        });
        double n = 0;
        for (int k = 0; k < D; ++k) n += acc[k] * acc[k];
        n = std::sqrt(n);
        if (!(ws > 1e-12) || !(n > 0) || !std::isfinite(n)) return false;
        for (int k = 0; k < D; ++k) dir[k] = -acc[k] / n;
        return true;
    }

    bool rk2(const std::array<double, D>& p, double h, std::array<double, D>& q) const {
        std::array<double, D> d1, mid, d2;
        if (!direction(p, d1)) return false;
        for (int k = 0; k < D; ++k) mid[k] = p[k] + 0.5 * h * d1[k];
        if (!direction(mid, d2)) d2 = d1;
        for (int k = 0; k < D; ++k) q[k] = std::clamp(p[k] + h * d2[k], 0.0, static_cast<double>(shape_[k] - 1));
        return true;
    }

    // At a grid point g whose Selling offsets reach past the grid's edge, the value may
    // come from the ghost cells beyond it (edges="extend"), where the path cannot go: the
    // lowest reached point below lim within twice the offsets' reach plus two cells, not
    // across a wall (closed: nor past the corner of a wall voxel).
    bool beyond_edge(const std::array<double, D>& p, double lim, std::array<double, D>& q, double& uq,
                     bool closed) const {
        if constexpr (D >= 2) {
            if (!in_.tensors) return false;
            std::array<int64_t, D> g;
            for (int k = 0; k < D; ++k) g[k] = static_cast<int64_t>(std::llround(p[k]));
            double dual[D * D];
            index_dual(in_.tensors + flat(g) * D * D, dual);
            SellingStencil<D> st;
            if (selling<D>(dual, st) < 0) return false;
            int64_t reach = 1;
            bool out = false;
            for (int t = 0; t < SellingStencil<D>::M; ++t) {
                if (!(st.rho[t] > 0)) continue;
                for (int sg = -1; sg <= 1; sg += 2) {
                    std::array<int64_t, D> c;
                    for (int k = 0; k < D; ++k) c[k] = g[k] + sg * st.v[t][k], reach = std::max<int64_t>(reach, std::abs(st.v[t][k]));
                    out |= !inside(c);
                }
            }
            if (!out) return false;
            reach = 2 * reach + 2;  // the ghost cells' path may come back a few cells away
            uq = lim;
            bool found = false;
            std::array<int64_t, D> c, best{};
            int64_t side = 2 * reach + 1, count = 1;
            for (int k = 0; k < D; ++k) count *= side;
            for (int64_t m = 0; m < count; ++m) {
                int64_t rem = m;
                for (int k = 0; k < D; ++k) c[k] = g[k] - reach + rem % side, rem /= side;
                if (!inside(c) || !(in_.u[flat(c)] < uq) || in_.state[flat(c)] == kWall) continue;
                std::array<double, D> cd;
                for (int k = 0; k < D; ++k) cd[k] = static_cast<double>(c[k]);
                if (crosses_wall(p, cd, closed)) continue;
                uq = in_.u[flat(c)], best = c, found = true;
            }
            for (int k = 0; k < D; ++k) q[k] = static_cast<double>(best[k]);
            return found;
        }
        return false;
    }

    // Off the grid: the lowest reached corner of p's cell with weight (not above the
    // interpolated u at p). At a grid point: the lowest reached point among its 3^D
    // neighbours and (tensors) the ends of its Selling offsets, not across a wall voxel.
    bool discrete(const std::array<double, D>& p, std::array<double, D>& q, double& uq, bool closed = true) const {
        uq = std::numeric_limits<double>::infinity();
        std::array<int64_t, D> best{};
        bool found = false;
        auto consider = [&](const std::array<int64_t, D>& c, bool check) {
            if (!inside(c)) return;
            const double v = in_.u[flat(c)];
            if (!(v < uq) || in_.state[flat(c)] == kWall) return;
            if (check) {
                std::array<double, D> cd;
                for (int k = 0; k < D; ++k) cd[k] = static_cast<double>(c[k]);
                if (crosses_wall(p, cd, closed)) return;
            }
            uq = v;
            best = c;
            found = true;
        };
        if (!on_grid(p)) {
            corners(p, [&](const std::array<int64_t, D>& c, double w) {
                if (w > 0) consider(c, false);
            });
            for (int k = 0; k < D; ++k) q[k] = static_cast<double>(best[k]);
            return found;
        }
        std::array<int64_t, D> g;
        for (int k = 0; k < D; ++k) g[k] = static_cast<int64_t>(std::llround(p[k]));
        int n3 = 1;
        for (int k = 0; k < D; ++k) n3 *= 3;
        for (int m = 0; m < n3; ++m) {
            std::array<int64_t, D> c;
            int r = m;
            for (int k = 0; k < D; ++k) {
                c[k] = g[k] + (r % 3) - 1;
                r /= 3;
            }
            consider(c, true);
        }
        if constexpr (D >= 2) {
            if (in_.tensors && inside(g)) {
                double dual[D * D];
                index_dual(in_.tensors + flat(g) * D * D, dual);
                SellingStencil<D> st;
                if (selling<D>(dual, st) >= 0)
                    for (int t = 0; t < SellingStencil<D>::M; ++t) {
                        if (!(st.rho[t] > 0)) continue;
                        for (int sg = -1; sg <= 1; sg += 2) {
                            std::array<int64_t, D> c;
                            for (int k = 0; k < D; ++k) c[k] = g[k] + sg * st.v[t][k];
                            consider(c, true);
                        }
                    }
            }
        }
        for (int k = 0; k < D; ++k) q[k] = static_cast<double>(best[k]);
        return found;
    }
};

}  // namespace geodesia
