// Eikonal equation on triangle meshes: fast marching and the iterative (Gauss-Seidel)
// scheme, with obtuse angles split by unfolding.
//
// Each face's metric is given by its edge lengths in that metric (mesh_topology.hpp), so
// the same intrinsic update serves unit, weighted and anisotropic surfaces.
//
// Local update (Peyre's course; Kimmel and Sethian 1998). At corner x of a face with
// neighbours a, b, write e_a = a - x, e_b = b - x and G their Gram matrix. With u linear on
// the face, u(a) - u(x) = <g, e_a> and so on, and |g| = 1 gives the quadratic
//     (u_x 1 - U)^T G^-1 (u_x 1 - U) = 1,     U = (u_a, u_b),
// whose larger root, with t = u_x - u_a and delta = u_b - u_a, is
//     t = (delta (G_aa - G_ab) + sqrt(det G (|ab|^2 - delta^2))) / |ab|^2.
// It is admissible when the characteristic comes from inside the face:
// G^-1 (u_x 1 - U) >= 0 componentwise. Otherwise the update is the best edge update
// min(u_a + |e_a|, u_b + |e_b|).
//
// Causality. The admissible update is >= max(u_a, u_b) only when the angle at x is not
// obtuse. An obtuse corner is split (at set-up, once per metric): faces beyond the
// opposite edge are unfolded into the plane of the corner, walking along the corner's
// bisector, until a vertex d lands in the sub-cone where both angles (a, x, d) and
// (d, x, b) are at most 90 degrees; the corner then updates from the two virtual acute
// triangles (x; a, d) and (x; d, b). Vertex d is usually not a neighbour of x, so a
// reverse list tells the march which corners to update when d is accepted. Where no such
// vertex exists within kMaxUnfold faces (a boundary, a wall), the corner uses edge updates
// only, which stay causal.
//
// Virtual sources ("factoring"). For a point source, u is locally the distance to a
// point s of the unfolded plane, not a linear function. The factored update places s at
// the intersection of the circles of radii u_a - v0 and u_b - v0 around a and b (on the
// far side of ab, v0 the seed value), and returns v0 + |x - s| when the segment from s to
// x crosses the edge ab (Novotni and Klein 2002); otherwise the linear update above. It is
// exact on flat unfolded strips, and takes only values that share a label. On a curved
// surface the front is not a circle around the seed: each vertex carries the geodesic
// curvature k of the front, propagated by the Riccati equation k' = -k^2 - K (K: the
// Gaussian curvature, the angle defect per area), and the circle used has radius 1/k
// (around a point on the far side for k > 0, on x's side for a converging front, k < 0).
// Every update is bounded by the edge updates min(u_a + |e_a|, u_b + |e_b|).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "heap.hpp"
#include "mesh_topology.hpp"
#include "progress.hpp"
#include "state.hpp"
#include "upwind.hpp"

namespace geodesia {

struct MeshOptions {
    double max_distance = kInf;
    bool factoring = false;
    bool iterative = false;
    bool bounded = false;  // u holds a previous map: keep trial values (upper bounds) at a stop
    double tol = 1e-12;
    int64_t max_sweeps = 1000;
    const double* sweep_keys = nullptr;  // (nv, 8) sort keys of the sweep orders (iterative)
    Progress* progress = nullptr;
};

// One march. u (nv) holds on entry an upper bound (inf, or a previous distance map that
// this march only lowers: farthest-point sampling), labels likewise (or null).
class MeshSolver {
public:
    MeshSolver(const MeshGeometry& geo, double* u, int32_t* labels, uint8_t* state, const MeshOptions& opt)
        : g_(geo), t_(geo.topo), u_(u), state_(state), opt_(opt) {
        if (labels) {
            lab_ = labels;
        } else if (opt_.factoring) {
            own_lab_.assign(static_cast<size_t>(t_.nv), -1);
            lab_ = own_lab_.data();
        }
        if (opt_.factoring) kap_.assign(static_cast<size_t>(t_.nv), kInf);
        for (int32_t v = 0; v < t_.nv; ++v) {
            bool open = false;
            for (int32_t i = t_.vstart[v]; i < t_.vstart[v + 1] && !open; ++i) open = !g_.wall(t_.vcorner[i] / 3);
            state_[v] = open ? kFar : kWall;
        }
    }

