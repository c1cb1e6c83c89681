// Triangle meshes in the core: connectivity (MeshTopology, with the manifold checks) and
// the metric part of a march (MeshGeometry: edge lengths per corner, Gaussian curvature,
// and the unfolding splits of obtuse corners, found once per metric).
//
// Metric. Every face carries its own metric through its three edge lengths, measured in
// that metric: L[3f + k] is the length of the edge opposite corner k. A face with a
// constant inner product (an isotropic weight W, or a tensor M restricted to the face's
// plane) is isometric to the Euclidean triangle with those side lengths, so one intrinsic
// scheme serves unit, weighted and anisotropic surfaces. A face with an infinite length
// is a wall. Unfolding lays each next face out from its own lengths, scaled so that the
// shared edge keeps its length (exact for one metric; an approximation where it jumps).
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

#include "upwind.hpp"  // kInf

namespace geodesia {

// Connectivity of a triangle mesh: the corners around each vertex and, for each corner,
// the corner across the opposite edge (-1 on a boundary or non-manifold edge).
struct MeshTopology {
    int32_t nv = 0, nf = 0;
    std::vector<int32_t> F;        // 3 nf vertex indices
    std::vector<int32_t> vstart;   // nv + 1: CSR offsets into vcorner
    std::vector<int32_t> vcorner;  // corners 3 f + k around each vertex
    std::vector<int32_t> opp;      // 3 nf: corner across the edge opposite each corner

    MeshTopology(const int32_t* faces, int64_t n_faces, int64_t n_vertices) {
        if (n_vertices < 1 || n_vertices >= (int64_t(1) << 31) || n_faces < 1 || 3 * n_faces >= (int64_t(1) << 31))
            throw std::invalid_argument("mesh: 1 <= vertices < 2^31 and 1 <= faces < 2^31 / 3 are required");
        nv = static_cast<int32_t>(n_vertices);
        nf = static_cast<int32_t>(n_faces);
        const int32_t nc = 3 * nf;
        F.assign(faces, faces + nc);
        for (int32_t c = 0; c < nc; ++c)
            if (F[c] < 0 || F[c] >= nv)
                throw std::invalid_argument("faces: index out of range at face " + std::to_string(c / 3));
        vstart.assign(static_cast<size_t>(nv) + 1, 0);
        for (int32_t c = 0; c < nc; ++c) ++vstart[F[c] + 1];
        for (int32_t v = 0; v < nv; ++v) vstart[v + 1] += vstart[v];
        vcorner.resize(static_cast<size_t>(nc));
        std::vector<int32_t> fill(vstart.begin(), vstart.end() - 1);
        for (int32_t c = 0; c < nc; ++c) vcorner[fill[F[c]]++] = c;
        // edges keyed by (min, max) vertex; a key seen exactly twice links two corners
        std::vector<std::pair<uint64_t, int32_t>> edges(static_cast<size_t>(nc));
        for (int32_t c = 0; c < nc; ++c) {
            const int32_t f = c / 3, k = c % 3;
            const uint32_t p = static_cast<uint32_t>(F[3 * f + (k + 1) % 3]), q = static_cast<uint32_t>(F[3 * f + (k + 2) % 3]);
            edges[c] = {(uint64_t(std::min(p, q)) << 32) | std::max(p, q), c};
        }
        std::sort(edges.begin(), edges.end());
        opp.assign(static_cast<size_t>(nc), -1);
        for (size_t i = 0; i < edges.size();) {
            size_t j = i + 1;
            while (j < edges.size() && edges[j].first == edges[i].first) ++j;
            if (j - i == 2) {
                opp[edges[i].second] = edges[i + 1].second;
                opp[edges[i + 1].second] = edges[i].second;
            }
            i = j;
        }
    }
    size_t bytes() const { return 4 * (F.size() + vstart.size() + vcorner.size() + opp.size()); }

