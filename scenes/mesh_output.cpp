// Mesh wall frames as VTK XML PolyData (ASCII), see mesh_output.hpp.
#include "mesh_output.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include "output.hpp"

namespace grist::output {

void write_mesh_vtp(const std::filesystem::path& file, const Wall& wall, double time) {
    const geometry::TriangleMesh& mesh = *wall.mesh;
    const std::size_t nv = mesh.vertex_count(), nt = mesh.triangle_count();
    std::string xml;
    xml.reserve(256 + nv * 60 + nt * 200);
    xml += vtp_polydata_opening(time, nv, "Polys", nt);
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
    if (wall.wear) {
        // force-laws.md 6.3 and 6.4 (engine/wear.hpp); only walls with wear have them.
        const MeshWear& w = *wall.wear;
        cell_array("archard_depth", w.depth);
        cell_array("worn_volume", w.worn_volume);
        cell_array("normal_energy", w.normal_energy);
        cell_array("tangential_energy", w.tangential_energy);
        cell_array("cumulative_normal_force", w.cumulative_normal_force);
        cell_array("cumulative_tangential_force", w.cumulative_tangential_force);
    }
    xml += "      </CellData>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    write_file_atomically(file, xml);
}

}  // namespace grist::output

namespace grist::output {

namespace {

const char* ranking_name(WearRanking r) {
    switch (r) {
        case WearRanking::ArchardDepth:
            return "archard_depth";
        case WearRanking::NormalEnergy:
            return "normal_energy";
        case WearRanking::TangentialEnergy:
            break;
    }
    return "tangential_energy";
}

}  // namespace

std::vector<WallWearSummary> summarize_wear(const std::vector<Wall>& walls) {
    std::vector<WallWearSummary> out;
    for (const Wall& w : walls) {
        if (!w.wear) continue;
        out.push_back({w.name, w.wear->settings.ranking, wear_totals(*w.wear),
                       worn_regions(*w.wear, w.rotation, w.origin), w.wear->deformations});
    }
    return out;
}

void write_wear_summary_csv(const std::filesystem::path& file,
                            const std::vector<WallWearSummary>& walls) {
    std::string csv =
        "wall,rank,ranked_by,triangles,centroid_x,centroid_y,centroid_z,area,max_depth,mean_depth,"
        "worn_volume,"
        "normal_energy,tangential_energy\n";
    for (const WallWearSummary& w : walls)
        for (std::size_t k = 0; k < w.regions.size(); ++k) {
            const WearRegion& r = w.regions[k];
            csv += w.wall;
            csv += ',';
            csv += std::to_string(k + 1);
            csv += ',';
            csv += ranking_name(w.ranking);
            csv += ',';
            csv += std::to_string(r.triangles);
            for (double v : {r.centroid.x, r.centroid.y, r.centroid.z, r.area, r.max_depth,
                             r.mean_depth, r.worn_volume, r.normal_energy, r.tangential_energy}) {
                csv += ',';
                if (std::isfinite(v)) csv += format_number(v);  // else empty, like JSON null
            }
            csv += "\n";
        }
    write_file_atomically(file, csv);
}

JsonObject wear_summary_json(const std::vector<WallWearSummary>& walls) {
    JsonObject all;
    for (const WallWearSummary& w : walls) {
        JsonObject o;
        o.set("ranked_by", std::string(ranking_name(w.ranking)));
        o.set("max_depth", w.totals.max_depth);
        o.set("worn_volume", w.totals.worn_volume);
        o.set("normal_energy", w.totals.normal_energy);
        o.set("tangential_energy", w.totals.tangential_energy);
        o.set("cumulative_normal_force", w.totals.cumulative_normal_force);
        o.set("cumulative_tangential_force", w.totals.cumulative_tangential_force);
        o.set("deformations", w.deformations);
        JsonObject regions;
        for (std::size_t k = 0; k < w.regions.size(); ++k) {
            const WearRegion& r = w.regions[k];
            JsonObject j;
            j.set("triangles", static_cast<std::uint64_t>(r.triangles));
            j.set("centroid", std::vector<double>{r.centroid.x, r.centroid.y, r.centroid.z});
            j.set("area", r.area);
            j.set("max_depth", r.max_depth);
            j.set("mean_depth", r.mean_depth);
            j.set("worn_volume", r.worn_volume);
            j.set("normal_energy", r.normal_energy);
            j.set("tangential_energy", r.tangential_energy);
            regions.set(std::to_string(k + 1), j);
        }
        o.set("regions", regions);
        all.set(w.wall, o);
    }
    return all;
}

std::string wear_summary_text(const std::vector<WallWearSummary>& walls) {
    std::string out;
    char line[320];
    for (const WallWearSummary& w : walls) {
        std::snprintf(
            line, sizeof line,
            "wear           %s: max depth %.4g m, worn volume %.4g m^3, E_n %.4g J, E_t %.4g J; "
            "%zu region(s) by %s\n",
            w.wall.c_str(), w.totals.max_depth, w.totals.worn_volume, w.totals.normal_energy,
            w.totals.tangential_energy, w.regions.size(), ranking_name(w.ranking));
        out += line;
        if (!w.regions.empty()) {
            out +=
                "  rank triangles   centroid x, y, z (m)              area (m^2)  max depth (m)  "
                "mean depth (m)  "
                "volume (m^3)  E_n (J)     E_t (J)\n";
        }
        for (std::size_t k = 0; k < w.regions.size(); ++k) {
            const WearRegion& r = w.regions[k];
            std::snprintf(line, sizeof line,
                          "  %4zu %9zu   %9.4f %9.4f %9.4f   %10.4g  %13.4g  %14.4g  %12.4g  "
                          "%10.4g  %10.4g\n",
                          k + 1, r.triangles, r.centroid.x, r.centroid.y, r.centroid.z, r.area,
                          r.max_depth, r.mean_depth, r.worn_volume, r.normal_energy,
                          r.tangential_energy);
            out += line;
        }
    }
    return out;
}

}  // namespace grist::output
