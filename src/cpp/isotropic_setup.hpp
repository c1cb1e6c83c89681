// Isotropic solver, set-up (isotropic.hpp): the options, the caller's arrays, and the state
// a solve starts from (the padded distance buffer with NaN walls, the scaled cost bounds, the
// seeds frozen at their exact point-source values), shared by fast marching and sweeps.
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
#include "progress.hpp"
#include "seed_groups.hpp"
#include "state.hpp"
#include "upwind.hpp"

namespace geodesia {

struct IsoOptions {
    int order = 2;
    bool factoring = true;
    double max_distance = kInf;
    bool iterative = false;
    double tol = 1e-12;
    int64_t max_sweeps = 1000;
    double bucket_width = 0;  // > 0: untidy queue with buckets of bucket_width * min(W) * min(h)
    double spacing_scale = 1;  // the grid's spacing was multiplied by this power of two
    Progress* progress = nullptr;
};

struct IsoInput {
    const double* cost = nullptr;       // W, C-order, size of the grid
    const uint8_t* mask = nullptr;      // optional: nonzero inside the domain
    const double* seeds = nullptr;      // (n_seeds, D) index coordinates
    const double* seed_values = nullptr;
    int64_t n_seeds = 0;
    const int64_t* targets = nullptr;   // unpadded indices
    int64_t n_targets = 0;
};

// The caller's outputs, C order, the size of the grid, every entry written.
struct IsoOutput {
    double* distance = nullptr;  // inf where not accepted
    int32_t* labels = nullptr;   // optional: the nearest seed, -1 where not accepted
    uint8_t* state = nullptr;    // kFar / kTrial / kAccepted / kWall
};

// The set-up of an IsoSolver (its base): validates the cost, scales it, places the seeds.
template <int D>
class IsoSetup {
protected:
    IsoSetup(const Grid<D>& g, const IsoInput& in, const IsoOutput& out, const IsoOptions& opt)
        : g_(g), in_(in), out_(out), opt_(opt) {
        for (int k = 0; k < D; ++k) ih_[k] = 1.0 / g_.h[k];
        // several seed groups: labels kept (internally when not asked) so that each group gets its
        // own update (seed_groups.hpp) and the distances do not depend on `labels`; one group (a
        // region, or one point) needs none (its update is the plain one)
        if (in_.n_seeds > 1) groups_ = seed_groups<D>(g_, in_.seeds, in_.n_seeds);
        need_labels_ = out_.labels || (opt_.factoring && in_.n_seeds > 1) || several_groups(groups_);
        u_.reset(new double[static_cast<size_t>(g_.psize)]);
        if (need_labels_) lab_.reset(new int32_t[static_cast<size_t>(g_.psize)]);
        frozen_.assign(static_cast<size_t>((g_.psize + 63) / 64), 0);
        build();
        if (std::abs(std::ilogb(sc_) + std::ilogb(opt_.spacing_scale)) > 1000)
            throw std::invalid_argument(
                "cost and spacing: distances would be out of the floating-point range; rescale "
                "the cost or the spacing");
        scale_ = sc_ * opt_.spacing_scale;  // internal distances = true distances * scale_
        if (opt_.progress) opt_.progress->total.store(opt_.iterative ? 0 : open_);
        opt_.max_distance *= scale_;
        place_seeds();
        if (in_.n_targets) {
            targets_.assign(in_.targets, in_.targets + in_.n_targets);
            std::sort(targets_.begin(), targets_.end());
            targets_.erase(std::unique(targets_.begin(), targets_.end()), targets_.end());
        }
    }

    const Grid<D>& g_;
    IsoInput in_;
    IsoOutput out_;
    IsoOptions opt_;
    std::unique_ptr<double[]> u_;    // padded distances; NaN = wall
    std::unique_ptr<int32_t[]> lab_;  // padded labels (when needed)
    std::vector<uint64_t> frozen_;    // padded bitset: seed values, never updated
    std::vector<int64_t> targets_;
    std::array<double, D> ih_{};
    bool need_labels_ = false;
    std::vector<int32_t> groups_;  // the seeds' groups (seed_groups.hpp), with several seeds
    double front_ = -kInf;  // value of the last accepted point
    double wmin_ = kInf;    // smallest finite cost (scaled)
    double wmax_ = 0;       // largest finite cost
    double sc_ = 1;         // cost scale (a power of two)
    double scale_ = 1;      // distance scale: cost scale * spacing scale
    int64_t open_ = 0;      // grid points inside the domain
    // per seed: physical position, cost, initial value
    std::vector<double> spos_, sw_;

    bool is_frozen(int64_t p) const { return (frozen_[p >> 6] >> (p & 63)) & 1; }
    // per padded point (only with a sub-voxel seed): bit k, a corner of the cell of a seed
    // off the grid along axis k
    std::vector<uint8_t> frac_;
    bool across_seed(int64_t p1, int64_t p2, int k) const {
        return !frac_.empty() && ((frac_[p1] & frac_[p2]) >> k & 1);
    }
    void freeze(int64_t p) { frozen_[p >> 6] |= uint64_t(1) << (p & 63); }

