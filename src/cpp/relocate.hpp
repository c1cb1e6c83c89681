// Vertex relocation of a planar P1 mesh on the pixel grid (geodesia.meshing.relocate): for
// each vertex i and each candidate move, the squared error of the P1 function on i's star
// with i moved and its value refitted (the other values held). With the connectivity fixed
// a move changes only the star's triangles, and the error there is a quadratic in v_i:
//     E(v) = sum_p (lam_i(p) v + r(p))^2,  r(p) = sum_{j != i} lam_j(p) v_j - f(p),
// minimal at v = -S_lr / S_ll with E = S_rr - S_lr^2 / S_ll. Each pixel of the star counts
// once (the first moved triangle that holds it, closed with a tolerance of 1e-9); moves
// that flatten or turn a triangle of the star are refused, border vertices move along their
// side and corners stay. Positions are integers (grid points), so a pixel on a spoke of the
// star is told exactly.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace geodesia::meshing {

struct MoveInput {
    const double* points;  // (n, 2) row, col
    int64_t n;
    const int64_t* faces;  // (m, 3), counter-clockwise
    int64_t m;
    const double* values;  // (n,)
    const double* image;   // (h, w)
    int64_t h, w;
    const int64_t* moves;  // (k, 2), moves[0] = (0, 0)
    int64_t k;
};

// The faces around each vertex (CSR), each rotated so that the vertex comes first.
struct Stars {
    std::vector<int64_t> ptr;   // (n + 1)
    std::vector<int64_t> link;  // (2 * entries): the two other vertices, in the face's order
    explicit Stars(const MoveInput& in) : ptr(size_t(in.n) + 1, 0), link(size_t(6 * in.m)) {
        for (int64_t t = 0; t < 3 * in.m; ++t) ++ptr[size_t(in.faces[t]) + 1];
        for (int64_t i = 0; i < in.n; ++i) ptr[size_t(i) + 1] += ptr[size_t(i)];
        std::vector<int64_t> at(ptr.begin(), ptr.end() - 1);
        for (int64_t t = 0; t < in.m; ++t)
            for (int c = 0; c < 3; ++c) {
                const int64_t v = in.faces[3 * t + c];
                const int64_t e = at[size_t(v)]++;
                link[size_t(2 * e)] = in.faces[3 * t + (c + 1) % 3];
                link[size_t(2 * e + 1)] = in.faces[3 * t + (c + 2) % 3];
            }
    }
};

// Per star entry: whether its second link vertex c is also the first one (b) of another
// entry of the star, i.e. the spoke i-c is shared by two triangles of the star (an interior
// spoke; a border vertex's last spoke is not).
inline void shared_spokes(const Stars& s, int64_t i, std::vector<char>& shared) {
    const int64_t e0 = s.ptr[size_t(i)], e1 = s.ptr[size_t(i) + 1];
    shared.assign(size_t(e1 - e0), 0);
    for (int64_t e = e0; e < e1; ++e)
        for (int64_t f = e0; f < e1; ++f)
            if (f != e && s.link[size_t(2 * f)] == s.link[size_t(2 * e + 1)]) shared[size_t(e - e0)] = 1;
}

