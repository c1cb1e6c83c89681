// Walls between two points: whether a straight segment meets the voxel of a wall point.
//
// A wall point g owns the voxel |x - g|_inf <= 1/2 (in index coordinates). The Riemannian
// stencils reach past the nearest neighbours (an offset v of Selling's decomposition can be
// several cells long), so a point could read a value across a wall one or two cells thick,
// and a path's discrete step along such an offset could cross one. A stencil side
// x -> x + v (and a discrete step of a path) is used only when the closed segment meets no
// wall voxel:
// the voxels such a segment passes through are face-connected, so a march only reaches the
// points face-connected to a seed through points outside walls, whatever the stencils'
// reach.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace geodesia {

// Whether the segment a -> b (index coordinates) meets the closed voxel of a grid point g
// for which wall(g) holds (with closed = false: its interior; a segment through the
// corner between two wall voxels then passes). Grid points outside [0, n) are never
// walls. Cost: the points of the segment's bounding box.
template <int D, class Wall>
bool segment_meets_wall(const double* a, const double* b, const int64_t* n, Wall&& wall, bool closed = true) {
    std::array<int64_t, D> lo{}, hi{}, g{};
    for (int r = 0; r < D; ++r) {
        lo[r] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(std::min(a[r], b[r]) - 0.5)));
        hi[r] = std::min<int64_t>(n[r] - 1, static_cast<int64_t>(std::ceil(std::max(a[r], b[r]) + 0.5)));
        if (lo[r] > hi[r]) return false;
    }
    g = lo;
    while (true) {
        if (wall(g.data())) {
            // slab test: the t in [0, 1] with |a + t (b - a) - g|_inf <= 1/2 (< 1/2 open)
            double t0 = 0, t1 = 1;
            bool meets = true;
            for (int r = 0; r < D && meets; ++r) {
                const double d = b[r] - a[r], e = static_cast<double>(g[r]) - a[r];
                if (d == 0) {
                    meets = closed ? std::fabs(e) <= 0.5 : std::fabs(e) < 0.5;
                    continue;
                }
                double s0 = (e - 0.5) / d, s1 = (e + 0.5) / d;
                if (s0 > s1) std::swap(s0, s1);
                t0 = std::max(t0, s0), t1 = std::min(t1, s1);
                meets = closed ? t0 <= t1 : t0 < t1;
            }
            if (meets) return true;
        }
        int r = D - 1;
        while (r >= 0 && g[r] == hi[r]) g[r] = lo[r], --r;
        if (r < 0) return false;
        ++g[r];
    }
}

}  // namespace geodesia
