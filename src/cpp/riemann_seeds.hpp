// Point sources of the Riemannian solver (riemann.hpp): each seed's metric, interpolated at
// the seed in index space, for source factoring; and the values the grid points around a
// seed get up front (its cell's corners, and at order 2 with factoring a disc of
// kSeedRadius grid units), which fast marching never updates.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "riemann_stencils.hpp"
#include "upwind.hpp"  // kInf

namespace geodesia {

template <int D>
class RiemannSources {
public:
    static constexpr int kSym = D * (D + 1) / 2;
    std::vector<double> pos;   // per seed: index position (D)
    std::vector<double> hidx;  // per seed: index-space metric S H S (D x D)
    std::vector<double> hsym;  // per seed: its upper triangle, off-diagonal doubled (v^T H v)
    const double* metric(int64_t s) const { return hidx.data() + s * D * D; }
    const double* sym(int64_t s) const { return hsym.data() + s * kSym; }

    // Seeds: the grid points of the seed's cell get the distance of the metric around the
    // seed, and at order 2 with source factoring (point sources) so does every grid point
    // within kSeedRadius grid units of the seed (HFM's seedRadius); they are never updated. Near
    // the source the wide Selling stencils reach points that are not yet accepted when a
    // point is (|x - s| is comparable to the offsets, and the factored scheme is not causal
    // there), so fast marching misses terms and makes an O(h) error that the whole front
    // carries, even for a constant metric (at order 1 that is the scheme's own order; at
    // order 2 it would dominate the L1 error). Over the disc the length of the segment from the
    // seed (Simpson's rule, midpoint metric interpolated) is within O(|x - s|^3) of the
    // distance for a smooth metric (walls in the disc: the cell's corners only).
    static constexpr double kSeedRadius = 4.0;

    // Every seed's metric, and the values around it: into u (and labels, when given), the
    // points listed in frozen and flagged in frozen_flag. discs: source factoring at order 2.
    void place(const RiemannStencils<D>& st, const double* tensors, const double* seeds, const double* values,
               int64_t n, bool discs, const std::vector<uint8_t>& wall, double* u, int32_t* lab,
               std::vector<int64_t>& frozen, std::vector<uint8_t>& frozen_flag) {
        st_ = &st, tensors_ = tensors, seeds_ = seeds, values_ = values, n_ = n, wall_ = &wall;
        u_ = u, lab_ = lab, frozen_ = &frozen, frozen_flag_ = &frozen_flag;
        pos.assign(seeds_, seeds_ + n_ * D);
        hidx.resize(n_ * D * D);
        hsym.resize(n_ * kSym);
        for (int64_t s = 0; s < n_; ++s) {
            const double* x = seeds_ + s * D;
            std::array<int64_t, D> base{};
            if (!st_->g.cell_base(x, base))
                throw std::invalid_argument("seeds[" + std::to_string(s) + "] lies outside the grid");
            set_metric(s, x, base);
            if (!give_cell(s, x, base))
                throw std::invalid_argument("seeds[" + std::to_string(s) + "] lies in a wall (outside the mask)");
            if (discs && disc_is_own(s)) give_disc(s, x, base);
        }
    }

private:
    // Seed s's metric, interpolated at x, and its upper triangle.
    void set_metric(int64_t s, const double* x, const std::array<int64_t, D>& base) {
        seed_metric(x, base, hidx.data() + s * D * D);
        const double* A = metric(s);
        for (int r = 0, t = 0; r < D; ++r)
            for (int c = r; c < D; ++c, ++t) hsym[s * kSym + t] = (c == r ? 1.0 : 2.0) * A[r * D + c];
    }

    // Seed s (at x) gives the grid point c its value, unless c has a lower one: the length
    // of the segment s -> c by Simpson's rule, with the metric at the midpoint
    // interpolated: O(|c - s|^3) from the distance for a smooth metric (the geodesic's
    // deviation from the segment), where u0 is O(|c - s|^2).
    void give(int64_t s, const double* x, const int64_t* c) {
        const int64_t i = st_->g.index(c);
        double cx[D];
        for (int r = 0; r < D; ++r) cx[r] = static_cast<double>(c[r]);
        double mid[D], Hm[D * D], Hc[D * D];
        std::array<int64_t, D> mb{};
        for (int r = 0; r < D; ++r) mid[r] = 0.5 * (x[r] + cx[r]);
        st_->g.cell_base(mid, mb);
        seed_metric(mid, mb, Hm);
        const double* H = st_->tensor(tensors_, c);
        for (int r = 0; r < D; ++r)
            for (int k = 0; k < D; ++k) Hc[r * D + k] = H[r * D + k] * st_->g.h[r] * st_->g.h[k];
        const auto norm = [&](const double* A) {
            double q = 0;
            for (int r = 0; r < D; ++r)
                for (int k = 0; k < D; ++k) q += (cx[r] - x[r]) * A[r * D + k] * (cx[k] - x[k]);
            return std::sqrt(std::max(0.0, q));
        };
        const double len = (norm(metric(s)) + 4.0 * norm(Hm) + norm(Hc)) * (1.0 / 6.0);
        const double v = (values_ ? values_[s] : 0.0) + len;
        if (v < u_[i]) {
            if (!(*frozen_flag_)[i]) frozen_->push_back(i);
            (*frozen_flag_)[i] = 1;
            u_[i] = v;
            if (lab_) lab_[i] = static_cast<int32_t>(s);
        }
    }

