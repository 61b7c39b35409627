// Mesh wall frames as VTK XML PolyData (ASCII), see mesh_output.hpp.
#include "mesh_output.hpp"

#include <vector>

#include "output.hpp"

namespace grist::output {

void write_mesh_vtp(const std::filesystem::path& file, const Wall& wall, double time) {
    const geometry::TriangleMesh& mesh = *wall.mesh;
    const std::size_t nv = mesh.vertex_count(), nt = mesh.triangle_count();
    std::string xml;
    xml.reserve(256 + nv * 60 + nt * 200);
    xml +=
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
        "byte_order=\"LittleEndian\">\n";
    xml += "  <PolyData>\n    <FieldData>\n";
    for (const char* name : {"TIME", "TimeValue"}) {
        xml += "      <DataArray type=\"Float64\" Name=\"";
        xml += name;
        xml += "\" NumberOfTuples=\"1\" format=\"ascii\">" + format_number(time) + "</DataArray>\n";
    }
    xml += "    </FieldData>\n    <Piece NumberOfPoints=\"" + std::to_string(nv) +
           "\" NumberOfPolys=\"" + std::to_string(nt) + "\">\n      <Points>\n";
    xml += "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::uint32_t v = 0; v < nv; ++v) {
        const Vec3 x = wall.rotation * mesh.vertex(v) + wall.origin;
        xml += format_number(x.x) + " " + format_number(x.y) + " " + format_number(x.z) + "\n";
    }
    xml += "        </DataArray>\n      </Points>\n      <Polys>\n";
    xml += "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::uint32_t t = 0; t < nt; ++t) {
        const auto& c = mesh.triangle(t);
        xml +=
            std::to_string(c[0]) + " " + std::to_string(c[1]) + " " + std::to_string(c[2]) + "\n";
    }
    xml +=
        "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
        "format=\"ascii\">\n";
    for (std::size_t t = 0; t < nt; ++t) xml += std::to_string(3 * (t + 1)) + "\n";
    xml += "        </DataArray>\n      </Polys>\n      <CellData Scalars=\"pressure\">\n";
    std::vector<double> pressure(nt);
    for (std::uint32_t t = 0; t < nt; ++t)
        pressure[t] = wall.triangle_normal_force[t] / mesh.area(t);
    auto cell_array = [&](const char* name, const std::vector<double>& values) {
        xml += "        <DataArray type=\"Float64\" Name=\"";
        xml += name;
        xml += "\" format=\"ascii\">\n";
        for (double v : values) xml += format_number(v) + "\n";
        xml += "        </DataArray>\n";
    };
    cell_array("normal_force", wall.triangle_normal_force);
    cell_array("shear_force", wall.triangle_shear_force);
    cell_array("pressure", pressure);
    cell_array("normal_impulse", wall.triangle_normal_impulse);
    cell_array("shear_impulse", wall.triangle_shear_impulse);
    xml += "      </CellData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    write_file_atomically(file, xml);
}

}  // namespace grist::output
