// Bond frames as VTK XML PolyData lines (ASCII), see bond_output.hpp.
#include "bond_output.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "output.hpp"

namespace grist::output {

void write_bonds_vtp(const std::filesystem::path& file, const BondStore& bonds,
                     const ParticleStore& particles, double time) {
    const std::size_t nb = bonds.size();
    std::vector<double> shear(nb), utilisation(nb);
    for (std::size_t k = 0; k < nb; ++k) {
        const BondParams& bp =
            bonds.params(particles.material[bonds.i[k]], particles.material[bonds.j[k]]);
        shear[k] = norm(bonds.shear_force[k]);
        utilisation[k] = std::max(bonds.normal_stress[k] / bp.normal_strength,
                                  bonds.shear_stress[k] / bp.shear_strength);
    }
    auto finite = [&](const std::vector<double>& values, const char* name) {
        for (double v : values)
            if (!std::isfinite(v))
                throw std::runtime_error(std::string("bond ") + name + " is not finite; " +
                                         file.string() + " not written");
    };
    finite(bonds.normal_force, "normal_force");
    finite(shear, "shear_force");
    finite(bonds.normal_stress, "normal_stress");
    finite(bonds.shear_stress, "shear_stress");
    finite(utilisation, "utilisation");
    std::string xml;
    xml.reserve(512 + nb * 260);
    xml += vtp_polydata_opening(time, 2 * nb, "Lines", nb);
    for (std::size_t k = 0; k < nb; ++k)
        for (std::uint32_t p : {bonds.i[k], bonds.j[k]}) {
            const Vec3& x = particles.position[p];
            xml += format_number(x.x) + " " + format_number(x.y) + " " + format_number(x.z) + "\n";
        }
    xml += "        </DataArray>\n      </Points>\n      <Lines>\n";
    xml += "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < nb; ++k)
        xml += std::to_string(2 * k) + " " + std::to_string(2 * k + 1) + "\n";
    xml +=
        "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
        "format=\"ascii\">\n";
    for (std::size_t k = 0; k < nb; ++k) xml += std::to_string(2 * (k + 1)) + "\n";
    xml += "        </DataArray>\n      </Lines>\n      <CellData Scalars=\"utilisation\">\n";
    auto cell_array = [&](const char* name, const std::vector<double>& values) {
        xml += "        <DataArray type=\"Float64\" Name=\"";
        xml += name;
        xml += "\" format=\"ascii\">\n";
        for (double v : values) xml += format_number(v) + "\n";
        xml += "        </DataArray>\n";
    };
    cell_array("normal_force", bonds.normal_force);
    cell_array("shear_force", shear);
    cell_array("normal_stress", bonds.normal_stress);
    cell_array("shear_stress", bonds.shear_stress);
    cell_array("utilisation", utilisation);
    xml += "      </CellData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    write_file_atomically(file, xml);
}

}  // namespace grist::output