    // ---- set-up -------------------------------------------------------------------
    void build() {
        int64_t nan = 0, nonpos = 0, first_nan = -1, first_nonpos = -1;
        const double* W = in_.cost;
        const uint8_t* M = in_.mask;
        double* u = u_.get();
        std::fill(u, u + g_.psize, kNaN);
        if (lab_) std::fill(lab_.get(), lab_.get() + g_.psize, -1);
        g_.for_each([&](int64_t i, int64_t p, const int64_t*) {
            const double w = W[i];
            if (!(w > 0)) {  // NaN, zero or negative
                if (std::isnan(w)) {
                    if (nan++ == 0) first_nan = i;
                } else if (nonpos++ == 0) {
                    first_nonpos = i;
                }
                return;
            }
            if (w != kInf && !(M && !M[i])) {
                u[p] = kInf;
                ++open_;
                if (w < wmin_) wmin_ = w;
                if (w > wmax_) wmax_ = w;
            }
        });
        auto where = [&](int64_t i) {
            std::array<int64_t, D> c{};
            g_.coords(i, c.data());
            return format_index<D>(c.data());
        };
        if (nan)
            throw std::invalid_argument("cost contains " + std::to_string(nan) +
                                        " NaN value(s), the first at index " + where(first_nan));
        if (nonpos)
            throw std::invalid_argument("cost must be > 0 (use inf for walls): " +
                                        std::to_string(nonpos) +
                                        " value(s) are <= 0, the first at index " +
                                        where(first_nonpos));
        // Costs far from 1 are scaled by a power of two (exact) so that squares in the
        // local solver neither overflow nor underflow; distances are scaled back at the end.
        if (wmax_ > 0) {
            if (wmax_ / wmin_ > 1e200)
                throw std::invalid_argument("cost spans more than 200 orders of magnitude (min " +
                                            std::to_string(wmin_) + ", max " + std::to_string(wmax_) +
                                            "): rescale it");
            if (wmax_ > 0x1p100 || wmin_ < 0x1p-100)
                sc_ = std::ldexp(1.0, -pow2_exponent(wmin_, wmax_));
        }
        wmin_ *= sc_;
    }

    bool open(const int64_t* c) const { return g_.inside(c) && !std::isnan(u_[g_.padded(c)]); }

    // Multilinear interpolation of the cost over the open corners of the seed's cell.
    double seed_cost(const double* x, const std::array<int64_t, D>& base) const {
        double acc = 0, wsum = 0;
        for (int corner = 0; corner < (1 << D); ++corner) {
            std::array<int64_t, D> c{};
            double wt = 1;
            for (int k = 0; k < D; ++k) {
                const int bit = (corner >> k) & 1;
                const double f = x[k] - static_cast<double>(base[k]);
                c[k] = base[k] + bit;
                wt *= bit ? f : 1 - f;
            }
            if (wt <= 0 || !open(c.data())) continue;
            acc += wt * in_.cost[g_.index(c.data())] * sc_;
            wsum += wt;
        }
        return wsum > 0 ? acc / wsum : kInf;
    }

    // Seeds freeze the grid points of the cell that contains them (|c_k - s_k| < 1 on
    // every axis: one point for a seed on a grid point, 2^D for a generic one) at
    // v + (W(s) + W(c)) / 2 * |c - s|, the exact value for a point source up to O(h^3).
    std::vector<int64_t> seeds_p_;  // padded indices of frozen points (queue set-up)
    void place_seeds() {
        const int64_t ns = in_.n_seeds;
        spos_.resize(static_cast<size_t>(ns * D));
        sw_.resize(static_cast<size_t>(ns));
        for (int64_t s = 0; s < ns; ++s) {
            const double* x = in_.seeds + s * D;
            const double v = (in_.seed_values ? in_.seed_values[s] : 0.0) * scale_;
            if (!(std::fabs(v) <= 1e150))
                throw std::invalid_argument("seed_values[" + std::to_string(s) +
                                            "] is too large in magnitude (|v| <= 1e150 after scaling)");
            std::array<int64_t, D> base{};
            if (!g_.cell_base(x, base))
                throw std::invalid_argument("seeds[" + std::to_string(s) + "] lies outside the grid");
            for (int k = 0; k < D; ++k) spos_[s * D + k] = x[k] * g_.h[k];
            const double ws = seed_cost(x, base);
            if (ws == kInf)
                throw std::invalid_argument("seeds[" + std::to_string(s) +
                                            "] lies in a wall (infinite cost or outside the mask)");
            sw_[s] = ws;
            uint8_t off = 0;  // the axes along which the seed is off the grid
            for (int k = 0; k < D; ++k) off |= static_cast<uint8_t>(x[k] != std::floor(x[k])) << k;
            if (off && frac_.empty()) frac_.assign(static_cast<size_t>(g_.psize), 0);
            g_.for_each_cell_corner(x, base, [&](const int64_t* c) {
                if (!open(c)) return;
                double r2 = 0;
                for (int k = 0; k < D; ++k) {
                    const double d = (static_cast<double>(c[k]) - x[k]) * g_.h[k];
                    r2 += d * d;
                }
                const int64_t i = g_.index(c), p = g_.padded(c);
                const double val = v + 0.5 * (ws + in_.cost[i] * sc_) * std::sqrt(r2);
                if (off) frac_[p] |= off;
                if (val < u_[p]) {
                    if (!is_frozen(p)) seeds_p_.push_back(p);
                    u_[p] = val;
                    if (lab_) lab_[p] = static_cast<int32_t>(s);
                    freeze(p);
                }
            });
        }
    }

};

}  // namespace geodesia
