// Scene -> Simulation: the one place where scene definitions meet engine
// types, so neither the loader nor the engine knows about the other.
#include "build_system.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

namespace grist::scene {

namespace {

std::string locate(const SourceLocation& w) {
    std::ostringstream out;
    out << w.file;
    if (w.line > 0) out << ":" << w.line << ":" << w.column;
    if (!w.key_path.empty()) out << ": " << w.key_path;
    return out.str();
}

std::uint16_t material_index(const std::vector<std::string>& names, const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return static_cast<std::uint16_t>(it - names.begin());
}

SizeDistribution to_engine(const SizeDistributionDef& d) {
    SizeDistribution s;
    switch (d.kind) {
        case DistributionKind::Constant:
            s.kind = SizeKind::Constant;
            break;
        case DistributionKind::Uniform:
            s.kind = SizeKind::Uniform;
            break;
        case DistributionKind::Normal:
            s.kind = SizeKind::Normal;
            break;
        case DistributionKind::Lognormal:
            s.kind = SizeKind::Lognormal;
            break;
        case DistributionKind::Discrete:
            s.kind = SizeKind::Discrete;
            break;
    }
    s.value = d.value;
    s.min = d.min;
    s.max = d.max;
    s.mean = d.mean;
    s.std_dev = d.std_dev;
    s.median = d.median;
    s.sigma = d.sigma;
    s.values = d.values;
    s.mass_fractions = d.mass_fractions;
    return s;
}

Region to_engine(const RegionDef& r) {
    Region g;
    g.kind = r.kind == RegionKind::Box ? Region::Kind::Box : Region::Kind::Cylinder;
    g.min = r.min;
    g.max = r.max;
    g.center = r.center;
    g.axis = unit_or_zero(r.axis);
    g.radius = r.radius;
    g.length = r.length;
    return g;
}

// The fields fills and streams share: where, what size, which material, how fast.
template <class Request>
Request placement_request(const ParticleSourceDef& s, std::uint16_t material) {
    Request req;
    req.region = to_engine(s.region);
    req.size = to_engine(s.radius);
    req.material = material;
    req.velocity = s.velocity;
    return req;
}

// The general motion of a wall, its terms in the order scene_def.hpp states.
Motion to_engine(const MotionDef& m, const Vec3& reference) {
    Motion motion(reference);
    const double stop = m.stop >= 1e300 ? std::numeric_limits<double>::infinity() : m.stop;
    auto add = [&](MotionTerm term) { motion.add(term.active_between(m.start, stop)); };
    const Vec3 axis = unit_or_zero(m.rotation_axis);
    if (!m.speed_table_times.empty())
        add(MotionTerm::tabulated_rotation(axis, m.rotation_point, m.speed_table_times,
                                           m.speed_table_speeds));
    else if (m.rotation_speed != 0.0)
        add(MotionTerm::rotation(axis, m.rotation_point, m.rotation_speed));
    if (m.angular_oscillation) {
        const OscillationDef& o = *m.angular_oscillation;
        add(MotionTerm::angular_oscillation(o.axis, o.point, o.amplitude, o.frequency, o.phase));
    }
    if (norm2(m.velocity) > 0.0) add(MotionTerm::translation(m.velocity));
    if (m.oscillation) {
        const OscillationDef& o = *m.oscillation;
        add(MotionTerm::oscillation(o.direction, o.amplitude, o.frequency, o.phase));
    }
    if (!m.path_times.empty()) add(MotionTerm::waypoints(m.path_times, m.path_displacements));
    return motion;
}

// Farthest distance (m) from `point` of the wall material a particle can
// touch: the bounding sphere of a box or cylinder about its centre plus the
// centre's offset from the point; the domain diagonal for a plane or mesh.
double material_reach(const WallDef& w, const Vec3& point, const Vec3& span) {
    switch (w.kind) {
        case WallKind::Cylinder:
            return std::hypot(w.radius, 0.5 * w.length) + norm(w.center - point);
        case WallKind::Box:
            return 0.5 * norm(w.max - w.min) + norm(0.5 * (w.min + w.max) - point);
        case WallKind::Plane:
        case WallKind::Mesh:
            break;
    }
    return norm(span);
}

// Peak speed (m/s) of the wall's surface. The prescribed motion is the
// engine Motion the wall will run (to_engine, every kind and the start/stop
// window); by the velocity rule of motion.hpp, |dy_k/dt| <= |u_k(y_k)| +
// |dy_{k-1}/dt|, a point's speed is at most the sum over the terms of each
// term's peak translation speed plus its peak angular speed times the
// point's distance from that term's own rotation point (MotionTerm::
// peak_translation_speed, peak_angular_speed). to_engine lists the
// rotations first, so no translation moves material away from a rotation
// point; a rotation about a point p_k after others about p_1 .. p_{k-1}
// sees the material within reach(p_1) + |p_2 - p_1| + ... + |p_k - p_{k-1}|
// of p_k (each rotation keeps distances to its own point). On top of it:
// the conveyor's surface velocity and a dynamic body's initial velocity
// (Bullet changes it later: give time.characteristic_velocity when forces
// drive the body faster).
double wall_surface_speed(const WallDef& w, const Vec3& span) {
    double v = 0.0;
    const Motion motion = to_engine(w.motion, Vec3{});  // the peaks do not depend on the reference
    const Vec3* first_point = nullptr;
    const Vec3* last_point = nullptr;
    double carried = 0.0;  // m, the sum of |p_j - p_{j-1}| so far
    for (const MotionTerm& term : motion.terms()) {
        v += term.peak_translation_speed();
        if (!term.is_rotation()) continue;
        if (!first_point) first_point = &term.point();
        if (last_point) carried += norm(term.point() - *last_point);
        last_point = &term.point();
        const double reach = first_point == last_point
                                 ? material_reach(w, term.point(), span)
                                 : material_reach(w, *first_point, span) + carried;
        v += term.peak_angular_speed() * reach;
    }
    v += norm(w.conveyor_velocity);
    if (w.body && w.body->kind == BodyKindDef::Dynamic) {
        // The body spins about its centre of mass, the wall origin: a box's
        // or cylinder's centre (a plane's or mesh's reach needs no point).
        const Vec3 centre = w.kind == WallKind::Box ? 0.5 * (w.min + w.max) : w.center;
        v += norm(w.body->velocity) +
             norm(w.body->angular_velocity) * material_reach(w, centre, span);
    }
    return v;
}

// Largest speed a particle is likely to hit something with: free fall over
// the domain height, wall surface speeds, initial and stream velocities.
double estimate_impact_speed(const Scene& scene) {
    if (scene.characteristic_velocity) return *scene.characteristic_velocity;
    const Vec3 span = scene.domain_max - scene.domain_min;
    const double g = norm(scene.gravity);
    double height = 0.0;
    if (g > 0.0) {
        const Vec3 down = (1.0 / g) * scene.gravity;
        height =
            std::fabs(span.x * down.x) + std::fabs(span.y * down.y) + std::fabs(span.z * down.z);
    }
    double v = std::sqrt(2.0 * g * height);
    for (const WallDef& w : scene.walls) v = std::max(v, wall_surface_speed(w, span));
    for (const ParticleSourceDef& s : scene.particles)
        v = std::max(v, norm(s.velocity) + std::sqrt(2.0 * g * height));
    return std::max(v, 0.1);
}

// A mesh wall: the file read with its placement, re-centred so that its body
// frame sits at the body's centre of mass (dynamic bodies: the torque Bullet
// needs is about it) or else at its bounding-box centre (a short lever for
// the motion bound of the neighbour skin).
Wall build_mesh_wall(const WallDef& w, BuiltScene& built) {
    SourceLocation file_where = w.where;
    file_where.key_path += ".file";
    geometry::MeshPlacement placement;
    placement.scale = w.placement.scale;
    placement.rotation =
        rotation_about_axis(unit_or_zero(w.placement.rotate_axis), w.placement.rotate_angle);
    placement.translation = w.placement.translate;
    geometry::TriangleMesh placed = [&] {
        try {
            return geometry::load_mesh(w.file, placement);
        } catch (const geometry::MeshError& e) {
            throw BuildError(file_where, e.what());
        }
    }();
    const geometry::MeshReport& rep = placed.report();
    Vec3 centre = 0.5 * (rep.bounds_lo + rep.bounds_hi);
    if (w.body) {
        if (w.body->center_of_mass)
            centre = *w.body->center_of_mass;
        else if (rep.has_mass_properties)
            centre = rep.centroid;
    }
    std::vector<Vec3> vertices = placed.vertices();
    for (Vec3& v : vertices) v -= centre;
    std::vector<std::array<std::uint32_t, 3>> triangles(placed.triangle_count());
    for (std::uint32_t t = 0; t < placed.triangle_count(); ++t) triangles[t] = placed.triangle(t);
    auto mesh = std::make_shared<const geometry::TriangleMesh>(
        geometry::TriangleMesh::from_triangles(vertices, triangles, 0.0));
    std::ostringstream note;
    note << "mesh '" << w.name << "' (" << w.file << "): " << rep.triangles << " triangles, "
         << rep.vertices << " vertices";
    if (rep.degenerate_triangles)
        note << ", " << rep.degenerate_triangles << " degenerate triangles dropped";
    if (rep.open_edges) note << ", " << rep.open_edges << " open edges";
    if (rep.non_manifold_edges) note << ", " << rep.non_manifold_edges << " non-manifold edges";
    built.mesh_notes.push_back(note.str());
    built.mesh_reports.push_back(rep);
    return Wall::triangle_mesh(w.name, std::move(mesh), Mat3::identity(), centre);
}

// Parallel-axis theorem: inertia about a point displaced by d from the
// centroid, I = I_c + m (|d|^2 1 - d d^T).
Mat3 shift_inertia(const Mat3& about_centroid, double mass, const Vec3& d) {
    Mat3 out = about_centroid;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out.m[i][j] += mass * ((i == j ? norm2(d) : 0.0) - d[i] * d[j]);
    return out;
}

// The Bullet bodies behind walls with a `body`, their joints and springs,
// and the links that couple them to the DEM walls.
void add_bodies(const Scene& scene, BuiltScene& built, coupling::Simulation& sim) {
    using coupling::BodyKind;
    System& system = sim.dem;
    sim.rigid.set_gravity(scene.gravity);
    int rigid_every = 0;
    std::size_t mesh_index = 0;
    for (std::size_t k = 0; k < scene.walls.size(); ++k) {
        const WallDef& w = scene.walls[k];
        const geometry::MeshReport* rep =
            w.kind == WallKind::Mesh ? &built.mesh_reports[mesh_index++] : nullptr;
        if (!w.body) continue;
        const BodyDef& b = *w.body;
        Wall& wall = system.walls[k];
        coupling::BodySpec spec;
        spec.name = w.name;
        spec.kind = b.kind == BodyKindDef::Static      ? BodyKind::Static
                    : b.kind == BodyKindDef::Kinematic ? BodyKind::Kinematic
                                                       : BodyKind::Dynamic;
        spec.rotation = wall.rotation;
        spec.com_position = wall.origin;
        spec.gravity = b.gravity;
        spec.external_force = b.force;
        spec.external_torque = b.torque;
        if (spec.kind == BodyKind::Dynamic) {
            SourceLocation where = b.where;
            double mass = b.mass.value_or(0.0);
            if (!b.mass && b.density) {
                if (!rep || !rep->has_mass_properties)
                    throw BuildError(
                        where,
                        "density needs a closed (watertight) mesh to take the volume from; "
                        "give mass and inertia instead");
                mass = *b.density * rep->enclosed_volume;
            }
            spec.mass = mass;
            if (b.inertia) {
                spec.inertia =
                    Mat3{{{b.inertia->x, 0, 0}, {0, b.inertia->y, 0}, {0, 0, b.inertia->z}}};
            } else if (rep && rep->has_mass_properties) {
                // Mesh inertia at unit density about its centroid, scaled to
                // the body's mass, then moved to the body's centre of mass
                // (the wall origin).
                const double density = mass / rep->enclosed_volume;
                Mat3 about_centroid = rep->inertia_about_centroid;
                for (auto& row : about_centroid.m)
                    for (double& c : row) c *= density;
                spec.inertia = shift_inertia(about_centroid, mass, wall.origin - rep->centroid);
            } else {
                throw BuildError(
                    where,
                    "a dynamic body needs inertia (its mesh is not closed, or it is not a mesh)");
            }
            spec.velocity = b.velocity;
            spec.angular_velocity = b.angular_velocity;
            wall.externally_driven = true;
            wall.set_pose(wall.rotation, wall.origin, b.velocity, b.angular_velocity);
        }
        coupling::BodyId id;
        try {
            id = sim.rigid.add_body(spec);
        } catch (const std::invalid_argument& e) {
            throw BuildError(b.where, e.what());
        }
        sim.links.push_back({id, k, spec.kind});
        if (b.joint.kind != JointKindDef::None) {
            coupling::JointSpec joint;
            joint.name = w.name + " joint";
            joint.body = id;
            joint.kind = b.joint.kind == JointKindDef::Hinge    ? coupling::JointKind::Hinge
                         : b.joint.kind == JointKindDef::Slider ? coupling::JointKind::Slider
                                                                : coupling::JointKind::Fixed;
            joint.pivot = b.joint.kind == JointKindDef::Hinge ? b.joint.point : wall.origin;
            joint.axis = b.joint.axis;
            joint.limited = b.joint.lower.has_value() && b.joint.upper.has_value();
            joint.lower = b.joint.lower.value_or(0.0);
            joint.upper = b.joint.upper.value_or(0.0);
            try {
                sim.rigid.add_joint(joint);
                if (b.joint.kind == JointKindDef::Slider &&
                    (b.joint.stiffness > 0.0 || b.joint.damping > 0.0)) {
                    coupling::SpringSpec spring;
                    spring.name = w.name + " spring";
                    spring.body = id;
                    spring.body_anchor = wall.origin;
                    spring.base_anchor = wall.origin;
                    spring.axis = b.joint.axis;
                    spring.stiffness = b.joint.stiffness;
                    spring.damping = b.joint.damping;
                    spring.rest_length = b.joint.rest;
                    sim.rigid.add_spring(spring);
                }
            } catch (const std::invalid_argument& e) {
                throw BuildError(b.where, e.what());
            }
        }
        rigid_every = std::max(rigid_every, b.rigid_every);
    }
    if (rigid_every > 0) sim.rigid.set_rigid_every(rigid_every);
}

double smallest_radius(const ParticleSourceDef& s, const System& system, std::size_t first) {
    if (s.kind != SourceKind::File) return to_engine(s.radius).smallest();
    double r = std::numeric_limits<double>::infinity();
    for (std::size_t p = first; p < system.particles.size(); ++p)
        r = std::min(r, system.particles.radius[p]);
    return r;
}

}  // namespace

BuildError::BuildError(SourceLocation w, const std::string& message)
    : std::runtime_error(locate(w) + ": " + message), where(std::move(w)), detail(message) {}

std::size_t read_particle_csv(const std::string& path, System& system,
                              const std::vector<std::string>& material_names,
                              std::uint16_t default_material, const SourceLocation& where,
                              double default_temperature) {
    std::ifstream in(path);
    if (!in) throw BuildError(where, "cannot open particle file '" + path + "'");
    std::string line;
    int line_no = 0;
    auto fail = [&](const std::string& msg) {
        throw BuildError(SourceLocation{path, line_no, 1, where.key_path}, msg);
    };
    if (!std::getline(in, line)) {
        line_no = 1;
        fail("particle file is empty; expected a header such as x,y,z,radius,material,vx,vy,vz");
    }
    ++line_no;
    std::vector<std::string> columns;
    {
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, ',')) {
            c.erase(std::remove_if(c.begin(), c.end(),
                                   [](unsigned char ch) { return std::isspace(ch); }),
                    c.end());
            columns.push_back(c);
        }
    }
    auto column = [&](const std::string& name) {
        const auto it = std::find(columns.begin(), columns.end(), name);
        return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
    };
    const int cx = column("x"), cy = column("y"), cz = column("z"), cr = column("radius");
    const int cm = column("material"), cvx = column("vx"), cvy = column("vy"), cvz = column("vz");
    const int ct = column("temperature");
    if (cx < 0 || cy < 0 || cz < 0 || cr < 0)
        fail(
            "header must name the columns x, y, z and radius (optional: material, vx, vy, vz, "
            "temperature)");
    for (std::size_t k = 0; k < columns.size(); ++k) {
        static const char* known[] = {"x",  "y",  "z",  "radius",     "material",
                                      "vx", "vy", "vz", "temperature"};
        if (std::find(std::begin(known), std::end(known), columns[k]) == std::end(known))
            fail("unknown column '" + columns[k] +
                 "' (known: x, y, z, radius, material, vx, vy, vz, temperature)");
    }
    std::size_t added = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty() || line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, ',')) cells.push_back(c);
        if (cells.size() != columns.size())
            fail("row has " + std::to_string(cells.size()) + " values, header has " +
                 std::to_string(columns.size()));
        auto number = [&](int col) {
            if (col < 0) return 0.0;
            const std::string& text = cells[col];
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            while (end && (*end == ' ' || *end == '\r' || *end == '\t')) ++end;
            if (end == text.c_str() || (end && *end != '\0') || !std::isfinite(v))
                fail("column '" + columns[col] + "': '" + text + "' is not a finite number");
            return v;
        };
        const Vec3 x{number(cx), number(cy), number(cz)};
        const double r = number(cr);
        if (!(r > 0.0)) fail("radius must be > 0 m");
        std::uint16_t mat = default_material;
        if (cm >= 0) {
            std::string name = cells[cm];
            name.erase(std::remove_if(name.begin(), name.end(),
                                      [](unsigned char ch) { return std::isspace(ch); }),
                       name.end());
            mat = material_index(material_names, name);
            if (mat >= material_names.size()) fail("unknown material '" + name + "'");
        }
        // The temperature column (final_particles.csv of a heat run) is read
        // only when this scene has heat; rows of a file without it start at
        // the source's temperature.
        double temperature = default_temperature;
        if (ct >= 0 && system.particles.thermal) {
            temperature = number(ct);
            if (!(temperature > 0.0)) fail("temperature must be > 0 K");
        }
        system.add_sphere(x, Vec3{number(cvx), number(cvy), number(cvz)}, Vec3{}, r, mat,
                          temperature);
        ++added;
    }
    if (added == 0) fail("particle file has a header but no particles");
    return added;
}

