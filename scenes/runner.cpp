// The run loop behind `grist run` and the dry run behind `grist check`.
// Outputs are written atomically; SIGINT/SIGTERM stop the loop at the end of
// the current step and leave a valid, clearly marked ("interrupted") set of
// files; a non-finite particle state stops the run with its id, step and time.
#include "runner.hpp"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "bond_output.hpp"
#include "build_system.hpp"
#include "factories.hpp"
#include "mesh_output.hpp"
#include "output.hpp"
#include "scene_loader.hpp"

#ifndef GRIST_VERSION
#define GRIST_VERSION "0.0.0"
#endif

namespace grist::scene {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
    g_stop_signal = sig;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string format_seconds(double s) {
    char buf[64];
    if (s < 10)
        std::snprintf(buf, sizeof buf, "%.2g s", s);
    else if (s < 120)
        std::snprintf(buf, sizeof buf, "%.0f s", s);
    else if (s < 7200)
        std::snprintf(buf, sizeof buf, "%.1f min", s / 60.0);
    else
        std::snprintf(buf, sizeof buf, "%.1f h", s / 3600.0);
    return buf;
}

// Wall names become walls.csv column names and material names are written
// into final_particles.csv: a comma, quote or line break in either would
// corrupt those files, so such a scene is refused before anything runs.
void check_output_names(const Scene& scene) {
    std::vector<Diagnostic> problems;
    auto check = [&](const std::string& name, const SourceLocation& where, const char* what) {
        if (name.find_first_of(",\"\r\n") == std::string::npos) return;
        SourceLocation at = where;
        at.key_path += ".name";
        problems.push_back(
            {at, std::string(what) + " name '" + name +
                     "' cannot contain commas, quotes or line breaks (it is written into "
                     "CSV outputs)"});
    };
    for (const WallDef& w : scene.walls) {
        check(w.name, w.where, "wall");
        // Mesh walls also name files (geometry/NAME_NNNNNN.vtp).
        if (w.kind == WallKind::Mesh && w.name.find_first_of("/\\") != std::string::npos) {
            SourceLocation at = w.where;
            at.key_path += ".name";
            problems.push_back(
                {at, "mesh wall name '" + w.name +
                         "' cannot contain / or \\ (it names the wall's files in geometry/)"});
        }
    }
    // Plot files must not collide with each other or with kinetic_energy.png.
    std::vector<std::string> plot_files{"kinetic_energy.png"};
    for (const PlotDef& p : scene.output.plots) {
        if (std::find(plot_files.begin(), plot_files.end(), p.file) != plot_files.end()) {
            SourceLocation at = p.where;
            at.key_path += ".file";
            problems.push_back(
                {at, "plot file '" + p.file + "' is already written by " +
                         (p.file == "kinetic_energy.png" ? std::string("the kinetic energy plot")
                                                         : std::string("another plot"))});
        }
        plot_files.push_back(p.file);
    }
    for (const MaterialDef& m : scene.materials) check(m.name, m.where, "material");
    if (!problems.empty()) throw SceneError(std::move(problems));
}

const std::vector<std::string> kEnergyColumns = {
    "energy_gravity_work", "energy_wall_work", "energy_exchanged",        "energy_delta_kinetic",
    "energy_delta_stored", "energy_stored",    "energy_damping",          "energy_friction",
    "energy_plastic",      "energy_rolling",   "energy_bond_breakage",    "energy_spring_loss",
    "energy_dissipated",   "energy_residual",  "energy_relative_residual"};

const std::vector<std::string> kSeriesColumns = {"time", "particles", "kinetic_energy", "contacts",
                                                 "max_overlap_over_radius"};

// series.csv: the columns above, the bond counts in scenes with bonds and
// the particles' temperatures with heat on.
std::vector<std::string> series_columns(const System& dem) {
    std::vector<std::string> columns = kSeriesColumns;
    if (dem.bonds.enabled()) columns.insert(columns.end(), {"bonds_intact", "bonds_broken"});
    if (dem.heat)
        for (const char* c : {"mean_temperature", "min_temperature", "max_temperature"})
            columns.push_back(c);
    if (dem.energy_audit)
        columns.insert(columns.end(), kEnergyColumns.begin(), kEnergyColumns.end());
    return columns;
}

// The energy audit's terms (engine/energy_audit.hpp), in the order of
// kEnergyColumns: series.csv columns and summary.json's energy_audit object.
std::vector<double> energy_terms(const EnergyAudit& a) {
    return {
        a.gravity_work,  a.wall_work,   a.exchanged,    a.delta_kinetic(), a.delta_stored(),
        a.stored,        a.damping,     a.friction,     a.plastic,         a.rolling,
        a.bond_breakage, a.spring_loss, a.dissipated(), a.residual(),      a.relative_residual()};
}

struct TemperatureStats {
    double mean = 0.0, min = 0.0, max = 0.0;  // K; all 0 while there are no particles
};
TemperatureStats temperature_stats(const ParticleStore& p) {
    TemperatureStats t;
    if (!p.thermal || p.temperature.empty()) return t;
    double sum = 0.0;
    t.min = t.max = p.temperature[0];
    for (double v : p.temperature) {
        sum += v;
        t.min = std::min(t.min, v);
        t.max = std::max(t.max, v);
    }
    t.mean = sum / static_cast<double>(p.temperature.size());
    return t;
}

// Walls that move (prescribed motion or a Bullet body) also get their
// origin's position and velocity in walls.csv.
bool wall_moves(const Wall& w) {
    return w.externally_driven || w.profile.moving() || w.motion.moving();
}

std::vector<std::string> wall_csv_columns(const System& dem) {
    std::vector<std::string> columns{"time"};
    for (const Wall& w : dem.walls) {
        for (const char* c : {"_fx", "_fy", "_fz", "_tx", "_ty", "_tz"})
            columns.push_back(w.name + c);
        if (wall_moves(w))
            for (const char* c : {"_x", "_y", "_z", "_vx", "_vy", "_vz"})
                columns.push_back(w.name + c);
        if (dem.heat && dem.heat->wall_fixed(static_cast<std::size_t>(&w - dem.walls.data())))
            columns.push_back(w.name + "_heat_flow");
    }
    return columns;
}

bool has_column(const std::vector<std::string>& columns, const std::string& c) {
    return std::find(columns.begin(), columns.end(), c) != columns.end();
}

// Which CSV a plot reads: the first of series.csv and walls.csv holding all
// its columns; throws a located BuildError when neither does.
std::string plot_source(const PlotDef& plot, const System& dem) {
    const std::vector<std::string> walls = wall_csv_columns(dem);
    const std::vector<std::string> series = series_columns(dem);
    for (const auto& [file, columns] :
         {std::pair{"series.csv", series}, std::pair{"walls.csv", walls}}) {
        bool all = has_column(columns, plot.x);
        for (const std::string& y : plot.y) all = all && has_column(columns, y);
        for (const std::string& x : plot.x_each) all = all && has_column(columns, x);
        if (all) return file;
    }
    std::string missing;
    for (const std::string& c : plot.y)
        if (!has_column(series, c) && !has_column(walls, c)) missing += " '" + c + "'";
    if (!has_column(series, plot.x) && !has_column(walls, plot.x)) missing += " '" + plot.x + "'";
    for (std::size_t k = 1; k < plot.x_each.size(); ++k)
        if (!has_column(series, plot.x_each[k]) && !has_column(walls, plot.x_each[k]))
            missing += " '" + plot.x_each[k] + "'";
    std::string known;
    for (const std::string& c : walls) known += " " + c;
    throw BuildError(
        plot.where,
        missing.empty()
            ? "x and y columns must all be in the same file (series.csv or walls.csv)"
            : "no column" + missing + " in series.csv or walls.csv; walls.csv has:" + known);
}

// Loads, validates and builds; prints every problem and returns false on
// failure.
bool prepare(const std::string& scene_path, const RunOptions& options, Scene& scene,
             coupling::Simulation& sim, BuiltScene& built) {
    try {
        scene = load_scene(scene_path, options.overrides);
        check_output_names(scene);
        built = build_simulation(scene, sim, BuildOptions{options.allow_large_dt});
        for (const PlotDef& plot : scene.output.plots) plot_source(plot, sim.dem);
    } catch (const SceneError& e) {
        std::cerr << e.what();
        if (!std::string(e.what()).ends_with("\n")) std::cerr << "\n";
        std::cerr << "grist: " << e.diagnostics.size() << " problem(s) in " << scene_path
                  << "; nothing was run\n";
        return false;
    } catch (const BuildError& e) {
        std::cerr << e.what() << "\ngrist: cannot set up " << scene_path << "; nothing was run\n";
        return false;
    }
    return true;
}

void print_time_step_report(const Scene& scene, const coupling::Simulation& sim,
                            const BuiltScene& built) {
    const TimeStepEstimate& e = built.estimate;
    const System& s = sim.dem;
    std::printf("scene          %s (%s)\n", scene.name.c_str(), scene.path.c_str());
    std::printf("particles      %zu at start", s.particles.size());
    if (!built.streams.empty()) std::printf(" (+ %zu stream source(s))", built.streams.size());
    std::printf("\nwalls          %zu\n", s.walls.size());
    std::printf("Rayleigh time  %.4g s\n", e.rayleigh);
    // Each law's own contact time (timestep.hpp): Hertz-type laws at the
    // scene's impact speed, linear and hysteretic springs from their
    // stiffness, a bond from its half period.
    std::printf("contact time   %.4g s (shortest pair %s; Hertz-type laws at a %.3g m/s impact)\n",
                e.contact_time, e.contact_pair.c_str(), e.impact_speed);
    std::printf("dt             %.4g s (%s) = %.3f x Rayleigh, 1/%.1f of the contact time\n", s.dt,
                built.dt_auto ? "auto" : "given", s.dt / e.rayleigh, e.contact_time / s.dt);
    std::printf("dt limit       %.4g s (recommended %.4g s)\n", e.limit, e.recommended);
    std::printf("skin           %.4g m\n", s.neighbor.skin);
    for (const std::string& note : built.mesh_notes)
        std::printf("mesh           %s\n", note.c_str());
    if (s.heat) {
        std::size_t fixed = 0;
        for (std::size_t k = 0; k < s.walls.size(); ++k) fixed += s.heat->wall_fixed(k);
        std::printf(
            "heat           %s model, %s contact radius, %zu wall(s) at a fixed temperature\n",
            s.heat->model == HeatModel::Chaudhuri ? "chaudhuri" : "rocky_linear",
            s.heat->radius_rule == HeatContactRadius::Harmonic ? "harmonic" : "geometric_mean",
            fixed);
    }
}

// Also removes the temporary files a killed run (SIGKILL, power loss) may
// have left next to them.
void remove_previous_outputs(const fs::path& dir, const std::vector<PlotDef>& plots) {
    std::error_code ec;
    for (const PlotDef& p : plots)
        for (const char* suffix : {"", ".tmp", ".tmp.gp", ".tmp.log"})
            fs::remove(dir / (p.file + suffix), ec);
    for (const std::string name :
         {"summary.json", "particles.pvd", "geometry.pvd", "bonds.pvd", "series.csv", "walls.csv",
          "kinetic_energy.png", "final_particles.csv", "wear_summary.csv"})
        for (const char* suffix : {"", ".tmp"}) fs::remove(dir / (name + suffix), ec);
    for (const char* name : {"kinetic_energy.png.tmp.gp", "kinetic_energy.png.tmp.log"})
        fs::remove(dir / name, ec);
    fs::remove_all(dir / "particles", ec);
    fs::remove_all(dir / "geometry", ec);
    fs::remove_all(dir / "bonds", ec);
}

std::string nonfinite_message(const NonFiniteReport& r) {
    std::ostringstream msg;
    msg << "non-finite " << r.field << " of particle id " << r.id << " at step " << r.step
        << " (t = " << r.time << " s); ";
    if (r.field == "temperature")
        msg << "the explicit temperature update diverged: dt sum(h)/(m c_p) went above 2 (use a "
               "smaller dt or a "
               "larger specific_heat), or a particle material conducts with no specific heat";
    else
        msg << "the time step may be too large for the contact stiffness, or two particles started "
               "overlapping "
               "deeply";
    return msg.str();
}

// Steps needed to cover `duration`; 0 when the count is not representable
// (a time step so small that the run could never finish).
std::uint64_t step_count_for(double duration, double dt) {
    const double steps = std::ceil(duration / dt - 1e-9);
    if (!(steps < 9.0e18)) return 0;
    return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(steps));
}

}  // namespace

