// Vertex relocation of a planar P1 mesh on the pixel grid (geodesia.meshing.relocate): for
// each vertex i and each candidate move, the squared error of the P1 function on i's star
// with i moved and its value refitted (the other values held). With the connectivity fixed
// a move changes only the star's triangles, and the error there is a quadratic in v_i:
//     E(v) = sum_p (lam_i(p) v + r(p))^2,  r(p) = sum_{j != i} lam_j(p) v_j - f(p),
// minimal at v = -S_lr / S_ll with E = S_rr - S_lr^2 / S_ll. Each pixel of the star counts
// once (the first moved triangle that holds it, closed with a tolerance of 1e-9); moves
// that flatten or turn a triangle of the star are refused, border vertices move along their
// side and corners stay.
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

// Squared error on i's star with i at (qr, qc), its value refitted; +inf if a triangle of
// the star is not counter-clockwise there.
inline double star_error(const MoveInput& in, const Stars& s, int64_t i, double qr, double qc) {
    const int64_t e0 = s.ptr[size_t(i)], e1 = s.ptr[size_t(i) + 1];
    double r0 = qr, r1 = qr, c0 = qc, c1 = qc;
    for (int64_t e = e0; e < e1; ++e) {
        const double* b = in.points + 2 * s.link[size_t(2 * e)];
        const double* c = in.points + 2 * s.link[size_t(2 * e + 1)];
        const double area = (b[0] - qr) * (c[1] - qc) - (b[1] - qc) * (c[0] - qr);
        if (!(area > 1e-9)) return std::numeric_limits<double>::infinity();
        r0 = std::min({r0, b[0], c[0]}), r1 = std::max({r1, b[0], c[0]});
        c0 = std::min({c0, b[1], c[1]}), c1 = std::max({c1, b[1], c[1]});
    }
    const int64_t ra = std::max<int64_t>(0, int64_t(std::ceil(r0 - 1e-9)));
    const int64_t rb = std::min<int64_t>(in.h - 1, int64_t(std::floor(r1 + 1e-9)));
    const int64_t ca = std::max<int64_t>(0, int64_t(std::ceil(c0 - 1e-9)));
    const int64_t cb = std::min<int64_t>(in.w - 1, int64_t(std::floor(c1 + 1e-9)));
    double srr = 0, slr = 0, sll = 0;
    for (int64_t y = ra; y <= rb; ++y)
        for (int64_t x = ca; x <= cb; ++x)
            for (int64_t e = e0; e < e1; ++e) {
                const int64_t jb = s.link[size_t(2 * e)], jc = s.link[size_t(2 * e + 1)];
                const double* b = in.points + 2 * jb;
                const double* c = in.points + 2 * jc;
                const double d = (b[0] - qr) * (c[1] - qc) - (b[1] - qc) * (c[0] - qr);
                const double l1 = ((double(y) - qr) * (c[1] - qc) - (double(x) - qc) * (c[0] - qr)) / d;
                const double l2 = ((b[0] - qr) * (double(x) - qc) - (b[1] - qc) * (double(y) - qr)) / d;
                const double l0 = 1.0 - l1 - l2;
                if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
                const double rest = l1 * in.values[jb] + l2 * in.values[jc] - in.image[y * in.w + x];
                srr += rest * rest, slr += l0 * rest, sll += l0 * l0;
                break;  // the pixel counts once
            }
    return sll > 0 ? srr - slr * slr / sll : srr;
}

// The best move of vertices [i0, i1) (index into moves, 0: stay) and its gain (0 if none).
inline void best_moves(const MoveInput& in, const Stars& s, int64_t i0, int64_t i1, int64_t* best, double* gain) {
    for (int64_t i = i0; i < i1; ++i) {
        best[i] = 0, gain[i] = 0;
        const double pr = in.points[2 * i], pc = in.points[2 * i + 1];
        const bool row_side = pr == 0 || pr == double(in.h - 1), col_side = pc == 0 || pc == double(in.w - 1);
        if ((row_side && col_side) || s.ptr[size_t(i)] == s.ptr[size_t(i) + 1]) continue;  // a corner, or no face
        const double stay = star_error(in, s, i, pr, pc);
        double low = stay;
        for (int64_t c = 1; c < in.k; ++c) {
            const double dr = double(in.moves[2 * c]), dc = double(in.moves[2 * c + 1]);
            if ((row_side && dr != 0) || (col_side && dc != 0)) continue;
            const double qr = pr + dr, qc = pc + dc;
            if (qr < 0 || qr > double(in.h - 1) || qc < 0 || qc > double(in.w - 1)) continue;
            const double err = star_error(in, s, i, qr, qc);
            if (err < low) low = err, best[i] = c;
        }
        if (best[i] != 0 && std::isfinite(stay)) gain[i] = stay - low;
        if (!(gain[i] > 0)) best[i] = 0, gain[i] = 0;
    }
}

}  // namespace geodesia::meshing