// Squared error on i's star with i at the grid point (qr, qc), its value refitted; +inf if a
// triangle of the star is not counter-clockwise there. Each triangle is scanned by rows (the
// columns between its sides, each pixel checked by its barycentric coordinates, closed with
// a tolerance of 1e-9); a pixel on an interior spoke counts in one of its two triangles (its
// coordinate along the spoke's far side is exactly 0: integer positions), and i's own pixel
// counts once, apart.
inline double star_error(const MoveInput& in, const Stars& s, int64_t i, double qr, double qc,
                         const std::vector<char>& shared) {
    const int64_t e0 = s.ptr[size_t(i)], e1 = s.ptr[size_t(i) + 1];
    for (int64_t e = e0; e < e1; ++e) {
        const double* b = in.points + 2 * s.link[size_t(2 * e)];
        const double* c = in.points + 2 * s.link[size_t(2 * e + 1)];
        if (!((b[0] - qr) * (c[1] - qc) - (b[1] - qc) * (c[0] - qr) > 1e-9)) return std::numeric_limits<double>::infinity();
    }
    const double fq = in.image[int64_t(qr) * in.w + int64_t(qc)];
    double srr = fq * fq, slr = -fq, sll = 1.0;  // i's own pixel: lam_i = 1
    for (int64_t e = e0; e < e1; ++e) {
        const int64_t jb = s.link[size_t(2 * e)], jc = s.link[size_t(2 * e + 1)];
        const double* b = in.points + 2 * jb;
        const double* c = in.points + 2 * jc;
        const double vb = in.values[jb], vc = in.values[jc];
        const double br = b[0] - qr, bc = b[1] - qc, cr = c[0] - qr, cc = c[1] - qc;
        const double d = br * cc - bc * cr;
        const bool skip_spoke_c = shared[size_t(e - e0)] != 0;
        const double ys[3] = {qr, b[0], c[0]}, xs[3] = {qc, b[1], c[1]};
        const int64_t ra = std::max<int64_t>(0, int64_t(std::ceil(std::min({ys[0], ys[1], ys[2]}) - 1e-9)));
        const int64_t rb = std::min<int64_t>(in.h - 1, int64_t(std::floor(std::max({ys[0], ys[1], ys[2]}) + 1e-9)));
        for (int64_t y = ra; y <= rb; ++y) {
            double lo = std::numeric_limits<double>::infinity(), hi = -lo;
            for (int k = 0; k < 3; ++k) {  // where the row meets the three sides
                const double y0 = ys[k], y1 = ys[(k + 1) % 3], x0 = xs[k], x1 = xs[(k + 1) % 3];
                if (double(y) < std::min(y0, y1) - 1e-9 || double(y) > std::max(y0, y1) + 1e-9) continue;
                if (y0 == y1) {
                    lo = std::min({lo, x0, x1}), hi = std::max({hi, x0, x1});
                } else {
                    const double x = x0 + (double(y) - y0) * (x1 - x0) / (y1 - y0);
                    lo = std::min(lo, x), hi = std::max(hi, x);
                }
            }
            const int64_t xa = std::max<int64_t>(0, int64_t(std::ceil(lo - 1e-9)));
            const int64_t xb = std::min<int64_t>(in.w - 1, int64_t(std::floor(hi + 1e-9)));
            const double dy = double(y) - qr;
            for (int64_t x = xa; x <= xb; ++x) {
                const double dx = double(x) - qc;
                const double n1 = dy * cc - dx * cr, n2 = br * dx - bc * dy;  // exact: integer inputs
                if ((n1 == 0 && n2 == 0) || (n1 == 0 && skip_spoke_c)) continue;  // i's pixel; the other triangle's
                const double l1 = n1 / d, l2 = n2 / d, l0 = 1.0 - l1 - l2;
                if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
                const double rest = l1 * vb + l2 * vc - in.image[y * in.w + x];
                srr += rest * rest, slr += l0 * rest, sll += l0 * l0;
            }
        }
    }
    return srr - slr * slr / sll;
}

// The best move of vertices [i0, i1) (index into moves, 0: stay) and its gain (0 if none).
inline void best_moves(const MoveInput& in, const Stars& s, int64_t i0, int64_t i1, int64_t* best, double* gain) {
    std::vector<char> shared;
    for (int64_t i = i0; i < i1; ++i) {
        best[i] = 0, gain[i] = 0;
        const double pr = in.points[2 * i], pc = in.points[2 * i + 1];
        const bool row_side = pr == 0 || pr == double(in.h - 1), col_side = pc == 0 || pc == double(in.w - 1);
        if ((row_side && col_side) || s.ptr[size_t(i)] == s.ptr[size_t(i) + 1]) continue;  // a corner, or no face
        shared_spokes(s, i, shared);
        const double stay = star_error(in, s, i, pr, pc, shared);
        double low = stay;
        for (int64_t c = 1; c < in.k; ++c) {
            const double dr = double(in.moves[2 * c]), dc = double(in.moves[2 * c + 1]);
            if ((row_side && dr != 0) || (col_side && dc != 0)) continue;
            const double qr = pr + dr, qc = pc + dc;
            if (qr < 0 || qr > double(in.h - 1) || qc < 0 || qc > double(in.w - 1)) continue;
            const double err = star_error(in, s, i, qr, qc, shared);
            if (err < low) low = err, best[i] = c;
        }
        if (best[i] != 0 && std::isfinite(stay)) gain[i] = stay - low;
        if (!(gain[i] > 0)) best[i] = 0, gain[i] = 0;
    }
}

}  // namespace geodesia::meshing