int check_scene(const std::string& scene_path, const RunOptions& options) {
    Scene scene;
    coupling::Simulation sim;
    BuiltScene built;
    if (!prepare(scene_path, options, scene, sim, built)) return kExitBadInput;
    if (options.threads > 0) omp_set_num_threads(options.threads);
    print_time_step_report(scene, sim, built);
    const double steps = std::ceil(scene.duration / sim.dem.dt - 1e-9);
    // Cost: time a short trial of the real scene.
    const int trial_steps = 50;
    int trial = 0;
    const std::size_t n0 = sim.dem.particles.size();
    const auto t0 = Clock::now();
    double particle_steps = 0;
    bool finite = true;
    while (trial < trial_steps && finite) {
        particle_steps += static_cast<double>(sim.dem.particles.size());
        try {
            finite = sim.step();
        } catch (const std::exception& e) {
            std::fflush(stdout);
            std::cerr << "grist: error: the trial run failed: step " << trial + 1
                      << " failed: " << e.what() << "\n";
            return kExitFailure;
        }
        ++trial;
    }
    const double elapsed = seconds_since(t0);
    const double per_step = elapsed / trial;
    std::printf("steps          %.0f over %.4g s simulated\n", steps, scene.duration);
    if (!built.streams.empty()) {
        // Streams grow the system: estimate how many particles they add (mean
        // particle mass from 1000 draws of each size distribution).
        double added = 0.0, added_steps = 0.0;
        for (const auto& stream : built.streams) {
            const StreamRequest& req = stream->request();
            Rng rng(12345);
            double mean_volume = 0.0;
            for (int k = 0; k < 1000; ++k) {
                const double r = req.size.sample(rng);
                mean_volume += (4.0 / 3.0) * 3.141592653589793 * r * r * r / 1000.0;
            }
            const double mass = sim.dem.materials[req.material].density * mean_volume;
            const double t_on = std::max(0.0, std::min(req.stop, scene.duration) - req.start);
            const double count = req.mass_rate * t_on / mass;
            added += count;
            // Inserted linearly over t_on, then present until the end.
            added_steps +=
                count *
                (0.5 * t_on + std::max(0.0, scene.duration - std::min(req.stop, scene.duration))) /
                sim.dem.dt;
        }
        const double rate =
            5.0e6 * omp_get_max_threads();  // dense-bed rate per core, docs/performance.md
        std::printf(
            "streams        add about %.0f particles: about %.3g particle-steps more, %s at %.3g "
            "particle-steps/s\n",
            added, added_steps, format_seconds(added_steps / rate).c_str(), rate);
    }
    std::printf(
        "cost           %.3g particle-steps at start; a %d-step trial ran at %.3g particle-steps/s "
        "on %d thread(s): about %s for the run\n",
        steps * static_cast<double>(n0), trial, particle_steps / std::max(elapsed, 1e-12),
        omp_get_max_threads(), format_seconds(per_step * steps).c_str());
    if (!finite) {
        std::fflush(stdout);
        std::cerr << "grist: error: the trial run failed: "
                  << nonfinite_message(*sim.dem.nonfinite())
                  << "\ngrist: `grist run` would stop there too\n";
        return kExitFailure;
    }
    std::printf("scene is valid\n");
    return kExitOk;
}