    // seeds: vertex indices, values and labels; targets: vertex indices.
    MarchInfo run(const int32_t* seeds, const double* values, const int32_t* seed_labels, int64_t n_seeds,
                 const int32_t* targets, int64_t n_targets, double v0) {
        v0_ = v0;
        if (opt_.factoring)  // a previous map (bounded march): circles around its seeds
            for (int32_t v = 0; v < t_.nv; ++v)
                if (u_[v] < kInf && u_[v] > v0_) kap_[v] = 1.0 / (u_[v] - v0_);
        std::vector<int32_t> frozen;
        for (int64_t s = 0; s < n_seeds; ++s) {
            const int32_t v = seeds[s];
            if (state_[v] == kWall)
                throw std::invalid_argument("seeds[" + std::to_string(s) + "] = " + std::to_string(v) +
                                            " is in no open face (unreferenced, or on faces of infinite cost only)");
            if (values[s] <= u_[v]) {
                u_[v] = values[s];
                if (lab_) lab_[v] = seed_labels[s];
                if (opt_.factoring) kap_[v] = kInf;
            }
            frozen.push_back(v);
        }
        fixed_.assign(static_cast<size_t>(t_.nv), 0);
        for (int32_t v : frozen) fixed_[v] = 1;
        MarchInfo info = opt_.iterative ? sweep_all() : fast_march(frozen, targets, n_targets);
        return info;
    }

private:
    const MeshGeometry& g_;
    const MeshTopology& t_;
    double* u_;
    int32_t* lab_ = nullptr;
    std::vector<int32_t> own_lab_;
    uint8_t* state_;
    MeshOptions opt_;
    std::vector<uint8_t> fixed_;
    double v0_ = 0;

    std::vector<double> kap_;  // factoring: geodesic curvature of the front at each vertex

    struct Val {
        double u = kInf;
        int32_t lab = -1;
        double kap = 0;
    };

    // Geodesic curvature of a front after travelling d through Gaussian curvature K:
    // the Riccati equation k' = -k^2 - K solved exactly (k = inf at a point source).
    static double riccati(double k0, double K, double d) {
        constexpr double kFocal = -1e300;  // past a focal point: a cusp
        if (!(d > 0)) return k0;
        if (K > 0) {
            const double q = std::sqrt(K);
            const double th = std::atan2(q, k0) + q * d;  // k = q cot(th)
            return th < 3.141592653589793 - 1e-9 ? q / std::tan(th) : kFocal;
        }
        if (K < 0) {
            const double q = std::sqrt(-K), t = std::tanh(q * d);
            if (!(k0 < kInf)) return q / t;
            const double den = q + k0 * t;
            return den > 0 ? q * (k0 + q * t) / den : kFocal;
        }
        if (!(k0 < kInf)) return 1.0 / d;
        const double den = 1 + k0 * d;
        return den > 0 ? k0 / den : kFocal;
    }

    // The edge update of the triangle (x; a, b) from a (use_a) or b.
    GEODESIA_INLINE Val edge(bool use_a, double ua, double ub, int32_t la, int32_t lb, double ka, double kb, double gaa,
                             double gbb, double K) const {
        Val r;
        const double len = std::sqrt(use_a ? gaa : gbb);
        r.u = (use_a ? ua : ub) + len;
        r.lab = use_a ? la : lb;
        if (opt_.factoring) r.kap = riccati(use_a ? ka : kb, K, len);
        return r;
    }

    // The front's curvature between a and b (harmonic mean of diverging fronts).
    static double mean_curvature(double ka, double kb) {
        const double kbar = (ka > 0 && kb > 0) ? 2.0 / (1.0 / ka + 1.0 / kb) : 0.5 * (ka + kb);
        return std::isnan(kbar) ? 0.0 : kbar;
    }

