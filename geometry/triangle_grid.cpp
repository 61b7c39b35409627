// Build and query of the hashed uniform triangle grid (see triangle_grid.hpp
// for why a grid).
#include "triangle_grid.hpp"

#include <algorithm>
#include <cmath>

namespace grist::geometry {
namespace {

constexpr std::int64_t kMaxCellsPerAxis = std::int64_t{1} << 20;

// Fibonacci hashing (Knuth, TAOCP vol. 3, section 6.4): multiply by 2^64 /
// golden ratio and keep the top bits.
std::uint64_t slot_of(std::uint64_t key, int bits) {
    return (key * 0x9e3779b97f4a7c15ull) >> (64 - bits);
}

std::int64_t cell_index(double x, double origin, double h, std::int64_t count) {
    const double c = std::floor((x - origin) / h);
    if (!(c > 0.0)) return 0;
    if (c >= static_cast<double>(count - 1)) return count - 1;
    return static_cast<std::int64_t>(c);
}

bool boxes_overlap(const Vec3& alo, const Vec3& ahi, const Vec3& blo, const Vec3& bhi) {
    return alo.x <= bhi.x && blo.x <= ahi.x && alo.y <= bhi.y && blo.y <= ahi.y && alo.z <= bhi.z &&
           blo.z <= ahi.z;
}

}  // namespace

TriangleGrid::TriangleGrid(const TriangleMesh& mesh, double cell_size) {
    const std::size_t nt = mesh.triangle_count();
    tri_lo_.resize(nt);
    tri_hi_.resize(nt);
    std::vector<double> extent(nt);
    Vec3 lo = mesh.vertex(0), hi = mesh.vertex(0);
    for (std::uint32_t t = 0; t < nt; ++t) {
        const auto& tri = mesh.triangle(t);
        Vec3 a = mesh.vertex(tri[0]), b = a;
        for (int k = 1; k < 3; ++k) {
            const Vec3& p = mesh.vertex(tri[k]);
            for (int d = 0; d < 3; ++d) {
                a[d] = std::min(a[d], p[d]);
                b[d] = std::max(b[d], p[d]);
            }
        }
        tri_lo_[t] = a;
        tri_hi_[t] = b;
        extent[t] = std::max({b.x - a.x, b.y - a.y, b.z - a.z});
        for (int d = 0; d < 3; ++d) {
            lo[d] = std::min(lo[d], a[d]);
            hi[d] = std::max(hi[d], b[d]);
        }
    }
    origin_ = lo;
    double h = cell_size;
    if (!(h > 0.0) || !std::isfinite(h)) {
        std::nth_element(extent.begin(), extent.begin() + static_cast<std::ptrdiff_t>(nt / 2),
                         extent.end());
        h = extent[nt / 2];
    }
    const double largest = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    h = std::max(h, largest / static_cast<double>(kMaxCellsPerAxis - 1));
    if (!(h > 0.0)) h = 1.0;  // unreachable for non-degenerate triangles; keeps h usable

    // Coarsen until the references fit the budget.
    const double budget = kMaxReferencesPerTriangle * static_cast<double>(nt);
    for (;;) {
        for (int d = 0; d < 3; ++d)
            count_[d] = static_cast<std::int64_t>(std::floor((hi[d] - lo[d]) / h)) + 1;
        double references = 0.0;
        for (std::uint32_t t = 0; t < nt; ++t) {
            double cells = 1.0;
            for (int d = 0; d < 3; ++d)
                cells *= static_cast<double>(cell_index(tri_hi_[t][d], lo[d], h, count_[d]) -
                                             cell_index(tri_lo_[t][d], lo[d], h, count_[d]) + 1);
            references += cells;
        }
        if (references <= budget) break;
        h *= 2.0;
    }
    cell_size_ = h;

    // (key, triangle) pairs sorted -> occupied cells with ascending triangle lists.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> pairs;
    for (std::uint32_t t = 0; t < nt; ++t) {
        std::int64_t a[3], b[3];
        for (int d = 0; d < 3; ++d) {
            a[d] = cell_index(tri_lo_[t][d], lo[d], h, count_[d]);
            b[d] = cell_index(tri_hi_[t][d], lo[d], h, count_[d]);
        }
        for (std::int64_t iz = a[2]; iz <= b[2]; ++iz)
            for (std::int64_t iy = a[1]; iy <= b[1]; ++iy)
                for (std::int64_t ix = a[0]; ix <= b[0]; ++ix)
                    pairs.emplace_back(key(ix, iy, iz), t);
    }
    std::sort(pairs.begin(), pairs.end());
    cell_triangles_.reserve(pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        if (i == 0 || pairs[i].first != pairs[i - 1].first) {
            cell_keys_.push_back(pairs[i].first);
            cell_begin_.push_back(static_cast<std::uint32_t>(i));
        }
        cell_triangles_.push_back(pairs[i].second);
    }
    cell_begin_.push_back(static_cast<std::uint32_t>(pairs.size()));

    int bits = 4;
    while ((std::size_t{1} << bits) < 2 * cell_keys_.size()) ++bits;
    slots_.assign(std::size_t{1} << bits, 0);
    slot_mask_ = (std::uint64_t{1} << bits) - 1;
    slot_bits_ = bits;
    for (std::size_t c = 0; c < cell_keys_.size(); ++c) {
        std::uint64_t s = slot_of(cell_keys_[c], bits);
        while (slots_[s] != 0) s = (s + 1) & slot_mask_;
        slots_[s] = static_cast<std::uint32_t>(c + 1);
    }
}

std::int64_t TriangleGrid::find(std::uint64_t cell_key) const {
    for (std::uint64_t s = slot_of(cell_key, slot_bits_);; s = (s + 1) & slot_mask_) {
        const std::uint32_t c = slots_[s];
        if (c == 0) return -1;
        if (cell_keys_[c - 1] == cell_key) return static_cast<std::int64_t>(c - 1);
    }
}

void TriangleGrid::append_cell(std::size_t cell, const Vec3& box_lo, const Vec3& box_hi,
                               std::vector<std::uint32_t>& out) const {
    for (std::uint32_t i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
        const std::uint32_t t = cell_triangles_[i];
        if (boxes_overlap(tri_lo_[t], tri_hi_[t], box_lo, box_hi)) out.push_back(t);
    }
}

void TriangleGrid::query(const Vec3& box_lo, const Vec3& box_hi,
                         std::vector<std::uint32_t>& out) const {
    const std::size_t start = out.size();
    const double h = cell_size_;
    std::int64_t a[3], b[3];
    double range_cells = 1.0;
    for (int d = 0; d < 3; ++d) {
        const double top = origin_[d] + static_cast<double>(count_[d]) * h;
        if (box_hi[d] < origin_[d] || box_lo[d] > top || !(box_lo[d] <= box_hi[d])) return;
        a[d] = cell_index(box_lo[d], origin_[d], h, count_[d]);
        b[d] = cell_index(box_hi[d], origin_[d], h, count_[d]);
        range_cells *= static_cast<double>(b[d] - a[d] + 1);
    }
    if (range_cells > static_cast<double>(cell_keys_.size())) {
        // A query box larger than the occupied set: scan the occupied cells.
        const auto nx = static_cast<std::uint64_t>(count_[0]);
        const auto ny = static_cast<std::uint64_t>(count_[1]);
        for (std::size_t c = 0; c < cell_keys_.size(); ++c) {
            const std::uint64_t k = cell_keys_[c];
            const auto ix = static_cast<std::int64_t>(k % nx);
            const auto iy = static_cast<std::int64_t>((k / nx) % ny);
            const auto iz = static_cast<std::int64_t>(k / (nx * ny));
            if (ix < a[0] || ix > b[0] || iy < a[1] || iy > b[1] || iz < a[2] || iz > b[2])
                continue;
            append_cell(c, box_lo, box_hi, out);
        }
    } else {
        for (std::int64_t iz = a[2]; iz <= b[2]; ++iz)
            for (std::int64_t iy = a[1]; iy <= b[1]; ++iy)
                for (std::int64_t ix = a[0]; ix <= b[0]; ++ix) {
                    const std::int64_t c = find(key(ix, iy, iz));
                    if (c >= 0) append_cell(static_cast<std::size_t>(c), box_lo, box_hi, out);
                }
    }
    // A triangle spanning several cells was appended once per cell.
    const auto first = out.begin() + static_cast<std::ptrdiff_t>(start);
    std::sort(first, out.end());
    out.erase(std::unique(first, out.end()), out.end());
}

}  // namespace grist::geometry