    // Checks of a manifold mesh (the constructor only links what it can).
    struct Report {
        int64_t bad_edges = 0, first_bad_edge_face = -1;  // edges in more than two faces
        int32_t bad_edge[2] = {-1, -1};
        int64_t duplicates = 0;                           // faces repeating an earlier one
        int64_t bad_vertices = 0, first_bad_vertex = -1, fans = 0;  // vertices in several fans
        std::vector<uint8_t> duplicate;                   // nf: 1 for the later copies
    };
    Report check() const {
        Report r;
        duplicate_faces(r);
        overfull_edges(r);
        if (r.bad_edges) return r;  // fans are only defined on manifold edges
        fans(r);
        return r;
    }

private:
    // Duplicate faces: sort the sorted triples.
    void duplicate_faces(Report& r) const {
        std::vector<std::array<int32_t, 4>> keys(static_cast<size_t>(nf));
        for (int32_t f = 0; f < nf; ++f) {
            std::array<int32_t, 3> t = {F[3 * f], F[3 * f + 1], F[3 * f + 2]};
            std::sort(t.begin(), t.end());
            keys[f] = {t[0], t[1], t[2], f};
        }
        std::sort(keys.begin(), keys.end());
        r.duplicate.assign(static_cast<size_t>(nf), 0);
        for (size_t i = 1; i < keys.size(); ++i)
            if (keys[i][0] == keys[i - 1][0] && keys[i][1] == keys[i - 1][1] && keys[i][2] == keys[i - 1][2]) {
                r.duplicate[keys[i][3]] = 1;
                ++r.duplicates;
            }
    }

    // Edges in more than two faces.
    void overfull_edges(Report& r) const {
        const int32_t nc = 3 * nf;
        std::vector<std::pair<uint64_t, int32_t>> edges(static_cast<size_t>(nc));
        for (int32_t c = 0; c < nc; ++c) {
            const int32_t f = c / 3, k = c % 3;
            const uint32_t p = static_cast<uint32_t>(F[3 * f + (k + 1) % 3]), q = static_cast<uint32_t>(F[3 * f + (k + 2) % 3]);
            edges[c] = {(uint64_t(std::min(p, q)) << 32) | std::max(p, q), f};
        }
        std::sort(edges.begin(), edges.end());
        for (size_t i = 0; i < edges.size();) {
            size_t j = i + 1;
            while (j < edges.size() && edges[j].first == edges[i].first) ++j;
            if (j - i > 2) {
                if (r.bad_edges++ == 0 || edges[i].second < r.first_bad_edge_face) {
                    r.first_bad_edge_face = edges[i].second;
                    r.bad_edge[0] = static_cast<int32_t>(edges[i].first >> 32);
                    r.bad_edge[1] = static_cast<int32_t>(edges[i].first & 0xffffffffu);
                }
            }
            i = j;
        }
    }

    // Vertices in several fans: corners at a vertex linked across the edges at that vertex
    // (union-find).
    void fans(Report& r) const {
        const int32_t nc = 3 * nf;
        std::vector<int32_t> parent(static_cast<size_t>(nc));
        std::iota(parent.begin(), parent.end(), 0);
        auto find = [&](int32_t x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        for (int32_t c = 0; c < nc; ++c) {
            const int32_t f = c / 3, k = c % 3, v = F[c];
            for (int e = 1; e <= 2; ++e) {
                const int32_t o = opp[3 * f + (k + e) % 3];
                if (o < 0) continue;
                const int32_t g = o / 3;
                for (int kk = 0; kk < 3; ++kk)
                    if (F[3 * g + kk] == v) {
                        const int32_t a = find(c), b = find(3 * g + kk);
                        if (a != b) parent[a] = b;
                    }
            }
        }
        for (int32_t v = 0; v < nv; ++v) {
            int64_t roots = 0;
            for (int32_t i = vstart[v]; i < vstart[v + 1]; ++i)
                if (find(vcorner[i]) == vcorner[i]) ++roots;
            if (roots > 1 && r.bad_vertices++ == 0) {
                r.first_bad_vertex = v;
                r.fans = roots;
            }
        }
    }
};

// The metric part: edge lengths per corner, and the split of obtuse corners.
struct MeshGeometry {
    static constexpr int kMaxUnfold = 24;
    struct Split {
        int32_t d;             // virtual vertex
        double gdd, gad, gbd;  // |xd|^2, <xa, xd>, <xb, xd> in the corner's plane
    };
    const MeshTopology& topo;
    std::vector<double> L;         // 3 nf lengths (edge opposite each corner), inf: wall face
    std::vector<int32_t> split;    // per corner: index into splits, -1 not obtuse, -2 obtuse and unsplit
    std::vector<Split> splits;
    std::vector<int32_t> rstart;   // nv + 1: CSR of the corners split by each vertex
    std::vector<int32_t> rcorner;
    std::vector<double> K;         // nv: Gaussian curvature (angle defect / (area / 3)), 0 on boundaries
    bool unfold = true;
    int64_t n_obtuse = 0, n_unsplit = 0;