    // Whether the source s of a circular front lies where it gives x its value: diverging,
    // s in the cone at x spanned by a and b; converging, x in the cone at s spanned by
    // a - s and b - s (x at the origin, a = (ax, 0), b = (bx, by)).
    static bool source_in_cone(bool diverging, double ax, double bx, double by, double sx, double sy) {
        if (diverging) return ax * sy >= 0 && sx * by - sy * bx >= 0;
        const double pax = ax - sx, pay = -sy, pbx = bx - sx, pby = by - sy;
        const double c0 = pax * pby - pay * pbx;
        const double c1 = pax * (-sy) - pay * (-sx), c2 = (-sx) * pby - (-sy) * pbx;
        return c0 != 0 && (c1 >= 0) == (c0 > 0) && (c2 >= 0) == (c0 > 0) && c1 != 0 && c2 != 0;
    }

    // The factored update (a and b share label la): the front is a circle of radius
    // 1 / |kbar| around s, u = c + |p - s| (diverging) or c - |p - s| (converging, s on
    // x's side). False where the front is flat or s does not give x its value.
    GEODESIA_INLINE bool circle(double ua, double ub, int32_t la, double kbar, double gaa, double gab, double lab2,
                                double det, double K, Val& r) const {
        // x at the origin, a = (ax, 0), b = (bx, by) with by > 0
        const double ax = std::sqrt(gaa), bx = gab / ax, by = std::sqrt(det) / ax;
        const double ex = bx - ax, ey = by, l = std::sqrt(lab2);
        const bool diverging = kbar * l > 1e-7;
        if (!diverging && !(kbar * l < -1e-7)) return false;
        const double um = 0.5 * (ua + ub);
        const double R = std::fabs(1.0 / kbar), sg = diverging ? 1.0 : -1.0;
        const double ra = R + sg * (ua - um), rb = R + sg * (ub - um);
        const double tt = ((ra - rb) * (ra + rb) + lab2) / (2 * l);
        const double h2 = (ra - tt) * (ra + tt);
        if (!(ra > 0 && rb > 0 && h2 >= 0)) return false;
        const double h = std::sqrt(h2);
        double nx = -ey / l, ny = ex / l;
        if ((nx * ax < 0) == diverging) nx = -nx, ny = -ny;  // far side, or x's side
        const double sx = ax + tt * ex / l + h * nx, sy = tt * ey / l + h * ny;
        if (!source_in_cone(diverging, ax, bx, by, sx, sy)) return false;
        const double dist = std::sqrt(sx * sx + sy * sy);
        r.u = diverging ? um - R + dist : um + R - dist;
        r.lab = la;
        r.kap = riccati(kbar, K, r.u - um);
        return true;
    }

    // The update of u linear on the face; false when its characteristic does not come
    // from inside the face.
    GEODESIA_INLINE bool planar(double ua, double ub, int32_t la, int32_t lb, double kbar, double gaa, double gbb,
                                double gab, double lab2, double det, double K, Val& r) const {
        const double delta = ub - ua;
        if (!(delta * delta < lab2 && det > 0)) return false;
        const double t = (delta * (gaa - gab) + std::sqrt(det * (lab2 - delta * delta))) / lab2;
        if (!(gbb * t - gab * (t - delta) >= 0 && gaa * (t - delta) - gab * t >= 0)) return false;
        r.u = ua + t;
        r.lab = ua <= ub ? la : lb;
        if (opt_.factoring) r.kap = riccati(kbar, K, r.u - 0.5 * (ua + ub));
        return true;
    }

    // Best value at x from the triangle (x; a, b) with Gram matrix (gaa, gbb, gab), from
    // the known values ua, ub (inf: unknown), their labels and front curvatures; K is the
    // Gaussian curvature around the triangle. The edge updates bound every update (the
    // minimum over the segment ab includes its ends).
    inline Val tri(double ua, double ub, int32_t la, int32_t lb, double ka, double kb, double gaa, double gbb,
                   double gab, double K) const {
        const bool known_a = ua < kInf, known_b = ub < kInf;
        if (!known_a && !known_b) return Val{};
        if (!known_a || !known_b) return edge(known_a, ua, ub, la, lb, ka, kb, gaa, gbb, K);
        const double lab2 = gaa + gbb - 2 * gab, det = gaa * gbb - gab * gab;
        const double va = ua + std::sqrt(gaa), vb = ub + std::sqrt(gbb), vmin = va <= vb ? va : vb;
        const double kbar = opt_.factoring ? mean_curvature(ka, kb) : 0.0;
        Val r;
        if (opt_.factoring && la == lb && det > 0 && circle(ua, ub, la, kbar, gaa, gab, lab2, det, K, r) && r.u <= vmin)
            return r;
        if (planar(ua, ub, la, lb, kbar, gaa, gbb, gab, lab2, det, K, r) && r.u <= vmin) return r;
        return edge(va <= vb, ua, ub, la, lb, ka, kb, gaa, gbb, K);
    }

