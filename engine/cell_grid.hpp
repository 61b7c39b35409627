// Sizing of the uniform cell grids the neighbour search and the bond
// formation build over the particles' bounding box: a cell at least as large
// as the interaction reach, grown until the cell count stays within a
// multiple of the particle count, so a far-flung particle cannot make the
// grid (and its memory) explode.
#pragma once

#include <cmath>
#include <cstddef>

#include "vec3.hpp"

namespace grist {

// The smallest cell >= `cell` (growing by 1.26 per try, i.e. doubling the
// volume per three tries) for which the grid over [lo, hi] has at most
// 2 n + 64 cells. Counted in double, so no extent overflows an int.
inline double coarsened_cell_size(const Vec3& lo, const Vec3& hi, double cell, std::size_t n) {
    const double cell_limit = 2.0 * static_cast<double>(n) + 64.0;
    for (;;) {
        double total = 1.0;
        for (int a = 0; a < 3; ++a) total *= std::floor((hi[a] - lo[a]) / cell) + 1.0;
        if (total <= cell_limit) return cell;
        cell *= 1.26;
    }
}

}  // namespace grist