    MeshGeometry(const MeshTopology& t, const double* lengths, bool unfolding) : topo(t), unfold(unfolding) {
        const int32_t nc = 3 * t.nf;
        L.assign(lengths, lengths + nc);
        for (int32_t f = 0; f < t.nf; ++f) {
            const double l0 = L[3 * f], l1 = L[3 * f + 1], l2 = L[3 * f + 2];
            if (std::isnan(l0) || std::isnan(l1) || std::isnan(l2) || l0 < 0 || l1 < 0 || l2 < 0)
                throw std::invalid_argument("lengths: NaN or negative edge length at face " + std::to_string(f));
            if (wall(f)) continue;
            if (!(l0 < l1 + l2 && l1 < l0 + l2 && l2 < l0 + l1))
                throw std::invalid_argument("lengths: face " + std::to_string(f) +
                                            " is degenerate (its edge lengths violate the strict triangle inequality)");
        }
        curvature();
        split.assign(static_cast<size_t>(nc), -1);
        for (int32_t c = 0; c < nc; ++c) {
            if (wall(c / 3)) continue;
            double gaa, gbb, gab;
            gram(c, gaa, gbb, gab);
            if (gab >= -1e-10 * (gaa + gbb)) continue;  // right angles up to round-off are not split
            ++n_obtuse;
            split[c] = -2;
            if (!unfold) continue;
            Split s;
            if (find_split(c, gaa, gbb, gab, s)) {
                split[c] = static_cast<int32_t>(splits.size());
                splits.push_back(s);
            } else {
                ++n_unsplit;
            }
        }
        rstart.assign(static_cast<size_t>(t.nv) + 1, 0);
        for (int32_t c = 0; c < nc; ++c)
            if (split[c] >= 0) ++rstart[splits[split[c]].d + 1];
        for (int32_t v = 0; v < t.nv; ++v) rstart[v + 1] += rstart[v];
        rcorner.resize(static_cast<size_t>(rstart[t.nv]));
        std::vector<int32_t> fill(rstart.begin(), rstart.end() - 1);
        for (int32_t c = 0; c < nc; ++c)
            if (split[c] >= 0) rcorner[fill[splits[split[c]].d]++] = c;
    }

    bool wall(int32_t f) const { return !(L[3 * f] < kInf && L[3 * f + 1] < kInf && L[3 * f + 2] < kInf); }

    // Gram matrix of e_a = a - x, e_b = b - x at corner c (a, b: the next corners).
    void gram(int32_t c, double& gaa, double& gbb, double& gab) const {
        const int32_t f = c / 3, k = c % 3;
        const double la = L[3 * f + (k + 2) % 3], lb = L[3 * f + (k + 1) % 3], lab = L[c];
        gaa = la * la;
        gbb = lb * lb;
        gab = 0.5 * (gaa + gbb - lab * lab);
    }
    size_t bytes() const {
        return 8 * (L.size() + K.size()) + 4 * (split.size() + rstart.size() + rcorner.size()) + sizeof(Split) * splits.size();
    }

private:
    void curvature() {
        const MeshTopology& t = topo;
        std::vector<double> angle(static_cast<size_t>(t.nv), 0.0), area(static_cast<size_t>(t.nv), 0.0);
        std::vector<uint8_t> border(static_cast<size_t>(t.nv), 0);
        for (int32_t c = 0; c < 3 * t.nf; ++c) {
            const int32_t f = c / 3, k = c % 3, x = t.F[c];
            if (t.opp[3 * f + (k + 1) % 3] < 0 || t.opp[3 * f + (k + 2) % 3] < 0 || wall(f)) border[x] = 1;
            if (wall(f)) continue;
            double gaa, gbb, gab;
            gram(c, gaa, gbb, gab);
            const double det = std::max(0.0, gaa * gbb - gab * gab);
            angle[x] += std::atan2(std::sqrt(det), gab);
            area[x] += std::sqrt(det) / 6;  // a third of the face's area
        }
        K.assign(static_cast<size_t>(t.nv), 0.0);
        for (int32_t v = 0; v < t.nv; ++v)
            if (!border[v] && area[v] > 0) K[v] = (2 * 3.141592653589793 - angle[v]) / area[v];
    }