    double known(int32_t v, double lim) const { return u_[v] <= lim ? u_[v] : kInf; }
    int32_t lab(int32_t v) const { return lab_ ? lab_[v] : 0; }
    double kap(int32_t v) const { return opt_.factoring ? kap_[v] : 0.0; }

    // Update at corner c from the neighbours whose value is <= lim.
    inline Val corner(int32_t c, double lim) const {
        const int32_t f = c / 3, k = c % 3;
        if (g_.wall(f)) return Val{};
        const int32_t x = t_.F[c], a = t_.F[3 * f + (k + 1) % 3], b = t_.F[3 * f + (k + 2) % 3];
        const double ua = known(a, lim), ub = known(b, lim);
        const int32_t sp = g_.split[c];
        if (!(ua < kInf) && !(ub < kInf) && sp < 0) return Val{};
        double gaa, gbb, gab;
        g_.gram(c, gaa, gbb, gab);
        if (sp == -1 || (sp == -2 && !g_.unfold))  // acute, or the naive scheme
            return tri(ua, ub, lab(a), lab(b), kap(a), kap(b), gaa, gbb, gab, (g_.K[x] + g_.K[a] + g_.K[b]) / 3);
        if (sp == -2) {  // obtuse, no split vertex: edges only (causal)
            const Val ra = tri(ua, kInf, lab(a), 0, kap(a), 0, gaa, gbb, gab, g_.K[x]);
            const Val rb = tri(kInf, ub, 0, lab(b), 0, kap(b), gaa, gbb, gab, g_.K[x]);
            return ra.u <= rb.u ? ra : rb;
        }
        const MeshGeometry::Split& s = g_.splits[sp];
        const double ud = known(s.d, lim);
        const double K = (g_.K[x] + g_.K[a] + g_.K[b] + g_.K[s.d]) / 4;
        const Val r1 = tri(ua, ud, lab(a), lab(s.d), kap(a), kap(s.d), gaa, s.gdd, s.gad, K);
        const Val r2 = tri(ud, ub, lab(s.d), lab(b), kap(s.d), kap(b), s.gdd, gbb, s.gbd, K);
        return r1.u <= r2.u ? r1 : r2;
    }

    Val vertex_update(int32_t x, double lim) const {
        Val best;
        for (int32_t i = t_.vstart[x]; i < t_.vstart[x + 1]; ++i) {
            const Val r = corner(t_.vcorner[i], lim);
            if (r.u < best.u) best = r;
        }
        return best;
    }

    void store(int32_t x, const Val& r) {
        u_[x] = r.u;
        if (lab_) lab_[x] = r.lab;
        if (opt_.factoring) kap_[x] = r.kap;
    }

    template <class Heap>
    void relax(Heap& heap, int32_t c, double lim) {
        const int32_t x = t_.F[c];
        if (state_[x] == kAccepted || state_[x] == kWall || fixed_[x]) return;
        const Val r = corner(c, lim);
        if (r.u < u_[x]) {
            store(x, r);
            state_[x] = kTrial;
            heap.push(r.u, x, x);
        }
    }