    // The corners of the seed's cell outside walls; false when there is none.
    // A seed off the grid flags its corners with 2 (the kink of the distance lies between
    // them: riemann.hpp's across_seed).
    bool give_cell(int64_t s, const double* x, const std::array<int64_t, D>& base) {
        int placed = 0;
        bool off = false;
        for (int r = 0; r < D; ++r) off |= x[r] != std::floor(x[r]);
        st_->g.for_each_cell_corner(x, base, [&](const int64_t* c) {
            const int64_t i = st_->g.index(c);
            if ((*wall_)[i]) return;
            ++placed;
            give(s, x, c);
            if (off && (*frozen_flag_)[i]) (*frozen_flag_)[i] |= 2;
        });
        return placed > 0;
    }

    // The disc of kSeedRadius grid units around the seed, only where it holds no wall (a
    // wall would make u0 wrong behind it).
    void give_disc(int64_t s, const double* x, const std::array<int64_t, D>& base) {
        const int R = static_cast<int>(kSeedRadius) + 1;
        std::array<int64_t, D> lo{}, c{};
        bool clear = true;
        for (int r = 0; r < D; ++r) lo[r] = base[r] - R + 1;
        std::vector<std::array<int64_t, D>> disc;
        const int side = 2 * R, count = D == 2 ? side * side : side * side * side;
        for (int t = 0; t < count; ++t) {
            int q = t;
            double d2 = 0;
            bool in = true;
            for (int r = 0; r < D; ++r) {
                c[r] = lo[r] + q % side;
                q /= side;
                const double dr = static_cast<double>(c[r]) - x[r];
                d2 += dr * dr;
                if (c[r] < 0 || c[r] >= st_->g.n[r]) in = false;
            }
            if (!in || d2 > kSeedRadius * kSeedRadius) continue;
            if ((*wall_)[st_->g.index(c.data())]) clear = false;
            disc.push_back(c);
        }
        if (clear)
            for (const auto& p : disc) give(s, x, p.data());
    }

    // Multilinear interpolation of the index-space metric S H S over the corners of the
    // seed's cell (walls excluded): the metric frozen at the seed itself, not at a grid
    // point half a cell away.
    void seed_metric(const double* x, const std::array<int64_t, D>& base, double* out) const {
        double wsum = 0;
        std::fill(out, out + D * D, 0.0);
        for (int corner = 0; corner < (1 << D); ++corner) {
            std::array<int64_t, D> c{};
            double w = 1;
            bool ok = true;
            for (int r = 0; r < D; ++r) {
                c[r] = base[r] + ((corner >> r) & 1);
                if (c[r] >= st_->g.n[r]) {
                    ok = false;
                    break;
                }
                w *= 1.0 - std::fabs(x[r] - static_cast<double>(c[r]));
            }
            if (!ok || !(w > 0)) continue;
            const int64_t i = st_->g.index(c.data());
            if ((*wall_)[i]) continue;
            const double* H = st_->tensor(tensors_, c.data());
            for (int r = 0; r < D * D; ++r) out[r] += w * H[r];
            wsum += w;
        }
        if (!(wsum > 0)) {  // every corner with weight is a wall: the nearest grid point
            std::array<int64_t, D> near{};
            for (int r = 0; r < D; ++r) near[r] = std::min<int64_t>(std::lround(x[r]), st_->g.n[r] - 1);
            const double* H = st_->tensor(tensors_, near.data());
            std::copy(H, H + D * D, out);
            wsum = 1;
        }
        for (int r = 0; r < D; ++r)
            for (int c = 0; c < D; ++c) out[r * D + c] *= st_->g.h[r] * st_->g.h[c] / wsum;
    }

    // With several seeds, a disc point must not be nearer another seed: each other seed t
    // must be farther, by bounds from the seed's metric (eigenvalues from its trace and
    // determinant), than twice the disc's reach. Checked for up to 64 seeds (beyond that,
    // no discs: order 2 then has the O(h) source error).
    bool disc_is_own(int64_t s) const {
        if (n_ == 1) return true;
        if (n_ > 64) return false;
        const double* A = metric(s);
        double tr = 0, det;
        for (int r = 0; r < D; ++r) tr += A[r * D + r];
        if constexpr (D == 2) det = A[0] * A[3] - A[1] * A[2];
        else
            det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                  A[2] * (A[3] * A[7] - A[4] * A[6]);
        const double lmax = tr, lmin = D == 2 ? det / tr : det / (0.25 * tr * tr);
        if (!(lmin > 0)) return false;
        const double sv = values_ ? values_[s] : 0.0;
        for (int64_t t = 0; t < n_; ++t) {
            if (t == s) continue;
            double d2 = 0;
            for (int r = 0; r < D; ++r) d2 += (pos[t * D + r] - pos[s * D + r]) * (pos[t * D + r] - pos[s * D + r]);
            const double st = values_ ? values_[t] : 0.0;
            if (!(st - sv + std::sqrt(lmin) * (std::sqrt(d2) - kSeedRadius) >= 2 * std::sqrt(lmax) * kSeedRadius)) return false;
        }
        return true;
    }

    const RiemannStencils<D>* st_ = nullptr;
    const double* tensors_ = nullptr;  // the field's own grid
    const double* seeds_ = nullptr;    // (n_, D) index coordinates
    const double* values_ = nullptr;   // (n_) initial distances, or none
    int64_t n_ = 0;
    const std::vector<uint8_t>* wall_ = nullptr;
    // the march's arrays, while place() fills them
    double* u_ = nullptr;
    int32_t* lab_ = nullptr;
    std::vector<int64_t>* frozen_ = nullptr;
    std::vector<uint8_t>* frozen_flag_ = nullptr;
};

}  // namespace geodesia