    static double cross(const double* p, const double* q) { return p[0] * q[1] - p[1] * q[0]; }
    static double dot(const double* p, const double* q) { return p[0] * q[0] + p[1] * q[1]; }

    // Walk along the bisector of the obtuse corner c through unfolded faces.
    bool find_split(int32_t c, double gaa, double gbb, double gab, Split& out) const {
        const int32_t x = topo.F[c];
        const double la = std::sqrt(gaa);
        const double A[2] = {la, 0.0};
        const double B[2] = {gab / la, std::sqrt(std::max(0.0, gbb - gab * gab / gaa))};
        const double lb = std::sqrt(gbb);
        const double r[2] = {A[0] / la + B[0] / lb, A[1] / la + B[1] / lb};  // bisector
        const double side_a = cross(r, A);
        int32_t f = c / 3, k = c % 3;
        int32_t p = topo.F[3 * f + (k + 1) % 3], q = topo.F[3 * f + (k + 2) % 3];  // P on A's side
        double P[2] = {A[0], A[1]}, Q[2] = {B[0], B[1]};
        double lpq = L[c];  // length of edge pq in the current face's metric
        int32_t across = topo.opp[c];
        for (int depth = 0; depth < kMaxUnfold; ++depth) {
            if (across < 0) return false;
            const int32_t g = across / 3, j = across % 3;
            if (wall(g)) return false;
            const int32_t d = topo.F[across];
            if (d == x) return false;
            // lengths in face g, scaled so that the shared edge keeps its length
            const int32_t g1 = topo.F[3 * g + (j + 1) % 3];
            const double s = lpq / L[across];
            double dp = L[3 * g + (j + 2) % 3] * s, dq = L[3 * g + (j + 1) % 3] * s;  // |d g1|, |d g2|
            if (g1 != p) std::swap(dp, dq);
            const double e[2] = {Q[0] - P[0], Q[1] - P[1]};
            const double l = std::sqrt(dot(e, e));
            const double t = (dp * dp - dq * dq + l * l) / (2 * l);
            const double h = std::sqrt(std::max(0.0, dp * dp - t * t));
            double n[2] = {-e[1] / l, e[0] / l};
            if (dot(n, P) < 0) n[0] = -n[0], n[1] = -n[1];  // away from x (at the origin)
            const double D[2] = {P[0] + t * e[0] / l + h * n[0], P[1] + t * e[1] / l + h * n[1]};
            if (dot(D, A) >= 0 && dot(D, B) >= 0) {
                out.d = d;
                out.gdd = dot(D, D);
                out.gad = dot(D, A);
                out.gbd = dot(D, B);
                return out.gdd > 0;
            }
            // the bisector leaves face g through edge (d, q) or (p, d)
            const bool on_a_side = (cross(r, D) > 0) == (side_a > 0);
            int32_t keep;  // the vertex of g that is not on the next edge
            if (on_a_side) {
                keep = p;
                lpq = dq;
                p = d;
                P[0] = D[0], P[1] = D[1];
            } else {
                keep = q;
                lpq = dp;
                q = d;
                Q[0] = D[0], Q[1] = D[1];
            }
            int32_t kk = 0;
            while (topo.F[3 * g + kk] != keep) ++kk;
            across = topo.opp[3 * g + kk];  // lpq: the next edge's length in this layout
        }
        return false;
    }
};

}  // namespace geodesia
