// Candidate search for particle-mesh contact: which triangles of a mesh can
// touch a box (a sphere's bounding box in the mesh's body frame). Built once
// per mesh; a rigidly moving mesh transforms the query, never the grid.
//
// Why a hashed uniform grid and not a BVH: DEM queries are all about the size
// of a particle, and CAD tessellations used as walls have triangles of a few
// typical sizes, so a grid with cells of the median triangle size answers a
// query by visiting a handful of cells with no tree descent (the dependency
// notes measured an own hashed grid as fast as Bullet's quantized BVH). The
// cells are hashed (only occupied cells are stored), so memory is
// proportional to the triangle-cell references and a large flat or diagonal
// mesh cannot allocate an empty 3-D array. The weakness of a grid, very
// different triangle sizes, is bounded by coarsening the cells until every
// triangle sits in a few cells on average (kMaxReferencesPerTriangle).
#pragma once

#include <cstdint>
#include <vector>

#include "mesh.hpp"

namespace grist::geometry {

class TriangleGrid {
  public:
    // Average number of cells a triangle may occupy before the cell size is
    // doubled: bounds memory at about 16 references per triangle.
    static constexpr double kMaxReferencesPerTriangle = 16.0;

    // cell_size <= 0 chooses it from the mesh: the median of the triangles'
    // largest bounding-box extent, then doubled while the reference budget
    // is exceeded or an axis would need more than 2^20 cells.
    explicit TriangleGrid(const TriangleMesh& mesh, double cell_size = 0.0);

    // Appends to `out` every triangle whose closed bounding box overlaps the
    // closed box [box_lo, box_hi] (touching counts), each exactly once and in
    // ascending id order. Allocates only by growing `out`; const and
    // re-entrant, so threads may query one grid at once. (Each triangle is
    // reported only by the first of its cells in the query's range, so there
    // is nothing to de-duplicate, and nothing to sort when the cells' reports
    // come out ascending.)
    void query(const Vec3& box_lo, const Vec3& box_hi, std::vector<std::uint32_t>& out) const;

    double cell_size() const { return cell_size_; }
    std::size_t occupied_cells() const { return cell_keys_.size(); }
    std::size_t references() const { return cell_triangles_.size(); }
    // Closed bounding box of triangle t (componentwise min and max of its corners).
    const Vec3& triangle_lo(std::uint32_t t) const { return boxes_[t].lo; }
    const Vec3& triangle_hi(std::uint32_t t) const { return boxes_[t].hi; }

  private:
    // Cell coordinates -> linear key ix + nx (iy + ny iz).
    std::uint64_t key(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
        return static_cast<std::uint64_t>(ix) +
               static_cast<std::uint64_t>(count_[0]) *
                   (static_cast<std::uint64_t>(iy) +
                    static_cast<std::uint64_t>(count_[1]) * static_cast<std::uint64_t>(iz));
    }
    // Occupied-cell index of a key, or -1.
    std::int64_t find(std::uint64_t cell_key) const;
    struct Box {
        Vec3 lo, hi;
    };
    double cell_size_ = 0.0;
    Vec3 origin_{};
    std::int64_t count_[3] = {1, 1, 1};
    std::vector<Box> boxes_;
    // Occupied cells sorted by key; CSR triangle lists. A cell lists first
    // the triangles whose first (lowest) cell it is, up to cell_owned_end_,
    // then the others; each part ascending by mask, then id. The mask of a
    // reference has bit d set when the cell is above the triangle's first
    // cell along axis d.
    std::vector<std::uint64_t> cell_keys_;
    std::vector<std::uint32_t> cell_begin_, cell_owned_end_, cell_triangles_;
    std::vector<std::uint8_t> cell_masks_;
    // Open-addressing table (linear probing, power-of-two size) of
    // occupied-cell index + 1 (0 = empty slot).
    std::vector<std::uint32_t> slots_;
    std::uint64_t slot_mask_ = 0;
    int slot_bits_ = 0;
};

}  // namespace grist::geometry