int run_scene(const std::string& scene_path, const RunOptions& options) {
    Scene scene;
    coupling::Simulation sim;
    BuiltScene built;
    if (options.threads > 0) omp_set_num_threads(options.threads);
    const auto setup_start = Clock::now();
    if (!prepare(scene_path, options, scene, sim, built)) return kExitBadInput;
    System& dem = sim.dem;
    dem.simd_kernels = !options.no_simd;
    dem.adaptive_threads = !options.fixed_threads;
    const double duration = scene.duration;
    const std::uint64_t total_steps = step_count_for(duration, dem.dt);
    if (total_steps == 0) {
        std::cerr << "grist: " << scene_path << ": duration " << duration << " s at dt = " << dem.dt
                  << " s needs more than 9e18 steps; nothing was run\n";
        return kExitBadInput;
    }

    const fs::path out = options.out_dir.empty() ? fs::path("out") / fs::path(scene_path).stem()
                                                 : fs::path(options.out_dir);
    try {
        fs::create_directories(out / "particles");
    } catch (const std::exception& e) {
        std::cerr << "grist: cannot create output folder " << out << ": " << e.what() << "\n";
        return kExitFailure;
    }
    remove_previous_outputs(out, scene.output.plots);
    fs::create_directories(out / "particles");

    const int threads = omp_get_max_threads();
    const double frame_every = scene.output.every;
    const double log_every = scene.output.log_every > 0 ? scene.output.log_every : duration / 200.0;

    output::JsonObject running;
    running.set("status", std::string("running"));
    running.set("scene", scene.path);
    output::write_json(out / "summary.json", running);

    output::PvdSeries pvd(out / "particles.pvd");
    output::TimeSeriesCsv series(out / "series.csv", series_columns(dem));
    std::vector<std::uint8_t> moving_walls;
    for (const Wall& w : dem.walls) moving_walls.push_back(wall_moves(w));
    output::TimeSeriesCsv wall_series(out / "walls.csv", wall_csv_columns(dem));
    bool any_mesh = false;
    for (const Wall& w : dem.walls) any_mesh |= w.kind == geometry::PrimitiveKind::Mesh;
    std::optional<output::PvdSeries> geometry_pvd;
    if (any_mesh) {
        fs::create_directories(out / "geometry");
        geometry_pvd.emplace(out / "geometry.pvd");
    }
    std::optional<output::PvdSeries> bonds_pvd;
    if (dem.bonds.enabled()) {
        fs::create_directories(out / "bonds");
        bonds_pvd.emplace(out / "bonds.pvd");
    }

    int frame = 0;
    double last_frame_time = -1.0;
    auto write_frame = [&]() {
        char name[64];
        std::snprintf(name, sizeof name, "particles/particles_%06d.vtp", frame++);
        output::write_particles_vtp(out / name, dem.particles, dem.time);
        pvd.add(dem.time, name);
        if (geometry_pvd) {
            // One file per mesh wall; ParaView shows each "part" as its own block.
            int part = 0;
            for (const Wall& w : dem.walls) {
                if (w.kind != geometry::PrimitiveKind::Mesh) continue;
                char number[32];
                std::snprintf(number, sizeof number, "_%06d.vtp", frame - 1);
                const std::string file = "geometry/" + w.name + number;
                output::write_mesh_vtp(out / file, w, dem.time);
                geometry_pvd->add(dem.time, file, part++);
            }
        }
        if (bonds_pvd) {
            std::snprintf(name, sizeof name, "bonds/bonds_%06d.vtp", frame - 1);
            output::write_bonds_vtp(out / name, dem.bonds, dem.particles, dem.time);
            bonds_pvd->add(dem.time, name);
        }
        last_frame_time = dem.time;
    };
    double last_log_time = -1.0;
    auto log_row = [&]() {
        last_log_time = dem.time;
        std::vector<double> values{
            dem.time, static_cast<double>(dem.particles.size()), dem.kinetic_energy(),
            static_cast<double>(dem.active_pair_contacts() + dem.active_wall_contacts()),
            dem.current_max_overlap_ratio()};
        if (dem.bonds.enabled())
            values.insert(values.end(), {static_cast<double>(dem.bonds.size()),
                                         static_cast<double>(dem.bonds.broken_count())});
        if (dem.heat) {
            const TemperatureStats t = temperature_stats(dem.particles);
            values.insert(values.end(), {t.mean, t.min, t.max});
        }
        if (dem.energy_audit) {
            const std::vector<double> e = energy_terms(dem.energy());
            values.insert(values.end(), e.begin(), e.end());
        }
        series.add_row(values);
        std::vector<double> row{dem.time};
        for (std::size_t k = 0; k < dem.walls.size(); ++k) {
            const Wall& w = dem.walls[k];
            for (double v : {w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z})
                row.push_back(v);
            if (moving_walls[k])
                for (double v : {w.origin.x, w.origin.y, w.origin.z, w.velocity_now.x,
                                 w.velocity_now.y, w.velocity_now.z})
                    row.push_back(v);
            if (dem.heat && dem.heat->wall_fixed(k))
                row.push_back(k < dem.heat->wall_heat_flow().size() ? dem.heat->wall_heat_flow()[k]
                                                                    : 0.0);
        }
        wall_series.add_row(row);
    };

    g_stop_signal = 0;
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    const bool tty = !options.quiet && isatty(fileno(stderr));
    std::string failure;
    try {
        write_frame();
        log_row();
        series.flush();
        wall_series.flush();
    } catch (const std::exception& e) {
        std::cerr << "grist: cannot write outputs in " << out << ": " << e.what() << "\n";
        return kExitFailure;
    }
    const double setup_seconds = seconds_since(setup_start);

    // The loop's time is its wall time less the outputs and progress reports
    // written in it. The clock is read around those and every check_every
    // steps for the progress report, not around each step. Three clock reads a
    // step were half of a two-particle step's own cost. check_every adapts so
    // that the reads are about a millisecond apart.
    double output_seconds = 0.0, particle_steps = 0.0;
    double next_log = log_every, next_frame = frame_every > 0 ? frame_every : 1e300;
    const auto wall_start = Clock::now();
    auto last_report = wall_start;
    auto last_flush = wall_start;
    auto last_check = wall_start;
    std::uint64_t check_every = 1, since_check = 0;
    std::uint64_t done = 0;
    const double eps = 1e-9 * dem.dt;
    try {
        for (; done < total_steps && !g_stop_signal; ++done) {
            const std::size_t n = dem.particles.size();
            bool ok = false;
            try {
                ok = sim.step();
            } catch (const std::exception& e) {
                failure = "step " + std::to_string(done + 1) + " failed: " + e.what();
                ++done;
                break;
            }
            particle_steps += static_cast<double>(n);
            if (!ok) {
                failure = nonfinite_message(*dem.nonfinite());
                ++done;
                break;
            }
            const bool log_due = dem.time >= next_log - eps;
            const bool frame_due = dem.time >= next_frame - eps;
            if (log_due || frame_due) {
                const auto t0 = Clock::now();
                if (log_due) {
                    log_row();
                    next_log += log_every;
                    if (std::chrono::duration<double>(t0 - last_flush).count() > 1.0) {
                        series.flush();
                        wall_series.flush();
                        last_flush = Clock::now();
                    }
                }
                if (frame_due) {
                    write_frame();
                    next_frame += frame_every;
                }
                output_seconds += seconds_since(t0);
            }
            if (++since_check < check_every) continue;
            since_check = 0;
            const auto now = Clock::now();
            const double gap = std::chrono::duration<double>(now - last_check).count();
            last_check = now;
            if (gap < 1e-3 && check_every < 4096)
                check_every *= 2;
            else if (gap > 4e-3 && check_every > 1)
                check_every /= 2;
            const double since = std::chrono::duration<double>(now - last_report).count();
            if ((tty && since > 0.25) || (!options.quiet && !tty && since > 10.0)) {
                last_report = now;
                const double frac =
                    static_cast<double>(done + 1) / static_cast<double>(total_steps);
                const double elapsed = std::chrono::duration<double>(now - wall_start).count();
                const double eta = elapsed * (1.0 - frac) / std::max(frac, 1e-12);
                const double rate = particle_steps / std::max(elapsed - output_seconds, 1e-12);
                if (tty) {
                    const int width = 30, filled = static_cast<int>(frac * width);
                    std::fprintf(
                        stderr,
                        "\r[%s%s] %5.1f%%  t = %.4g / %.4g s  ETA %s  %.3g particle-steps/s   ",
                        std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(),
                        100.0 * frac, dem.time, duration, format_seconds(eta).c_str(), rate);
                } else {
                    std::fprintf(
                        stderr,
                        "grist: %5.1f%%  t = %.4g / %.4g s  ETA %s  %.3g particle-steps/s\n",
                        100.0 * frac, dem.time, duration, format_seconds(eta).c_str(), rate);
                }
                std::fflush(stderr);
                output_seconds += seconds_since(now);
            }
        }
        const double loop_seconds = std::max(0.0, seconds_since(wall_start) - output_seconds);
        if (tty) std::fprintf(stderr, "\n");
        const std::string status =
            !failure.empty() ? "failed" : (g_stop_signal ? "interrupted" : "completed");
        if (failure.empty()) {
            if (dem.time > last_frame_time) write_frame();
            if (last_log_time < dem.time) log_row();
            output::write_particles_csv(out / "final_particles.csv", dem.particles,
                                        built.material_names);
        }
        series.flush();
        wall_series.flush();
        std::string plot_error;
        bool plotted = false;
        std::vector<std::string> written_plots;
        if (scene.output.plot && failure.empty()) {
            plotted = output::plot_time_series_png(out / "series.csv", out / "kinetic_energy.png",
                                                   scene.name + ": kinetic energy of the particles",
                                                   "time", {"kinetic_energy"}, "kinetic energy (J)",
                                                   &plot_error);
            if (!plotted) std::cerr << "grist: warning: no plot written: " << plot_error << "\n";
            for (const PlotDef& plot : scene.output.plots) {
                std::string y_label = plot.y_label;
                if (y_label.empty())
                    for (const std::string& y : plot.y)
                        y_label += (y_label.empty() ? "" : ", ") + y;
                const std::string title =
                    plot.title.empty() ? scene.name + ": " + plot.file : plot.title;
                std::string x_label = plot.x_label;
                if (x_label.empty())
                    for (const std::string& x :
                         plot.x_each.empty() ? std::vector<std::string>{plot.x} : plot.x_each)
                        if (x_label.find(x) == std::string::npos)
                            x_label += (x_label.empty() ? "" : ", ") + x;
                if (output::plot_time_series_png(out / plot_source(plot, dem), out / plot.file,
                                                 title, plot.x, plot.y, y_label, &plot_error, {},
                                                 plot.x_each, x_label))
                    written_plots.push_back(plot.file);
                else
                    std::cerr << "grist: warning: " << plot.file << " not written: " << plot_error
                              << "\n";
            }
        }

        // Wear of the mesh walls that have it: wear_summary.csv, the "wear"
        // block of summary.json and a table on the console.
        std::vector<output::WallWearSummary> wear;
        for (const Wall& w : dem.walls)
            if (w.wear) {
                wear = output::summarize_wear(dem.walls);
                break;
            }
        if (!wear.empty()) {
            output::write_wear_summary_csv(out / "wear_summary.csv", wear);
            for (const output::WallWearSummary& w : wear)
                if (!std::isfinite(w.totals.worn_volume + w.totals.normal_energy +
                                   w.totals.tangential_energy + w.totals.cumulative_normal_force +
                                   w.totals.cumulative_tangential_force))
                    std::cerr << "grist: warning: wall '" << w.wall
                              << "' has non-finite wear totals (written as null / empty fields)\n";
        }

        output::JsonObject summary;
        summary.set("status", status);
        if (!failure.empty()) summary.set("error", failure);
        summary.set("scene", scene.path);
        summary.set("name", scene.name);
        summary.set("grist_version", std::string(GRIST_VERSION));
        summary.set("steps", static_cast<std::uint64_t>(done));
        summary.set("steps_planned", static_cast<std::uint64_t>(total_steps));
        summary.set("time_simulated", dem.time);
        summary.set("dt", dem.dt);
        summary.set("dt_auto", built.dt_auto);
        summary.set("dt_rayleigh", built.estimate.rayleigh);
        summary.set("contact_time", built.estimate.contact_time);
        summary.set("particles", static_cast<std::uint64_t>(dem.particles.size()));
        summary.set("particles_removed", static_cast<std::uint64_t>(dem.removed_count()));
        if (!built.streams.empty()) {
            std::uint64_t inserted = 0;
            double backlog = 0.0;
            for (const auto& stream : built.streams) {
                inserted += stream->inserted();
                backlog += stream->backlog_mass();
            }
            summary.set("particles_inserted", inserted);
            summary.set("stream_backlog_kg", backlog);
        }
        summary.set("threads", static_cast<std::int64_t>(threads));
        summary.set("team_step_fraction", dem.team_step_fraction());
        summary.set("simd_kernels", dem.simd_kernels && simd_kernels_supported());
        summary.set("wall_seconds", loop_seconds);
        summary.set("setup_seconds", setup_seconds);
        summary.set("total_wall_seconds", seconds_since(setup_start));
        summary.set("particle_steps_per_second", particle_steps / std::max(loop_seconds, 1e-12));
        summary.set("max_overlap_over_radius", dem.max_overlap_ratio());
        summary.set("kinetic_energy_final", dem.kinetic_energy());
        if (dem.energy_audit) {
            // Beside the throughput: the run's own integration error.
            output::JsonObject e;
            const std::vector<double> terms = energy_terms(dem.energy());
            for (std::size_t k = 0; k < terms.size(); ++k)
                e.set(kEnergyColumns[k].substr(std::string("energy_").size()), terms[k]);
            e.set("kinetic_initial", dem.energy().kinetic_initial);
            e.set("kinetic_final", dem.energy().kinetic);
            e.set("stored_initial", dem.energy().stored_initial);
            summary.set("energy_audit", e);
        }
        summary.set("neighbor_rebuilds", static_cast<std::uint64_t>(dem.rebuild_count()));
        summary.set("mesh_candidate_rebuilds",
                    static_cast<std::uint64_t>(dem.mesh_rebuild_count()));
        summary.set("frames", static_cast<std::int64_t>(frame));
        if (!wear.empty()) summary.set("wear", output::wear_summary_json(wear));
        if (dem.bonds.enabled()) {
            summary.set("bonds_formed", dem.bonds.formed_count());
            summary.set("bonds_intact", static_cast<std::uint64_t>(dem.bonds.size()));
            summary.set("bonds_broken", dem.bonds.broken_count());
        }
        if (dem.heat) {
            const HeatConduction& heat = *dem.heat;
            const TemperatureStats t = temperature_stats(dem.particles);
            output::JsonObject h;
            h.set("model", heat.model == HeatModel::Chaudhuri ? "chaudhuri" : "rocky_linear");
            h.set("contact_radius",
                  heat.radius_rule == HeatContactRadius::Harmonic ? "harmonic" : "geometric_mean");
            h.set("mean_temperature_final", t.mean);
            h.set("min_temperature_final", t.min);
            h.set("max_temperature_final", t.max);
            h.set("thermal_step_ratio_max", heat.max_step_ratio());
            output::JsonObject walls;
            for (std::size_t k = 0; k < dem.walls.size(); ++k)
                if (heat.wall_fixed(k))
                    walls.set(dem.walls[k].name,
                              k < heat.wall_heat_flow().size() ? heat.wall_heat_flow()[k] : 0.0);
            h.set("wall_heat_flow_final", walls);
            summary.set("heat", h);
            if (heat.max_step_ratio() > 0.5)
                std::cerr << "grist: warning: dt sum(h)/(m c_p) reached " << heat.max_step_ratio()
                          << "; the explicit temperature update oscillates above 1 and is unstable "
                             "above 2: "
                             "use a smaller dt or a larger specific heat\n";
        }
        output::write_json(out / "summary.json", summary);

        if (!failure.empty()) {
            std::cerr << "grist: error: " << failure << "\n"
                      << "grist: run stopped; partial results in " << out.string()
                      << " (summary.json status \"failed\")\n";
            return kExitFailure;
        }
        if (!options.quiet) {
            std::printf(
                "%s: %llu steps, %zu particles, %.3g particle-steps/s on %d thread(s), loop %.3g "
                "s\n",
                status.c_str(), static_cast<unsigned long long>(done), dem.particles.size(),
                particle_steps / std::max(loop_seconds, 1e-12), threads, loop_seconds);
            std::string extra = geometry_pvd ? ", geometry.pvd (ParaView)" : "";
            if (bonds_pvd) extra += ", bonds.pvd (ParaView)";
            if (plotted) extra += ", kinetic_energy.png";
            for (const std::string& f : written_plots) extra += ", " + f;
            if (!wear.empty()) {
                std::fputs(output::wear_summary_text(wear).c_str(), stdout);
                extra += ", wear_summary.csv";
            }
            std::printf(
                "outputs in %s: particles.pvd (ParaView), series.csv, walls.csv, summary.json%s\n",
                out.string().c_str(), extra.c_str());
        }
        if (g_stop_signal) {
            std::cerr << "grist: interrupted at t = " << dem.time
                      << " s; outputs are valid up to there\n";
            return kExitInterrupted;
        }
    } catch (const std::exception& e) {
        std::cerr << "grist: error while writing outputs in " << out << ": " << e.what() << "\n";
        return kExitFailure;
    }
    return kExitOk;
}

}  // namespace grist::scene