    MarchInfo fast_march(const std::vector<int32_t>& seeds, const int32_t* targets, int64_t n_targets) {
        MarchInfo info;
        RadixHeap<int32_t> heap;
        for (int32_t v : seeds) {
            if (state_[v] == kTrial) continue;
            state_[v] = kTrial;
            heap.push(u_[v], v, v);
        }
        std::vector<uint8_t> is_target;
        int64_t left = 0;
        if (n_targets) {
            is_target.assign(static_cast<size_t>(t_.nv), 0);
            for (int64_t i = 0; i < n_targets; ++i)
                if (!is_target[targets[i]] && state_[targets[i]] != kWall) is_target[targets[i]] = 1, ++left;
        }
        if (opt_.progress) opt_.progress->total.store(t_.nv);
        int64_t count = 0;
        while (!heap.empty()) {
            const auto e = heap.pop();
            const int32_t v = e.i;
            if (state_[v] == kAccepted || e.key != u_[v]) continue;
            if (e.key > opt_.max_distance) {
                info.stop = kMaxDistance;
                break;
            }
            state_[v] = kAccepted;
            ++count;
            const double lim = e.key;
            if ((count & 4095) == 0 && opt_.progress) opt_.progress->report(count);
            for (int32_t i = t_.vstart[v]; i < t_.vstart[v + 1]; ++i) {
                const int32_t c = t_.vcorner[i], f = c / 3, k = c % 3;
                relax(heap, 3 * f + (k + 1) % 3, lim);
                relax(heap, 3 * f + (k + 2) % 3, lim);
            }
            for (int32_t i = g_.rstart[v]; i < g_.rstart[v + 1]; ++i) relax(heap, g_.rcorner[i], lim);
            if (left && is_target[v] && --left == 0) {
                info.stop = kTargets;
                break;
            }
        }
        info.accepted = count;
        info.queue_peak = static_cast<int64_t>(heap.peak());
        // trial values past a stopping rule are not final: they read inf
        if (!opt_.bounded)
            for (int32_t v = 0; v < t_.nv; ++v)
                if (state_[v] == kTrial) {
                    u_[v] = kInf;
                    if (lab_) lab_[v] = -1;
                }
        if (opt_.progress) opt_.progress->done.store(count);
        return info;
    }

    // Gauss-Seidel sweeps in 8 vertex orders (by the keys sweep_keys[:, dir]), the
    // unstructured fast sweeping of Qian, Zhang and Zhao (2007).
    MarchInfo sweep_all() {
        std::vector<std::vector<int32_t>> orders(8);
        for (int dir = 0; dir < 8; ++dir) {
            if (opt_.progress && opt_.progress->stop_requested()) throw Cancelled();
            auto& o = orders[dir];
            o.resize(static_cast<size_t>(t_.nv));
            std::iota(o.begin(), o.end(), 0);
            if (opt_.sweep_keys) {
                const double* key = opt_.sweep_keys;
                std::sort(o.begin(), o.end(), [&](int32_t p, int32_t q) { return key[8 * p + dir] < key[8 * q + dir]; });
            } else if (dir & 1) {
                std::reverse(o.begin(), o.end());
            }
        }
        auto sweep = [&](int dir) {
            double change = 0;
            int32_t done = 0;
            for (int32_t x : orders[dir]) {
                // a sweep of a big mesh takes ~0.5 s: look for a stop request within it too
                if ((++done & 0x3fff) == 0 && opt_.progress && opt_.progress->stop_requested()) throw Cancelled();
                if (fixed_[x] || state_[x] == kWall) continue;
                Val best;
                int32_t unused = 0;
                const double old = u_[x];
                gauss_seidel_update(
                    u_[x], [&](double lim, int32_t*) { return (best = vertex_update(x, lim)).u; }, &unused, &change);
                if (u_[x] != old) store(x, best);
            }
            return change;
        };
        auto after = [&](int64_t sweeps) {
            if (opt_.progress) opt_.progress->report(sweeps);
        };
        SweepResult r = gauss_seidel<3>(opt_.tol, opt_.max_sweeps, sweep, after);
        MarchInfo info;
        info.sweeps = r.sweeps;
        info.residual = r.residual;
        info.stop = r.converged ? kComplete : kMaxSweeps;
        for (int32_t v = 0; v < t_.nv; ++v) {
            if (state_[v] == kWall) continue;
            if (u_[v] > opt_.max_distance) {
                u_[v] = kInf;
                if (lab_) lab_[v] = -1;
            }
            if (u_[v] < kInf) {
                state_[v] = kAccepted;
                ++info.accepted;
            }
        }
        return info;
    }
};

}  // namespace geodesia
