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
    boxes_.resize(nt);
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
        boxes_[t] = {a, b};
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
                cells *= static_cast<double>(cell_index(boxes_[t].hi[d], lo[d], h, count_[d]) -
                                             cell_index(boxes_[t].lo[d], lo[d], h, count_[d]) + 1);
            references += cells;
        }
        if (references <= budget) break;
        h *= 2.0;
    }
    cell_size_ = h;

    // (key, mask, triangle) sorted -> occupied cells, each listing first the
    // triangles whose first cell it is (mask 0), then the others, ascending
    // by mask then id. Bit d of the mask: the cell is above the triangle's
    // first cell along axis d.
    struct Ref {
        std::uint64_t key;
        std::uint8_t mask;
        std::uint32_t triangle;
        bool operator<(const Ref& o) const {
            if (key != o.key) return key < o.key;
            if (mask != o.mask) return mask < o.mask;
            return triangle < o.triangle;
        }
    };
    std::vector<Ref> refs;
    for (std::uint32_t t = 0; t < nt; ++t) {
        std::int64_t a[3], b[3];
        for (int d = 0; d < 3; ++d) {
            a[d] = cell_index(boxes_[t].lo[d], lo[d], h, count_[d]);
            b[d] = cell_index(boxes_[t].hi[d], lo[d], h, count_[d]);
        }
        for (std::int64_t iz = a[2]; iz <= b[2]; ++iz)
            for (std::int64_t iy = a[1]; iy <= b[1]; ++iy)
                for (std::int64_t ix = a[0]; ix <= b[0]; ++ix) {
                    const auto mask = static_cast<std::uint8_t>((ix > a[0]) | (iy > a[1]) << 1 |
                                                                (iz > a[2]) << 2);
                    refs.push_back({key(ix, iy, iz), mask, t});
                }
    }
    std::sort(refs.begin(), refs.end());
    cell_triangles_.reserve(refs.size());
    cell_masks_.reserve(refs.size());
    for (std::size_t i = 0; i < refs.size(); ++i) {
        if (i == 0 || refs[i].key != refs[i - 1].key) {
            cell_keys_.push_back(refs[i].key);
            cell_begin_.push_back(static_cast<std::uint32_t>(i));
            cell_owned_end_.push_back(static_cast<std::uint32_t>(i));
        }
        if (refs[i].mask == 0) cell_owned_end_.back() = static_cast<std::uint32_t>(i + 1);
        cell_triangles_.push_back(refs[i].triangle);
        cell_masks_.push_back(refs[i].mask);
    }
    cell_begin_.push_back(static_cast<std::uint32_t>(refs.size()));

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

void TriangleGrid::query(const Vec3& box_lo, const Vec3& box_hi,
                         std::vector<std::uint32_t>& out) const {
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
    // A triangle is reported by the first of its cells in the range: the
    // cell where, along each axis, the range starts or the triangle does.
    // With m a reference's mask and low the axes along which the cell is the
    // range's first, that is (m & ~low) == 0; a cell first along no axis
    // reports only its own triangles (mask 0, listed first).
    const std::size_t start = out.size();
    const std::uint32_t* tri = cell_triangles_.data();
    const std::uint8_t* masks = cell_masks_.data();
    const Box* boxes = boxes_.data();
    const Vec3 qlo = box_lo, qhi = box_hi;
    bool ascending = true;
    std::uint32_t last = 0;
    auto visit = [&](std::size_t c, unsigned low) {
        const std::uint32_t end = low == 0 ? cell_owned_end_[c] : cell_begin_[c + 1];
        const unsigned not_low = ~low & 7u;
        for (std::uint32_t i = cell_begin_[c]; i < end; ++i) {
            if ((masks[i] & not_low) != 0) continue;
            const std::uint32_t t = tri[i];
            if (!boxes_overlap(boxes[t].lo, boxes[t].hi, qlo, qhi)) continue;
            ascending &= out.size() == start || t > last;
            last = t;
            out.push_back(t);
        }
    };
    auto low_mask = [&](const std::int64_t(&at)[3]) {
        return static_cast<unsigned>((at[0] == a[0]) | (at[1] == a[1]) << 1 | (at[2] == a[2]) << 2);
    };
    if (range_cells > static_cast<double>(cell_keys_.size())) {
        // A query box larger than the occupied set: scan the occupied cells.
        const auto nx = static_cast<std::uint64_t>(count_[0]);
        const auto ny = static_cast<std::uint64_t>(count_[1]);
        for (std::size_t c = 0; c < cell_keys_.size(); ++c) {
            const std::uint64_t k = cell_keys_[c];
            const std::int64_t at[3] = {static_cast<std::int64_t>(k % nx),
                                        static_cast<std::int64_t>((k / nx) % ny),
                                        static_cast<std::int64_t>(k / (nx * ny))};
            if (at[0] < a[0] || at[0] > b[0] || at[1] < a[1] || at[1] > b[1] || at[2] < a[2] ||
                at[2] > b[2])
                continue;
            visit(c, low_mask(at));
        }
    } else {
        std::int64_t at[3];
        for (at[2] = a[2]; at[2] <= b[2]; ++at[2])
            for (at[1] = a[1]; at[1] <= b[1]; ++at[1])
                for (at[0] = a[0]; at[0] <= b[0]; ++at[0]) {
                    const std::int64_t c = find(key(at[0], at[1], at[2]));
                    if (c >= 0) visit(static_cast<std::size_t>(c), low_mask(at));
                }
    }
    if (!ascending) std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
}

}  // namespace grist::geometry