BuiltScene build_simulation(const Scene& scene, coupling::Simulation& sim,
                            const BuildOptions& options) {
    BuiltScene built;
    System& system = sim.dem;
    for (const MaterialDef& m : scene.materials) {
        system.materials.push_back(Material{m.name, m.density, m.youngs_modulus, m.poisson_ratio});
        built.material_names.push_back(m.name);
    }
    const std::size_t nm = system.materials.size();
    // Pairs the scene does not define never meet (the loader checks that every
    // pair that can meet is defined); they get neutral values.
    std::vector<InteractionDef> defs(nm * nm);
    std::vector<char> defined(nm * nm, 0);
    const double impact_speed = estimate_impact_speed(scene);
    for (const InteractionDefScene& d : scene.interactions) {
        InteractionDef def;
        switch (d.law) {
            case LawKind::HertzMindlin:
                def.normal = NormalLaw::HertzMindlin;
                break;
            case LawKind::LinearSpring:
                def.normal = NormalLaw::LinearSpring;
                break;
            case LawKind::HystereticSpring:
                def.normal = NormalLaw::HystereticSpring;
                break;
            case LawKind::RockyLinearHysteresis:
                def.normal = NormalLaw::RockyHysteresis;
                break;
            case LawKind::Jkr:
                def.normal = NormalLaw::Jkr;
                break;
        }
        def.restitution = d.restitution;
        def.friction = d.friction;
        def.rolling_friction = d.rolling_friction;
        def.rolling = d.rolling_model;
        if (d.rolling_damping) def.rolling_damping = *d.rolling_damping;
        def.characteristic_velocity = d.characteristic_velocity.value_or(impact_speed);
        def.yield_strength = d.yield_strength.value_or(0.0);
        if (d.damping_factor) def.damping_factor = *d.damping_factor;
        if (d.tangential_stiffness_factor)
            def.tangential_stiffness_factor = *d.tangential_stiffness_factor;
        if (d.unloading_floor) def.unloading_floor = *d.unloading_floor;
        if (d.reload_with_loading_stiffness)
            def.reload =
                *d.reload_with_loading_stiffness ? RockyReload::Loading : RockyReload::Unloading;
        if (d.tangential_stiffness_ratio)
            def.tangential_stiffness_ratio = *d.tangential_stiffness_ratio;
        def.cohesion_energy_density = d.cohesion_energy_density;
        def.tangential = d.rocky_tangential ? TangentialLaw::RockySliding : TangentialLaw::Mindlin;
        if (d.dynamic_friction) def.dynamic_friction = *d.dynamic_friction;
        def.adhesion = d.adhesion == AdhesionKind::Constant ? RockyAdhesion::Constant
                       : d.adhesion == AdhesionKind::Linear ? RockyAdhesion::Linear
                                                            : RockyAdhesion::None;
        def.adhesion_distance = d.adhesion_distance;
        def.adhesion_force_fraction = d.adhesion_force_fraction;
        def.adhesion_stiffness_ratio = d.adhesion_stiffness_ratio;
        def.adhesion_gravity = norm(scene.gravity);  // 6.13: f_a = 1 is the particle's weight
        def.surface_energy = d.surface_energy;
        const std::uint16_t a = material_index(built.material_names, d.material_a);
        const std::uint16_t b = material_index(built.material_names, d.material_b);
        defs[a * nm + b] = def;
        defs[b * nm + a] = def;
        defined[a * nm + b] = defined[b * nm + a] = 1;
    }
    system.table = InteractionTable(system.materials, defs);
    // Bonded particles (force-laws.md 6.5): the engine store stays disabled
    // unless some pair has a bond block.
    std::vector<BondParams> bond_params(nm * nm);
    bool any_bond = false;
    for (const InteractionDefScene& d : scene.interactions) {
        if (!d.bond) continue;
        any_bond = true;
        BondParams b;
        b.enabled = true;
        b.radius_ratio = d.bond->radius_ratio;
        b.contact_radius_ratio = d.bond->contact_radius_ratio;
        b.normal_stiffness = d.bond->normal_stiffness;
        b.shear_stiffness = d.bond->shear_stiffness;
        b.normal_strength = d.bond->normal_strength;
        b.shear_strength = d.bond->shear_strength;
        b.formation_time = d.bond->formation_time;
        const std::uint16_t a = material_index(built.material_names, d.material_a);
        const std::uint16_t c = material_index(built.material_names, d.material_b);
        bond_params[a * nm + c] = bond_params[c * nm + a] = b;
    }
    if (any_bond) system.bonds.configure(nm, std::move(bond_params));
    system.gravity = scene.gravity;
    system.domain = Domain{scene.domain_min, scene.domain_max};
    system.neighbor.sort_every = scene.sort_every;

    std::vector<std::uint16_t> wall_materials;
    for (const WallDef& w : scene.walls) {
        Wall wall;
        switch (w.kind) {
            case WallKind::Plane:
                wall = Wall::plane(w.name, w.point, unit_or_zero(w.normal));
                break;
            case WallKind::Box:
                wall = Wall::box(w.name, w.min, w.max);
                break;
            case WallKind::Cylinder:
                wall = Wall::cylinder(w.name, w.center, unit_or_zero(w.axis), w.radius, w.length,
                                      w.caps);
                break;
            case WallKind::Mesh:
                wall = build_mesh_wall(w, built);
                break;
        }
        wall.material = material_index(built.material_names, w.material);
        if (w.wear) {
            WearSettings ws;
            ws.archard_constant = w.wear->archard_constant;
            ws.normal_energy = w.wear->normal_energy == NormalEnergyDef::AllSteps
                                   ? NormalEnergyRule::AllSteps
                                   : NormalEnergyRule::LoadingOnly;
            ws.deform = w.wear->deform;
            ws.deform_scale = w.wear->deform_scale;
            ws.deform_interval = w.wear->deform_interval;
            ws.ranking = w.wear->rank_by == WearRankingDef::ArchardDepth ? WearRanking::ArchardDepth
                         : w.wear->rank_by == WearRankingDef::NormalEnergy
                             ? WearRanking::NormalEnergy
                             : WearRanking::TangentialEnergy;
            ws.region_fraction = w.wear->region_fraction;
            ws.region_count = w.wear->regions;
            wall.enable_wear(ws);
        }
        if (w.motion.constant()) {
            wall.motion.velocity = w.motion.velocity;
            wall.motion.angular_velocity =
                w.motion.rotation_speed * unit_or_zero(w.motion.rotation_axis);
            wall.motion.rotation_point = w.motion.rotation_point;
        } else {
            wall.profile = to_engine(w.motion, wall.origin0);
            if (w.motion.reverse_at_force) {
                wall.reverse_at_force = *w.motion.reverse_at_force;
                wall.reverse_velocity = w.motion.velocity;
                wall.reverse_after = w.motion.start;
            }
        }
        wall.set_conveyor_velocity(w.conveyor_velocity);
        wall.set_time(0.0);
        wall.rotation_at_rebuild = wall.rotation;
        wall.origin_at_rebuild = wall.origin;
        system.walls.push_back(wall);
        if (std::find(wall_materials.begin(), wall_materials.end(), wall.material) ==
            wall_materials.end())
            wall_materials.push_back(wall.material);
    }

    // Heat conduction (force-laws.md 6.6): on before the sources add
    // particles, so each gets its source's temperature.
    if (scene.heat) {
        HeatConduction heat;
        heat.model = scene.heat->model == HeatModelKind::Chaudhuri ? HeatModel::Chaudhuri
                                                                   : HeatModel::RockyLinear;
        heat.radius_rule = scene.heat->contact_radius == HeatRadiusKind::Harmonic
                               ? HeatContactRadius::Harmonic
                               : HeatContactRadius::GeometricMean;
        for (const MaterialDef& m : scene.materials) {
            heat.conductivity.push_back(m.thermal_conductivity.value_or(0.0));
            heat.specific_heat.push_back(m.specific_heat.value_or(0.0));
        }
        for (const WallDef& w : scene.walls)
            heat.wall_temperature.push_back(w.temperature.value_or(HeatConduction::adiabatic()));
        enable_heat(system, std::move(heat), scene.heat->initial_temperature);
    }
    const double initial_temperature = scene.heat ? scene.heat->initial_temperature : 0.0;

    // Particle sources, in file order, each with its own random stream so
    // adding a source does not reshuffle the others.
    std::vector<SpeciesExtent> species;
    for (std::size_t k = 0; k < scene.particles.size(); ++k) {
        const ParticleSourceDef& s = scene.particles[k];
        const std::uint16_t mat = material_index(built.material_names, s.material);
        const std::uint64_t seed = scene.seed * 0x9E3779B97F4A7C15ULL + k;
        const std::size_t first = system.particles.size();
        if (s.kind != SourceKind::File) {
            // A region reaching outside the domain would lose its particles at
            // the first neighbour rebuild, silently: refuse it here.
            Vec3 lo, hi;
            to_engine(s.region).bounds(lo, hi);
            for (int a = 0; a < 3; ++a)
                if (lo[a] < scene.domain_min[a] || hi[a] > scene.domain_max[a]) {
                    SourceLocation where = s.where;
                    where.key_path +=
                        s.kind == SourceKind::Fill ? ".fill.region" : ".stream.region";
                    const char* axis_name[3] = {"x", "y", "z"};
                    throw BuildError(where, std::string("the region spans ") + axis_name[a] +
                                                " from " + std::to_string(lo[a]) + " to " +
                                                std::to_string(hi[a]) + " m, outside the domain (" +
                                                std::to_string(scene.domain_min[a]) + " to " +
                                                std::to_string(scene.domain_max[a]) +
                                                " m); particles there would be removed at once");
                }
        }
        switch (s.kind) {
            case SourceKind::Fill: {
                FillRequest req = placement_request<FillRequest>(s, mat);
                req.temperature = s.temperature.value_or(initial_temperature);
                req.count = s.count;
                req.solid_fraction = s.solid_fraction;
                Rng rng(seed);
                try {
                    fill_region(system, req, rng);
                } catch (const std::runtime_error& e) {
                    SourceLocation where = s.where;
                    where.key_path += ".fill";
                    throw BuildError(where, e.what());
                }
                break;
            }
            case SourceKind::Stream: {
                StreamRequest req = placement_request<StreamRequest>(s, mat);
                req.temperature = s.temperature.value_or(initial_temperature);
                req.mass_rate = s.mass_rate;
                req.start = s.start;
                req.stop = s.stop;
                built.streams.push_back(std::make_shared<StreamInserter>(req, seed));
                break;
            }
            case SourceKind::File: {
                read_particle_csv(s.file, system, built.material_names, mat, s.where,
                                  s.temperature.value_or(initial_temperature));
                // A particle file may name materials of its own: every pair
                // they can form must be defined (the loader checked the rest).
                std::vector<char> seen(nm, 0);
                for (std::size_t p = first; p < system.particles.size(); ++p)
                    seen[system.particles.material[p]] = 1;
                for (std::size_t m = 0; m < nm; ++m) {
                    if (!seen[m]) continue;
                    auto require = [&](std::size_t other, const char* what) {
                        if (defined[m * nm + other]) return;
                        throw BuildError(s.where, "particle file '" + s.file + "' uses material '" +
                                                      built.material_names[m] +
                                                      "', which has no interaction with " + what +
                                                      " '" + built.material_names[other] +
                                                      "'; add it under interactions");
                    };
                    for (const ParticleSourceDef& other : scene.particles)
                        require(material_index(built.material_names, other.material),
                                "particle material");
                    for (std::uint16_t w : wall_materials) require(w, "wall material");
                    for (std::size_t o = 0; o < nm; ++o)
                        if (seen[o]) require(o, "particle material");
                    // ... and with heat on, conduct (the loader checked the source's own material).
                    const MaterialDef& md = scene.materials[m];
                    if (scene.heat && (!md.thermal_conductivity || !md.specific_heat))
                        throw BuildError(
                            s.where, "particle file '" + s.file + "' uses material '" + md.name +
                                         "', which has no " +
                                         (md.thermal_conductivity ? "specific_heat"
                                                                  : "thermal_conductivity") +
                                         ", needed by heat conduction");
                }
                break;
            }
        }
        for (std::size_t p = first; p < system.particles.size(); ++p)
            if (!(system.particles.mass[p] > 0.0) ||
                !std::isfinite(system.particles.inv_inertia[p]))
                throw BuildError(
                    s.where, "a particle of radius " + std::to_string(system.particles.radius[p]) +
                                 " m has no representable mass or inertia; radii must be physical");
        if (s.kind != SourceKind::File || system.particles.size() > first)
            species.push_back(SpeciesExtent{mat, smallest_radius(s, system, first)});
    }
    // File sources may carry several materials: one species per material seen.
    for (std::size_t p = 0; p < system.particles.size(); ++p) {
        const std::uint16_t m = system.particles.material[p];
        auto it = std::find_if(species.begin(), species.end(),
                               [&](const SpeciesExtent& e) { return e.material == m; });
        if (it == species.end())
            species.push_back(SpeciesExtent{m, system.particles.radius[p]});
        else
            it->min_radius = std::min(it->min_radius, system.particles.radius[p]);
    }
    // A bond joins two particles (force-laws.md 6.5: particle-particle only):
    // a bond block on a pair whose material no particle source uses (a wall
    // material) would never act, so it is refused rather than ignored.
    for (const InteractionDefScene& d : scene.interactions) {
        if (!d.bond) continue;
        for (const std::string& name : {d.material_a, d.material_b}) {
            const std::uint16_t m = material_index(built.material_names, name);
            if (std::none_of(species.begin(), species.end(),
                             [&](const SpeciesExtent& e) { return e.material == m; }))
                throw BuildError(d.where,
                                 "bond: no particle has material '" + name +
                                     "' (bonds join particles only, never a particle and a wall; "
                                     "remove the bond block or give particles that material)");
        }
    }
    if (!built.streams.empty()) {
        auto streams = built.streams;
        system.before_step = [streams](System& s) {
            for (const auto& stream : streams) (*stream)(s);
        };
    }

    double r_min = std::numeric_limits<double>::infinity();
    for (const SpeciesExtent& e : species) r_min = std::min(r_min, e.min_radius);
    system.neighbor.skin = scene.skin.value_or(0.5 * r_min);

    built.estimate =
        estimate_time_step(system.materials, system.table, species, wall_materials, impact_speed);
    if (system.bonds.enabled()) {
        // A bond is a spring too: its half period (bonds.hpp bond_period, the
        // smallest species sphere) counts like a contact time in the rules of
        // timestep.hpp.
        for (const SpeciesExtent& sa : species)
            for (const SpeciesExtent& sb : species) {
                const BondParams& b = system.bonds.params(sa.material, sb.material);
                if (!b.enabled) continue;
                const double r = std::min(sa.min_radius, sb.min_radius);
                auto mass = [](const SpeciesExtent& e, const std::vector<Material>& mats) {
                    return mats[e.material].density * (4.0 / 3.0) * std::numbers::pi *
                           e.min_radius * e.min_radius * e.min_radius;
                };
                const double period = bond_period(
                    b, std::min(mass(sa, system.materials), mass(sb, system.materials)), r);
                if (!(period < built.estimate.contact_time)) continue;
                built.estimate.contact_time = period;
                built.estimate.contact_pair = built.material_names[sa.material] + "-" +
                                              built.material_names[sb.material] + " (bond)";
            }
        built.estimate.recommended =
            std::min(kRecommendedRayleighFraction * built.estimate.rayleigh,
                     built.estimate.contact_time / kRecommendedContactDivisor);
        built.estimate.limit = std::min(kLimitRayleighFraction * built.estimate.rayleigh,
                                        built.estimate.contact_time / kLimitContactDivisor);
    }
    built.dt_auto = !scene.dt.has_value();
    if (scene.dt) {
        system.dt = *scene.dt;
        if (system.dt > built.estimate.limit && !options.allow_large_dt) {
            std::ostringstream msg;
            msg << "dt = " << system.dt << " s is above the stable limit " << built.estimate.limit
                << " s (the smaller of the Rayleigh time " << built.estimate.rayleigh
                << " s and 1/10 of the shortest contact time " << built.estimate.contact_time
                << " s, " << built.estimate.contact_pair << "); use dt: auto ("
                << built.estimate.recommended
                << " s) or a smaller value, or pass --allow-large-dt if you know what you are "
                   "doing";
            SourceLocation where = scene.dt_where;
            if (where.file.empty()) where.file = scene.path;
            if (where.key_path.empty()) where.key_path = "time.dt";
            throw BuildError(where, msg.str());
        }
    } else {
        system.dt = built.estimate.recommended;
    }
    add_bodies(scene, built, sim);
    system.energy_audit = scene.output.energy_audit;
    system.initialize();
    sim.initialize();
    return built;
}

}  // namespace grist::scene
