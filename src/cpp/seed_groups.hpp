// Seed groups for labelled marches with several seeds: seeds in the same or neighbouring
// grid cells, chained, form a group (the points of a seeded region, or one point seed).
// A labelled march updates a point once per group among its known neighbours, from that
// group's neighbours only (isotropic.hpp, riemann_update.hpp): the distances of a group's
// seeds meet smoothly, those of two groups at a kink on their Voronoi boundary.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "grid.hpp"

namespace geodesia {

// Per seed (index coordinates seeds[s * D + k], inside the grid): the smallest seed of its
// group.
template <int D>
std::vector<int32_t> seed_groups(const Grid<D>& g, const double* seeds, int64_t ns) {
    std::vector<int32_t> group(static_cast<size_t>(ns));
    for (int64_t s = 0; s < ns; ++s) group[s] = static_cast<int32_t>(s);
    const auto root = [&](int32_t s) {
        while (group[s] != s) s = group[s] = group[group[s]];
        return s;
    };
    const auto join = [&](int32_t a, int32_t b) {
        a = root(a), b = root(b);
        if (a != b) group[std::max(a, b)] = std::min(a, b);
    };
    std::unordered_map<int64_t, int32_t> cell;  // cell index -> a seed in it
    std::vector<std::array<int64_t, D>> base(static_cast<size_t>(ns));
    for (int64_t s = 0; s < ns; ++s) {
        g.cell_base(seeds + s * D, base[s]);
        const auto [it, fresh] = cell.emplace(g.index(base[s].data()), static_cast<int32_t>(s));
        if (!fresh) join(static_cast<int32_t>(s), it->second);
    }
    int64_t last = 0;  // the 3^D - 1 offsets in {-1, 0, 1}^D, base 3
    for (int k = 0; k < D; ++k) last = last * 3 + 2;
    for (int64_t s = 0; s < ns; ++s)
        for (int64_t o = 0; o <= last; ++o) {
            std::array<int64_t, D> c = base[s];
            bool inside = true;
            for (int64_t r = o, k = D - 1; k >= 0; --k, r /= 3) {
                c[k] += r % 3 - 1;
                inside &= c[k] >= 0 && c[k] < g.n[k];
            }
            if (!inside) continue;
            const auto it = cell.find(g.index(c.data()));
            if (it != cell.end()) join(static_cast<int32_t>(s), it->second);
        }
    for (int64_t s = 0; s < ns; ++s) group[s] = root(static_cast<int32_t>(s));
    return group;
}

// Whether the seeds form more than one group (seed_groups' result: roots are their own group).
inline bool several_groups(const std::vector<int32_t>& group) {
    int64_t roots = 0;
    for (size_t s = 0; s < group.size() && roots < 2; ++s) roots += group[s] == static_cast<int32_t>(s);
    return roots > 1;
}

}  // namespace geodesia
