// The `grist` command line: grist run | check SCENE [options], --help, --version.
#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "library_versions.hpp"
#include "rigid_world.hpp"
#include "runner.hpp"

#ifndef GRIST_VERSION
#define GRIST_VERSION "0.0.0"
#endif

namespace {

const char* kUsage = R"(grist - discrete element simulation of granular materials

usage:
  grist run SCENE.yaml [--out DIR] [--threads N] [--set key.path=value ...]
                       [--allow-large-dt] [--quiet] [--no-simd]
                       [--fixed-threads]
  grist check SCENE.yaml [--threads N] [--set key.path=value ...] [--allow-large-dt]
  grist --help | --version

commands:
  run     validate the scene, simulate it and write outputs to DIR
          (default out/<scene name>): particles.pvd + particles/*.vtp for
          ParaView, series.csv, walls.csv, final_particles.csv,
          kinetic_energy.png and summary.json
  check   validate the scene and print the particle count, Rayleigh and
          Hertz time steps, the chosen dt and the run's estimated cost

options:
  --out DIR           output folder
  --threads N         OpenMP threads (default: all cores, or OMP_NUM_THREADS);
                      results are bitwise identical for any N
  --set KEY=VALUE     override a scene key before validation, e.g.
                      --set time.duration=0.5 --set walls.drum.motion.rotation.speed=2
                      (repeatable; list items by [index] or by name)
  --allow-large-dt    accept an explicit time.dt above the stable limit
  --quiet             no progress output
  --no-simd           run the scalar contact kernels even where the CPU has
                      AVX-512 (same results to the last bit, slower)
  --fixed-threads     run every step on all --threads threads, even while one
                      thread is faster because another process shares the
                      cores (by default Grist times both and takes the faster;
                      same results to the last bit either way)
  -h, --help          this text
  --version           version of grist and of the libraries it uses

exit status: 0 success, 1 run failed, 2 bad scene or command line, 130 interrupted
documentation: README.md, docs/scene-format.md, docs/outputs.md
)";

int usage_error(const std::string& message) {
    std::cerr << "grist: " << message << "\n(run 'grist --help' for usage)\n";
    return grist::scene::kExitBadInput;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t prev = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t cur = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
            prev = cur;
        }
    }
    return row[b.size()];
}

}  // namespace

// How long idle OpenMP threads spin before they sleep. libgomp's default
// (about 3e5 spins) wastes the core a descheduled thread needs when the
// machine is shared; always sleeping (OMP_WAIT_POLICY=passive) pays a futex
// wake-up per parallel region, which halves small runs. Measured on 2 cores,
// 2 threads, particle-steps/s (docs/performance.md):
//   rotating drum, idle:     active 1.30e7, spin 1e4 1.06e7, passive 0.63e7
//   drum, one busy process:  active 0.67e7, spin 1e4 0.80e7, passive 0.99e7
//   dense bed, idle:         active 1.25e7, spin 1e4 1.24e7, passive 1.11e7
// libgomp reads this once, at load, so grist re-executes itself once with
// GOMP_SPINCOUNT=10000 unless the user chose OMP_WAIT_POLICY or GOMP_SPINCOUNT.
static void choose_wait_policy(char** argv) {
    if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr)
        return;
    if (setenv("GOMP_SPINCOUNT", "10000", 1) != 0) return;
    execv("/proc/self/exe", argv);  // returns only on failure: carry on as we are
}

int main(int argc, char** argv) {
    choose_wait_policy(argv);
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
        std::cout << kUsage;
        return grist::scene::kExitBadInput;
    }
    if (args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
        std::cout << kUsage;
        return 0;
    }
    if (args[0] == "--version") {
        std::cout << "grist " << GRIST_VERSION << "\n"
                  << grist::geometry::library_versions() << "Bullet (double precision: "
                  << (grist::coupling::RigidWorld::double_precision() ? "yes" : "no") << ")\n";
        return 0;
    }
    const std::string command = args[0];
    if (command != "run" && command != "check") {
        std::string hint;
        for (const char* c : {"run", "check"})
            if (edit_distance(command, c) <= 2) hint = std::string(" (did you mean '") + c + "'?)";
        return usage_error("unknown command '" + command + "'" + hint);
    }
    grist::scene::RunOptions options;
    std::string scene;
    const std::vector<std::string> flags{
        "--out",   "--threads", "--set",          "--allow-large-dt",
        "--quiet", "--no-simd", "--fixed-threads"};
    for (std::size_t k = 1; k < args.size(); ++k) {
        const std::string& a = args[k];
        auto value = [&](const std::string& flag) -> const std::string* {
            if (k + 1 >= args.size()) return nullptr;
            (void)flag;
            return &args[++k];
        };
        if (a == "--out") {
            const std::string* v = value(a);
            if (!v) return usage_error("--out needs a folder");
            options.out_dir = *v;
        } else if (a == "--threads") {
            const std::string* v = value(a);
            if (!v) return usage_error("--threads needs a number");
            char* end = nullptr;
            const long n = std::strtol(v->c_str(), &end, 10);
            if (end == v->c_str() || *end != '\0' || n < 1 || n > 1024)
                return usage_error("--threads takes a whole number from 1 to 1024, not '" + *v +
                                   "'");
            options.threads = static_cast<int>(n);
        } else if (a == "--set") {
            const std::string* v = value(a);
            if (!v) return usage_error("--set needs key.path=value");
            if (v->find('=') == std::string::npos)
                return usage_error("--set takes key.path=value, got '" + *v + "'");
            options.overrides.push_back(*v);
        } else if (a == "--allow-large-dt") {
            options.allow_large_dt = true;
        } else if (a == "--quiet") {
            options.quiet = true;
        } else if (a == "--no-simd") {
            options.no_simd = true;
        } else if (a == "--fixed-threads") {
            options.fixed_threads = true;
        } else if (a == "-h" || a == "--help") {
            std::cout << kUsage;
            return 0;
        } else if (a.rfind("-", 0) == 0) {
            std::string hint;
            for (const std::string& f : flags)
                if (edit_distance(a, f) <= 3) hint = " (did you mean '" + f + "'?)";
            return usage_error("unknown option '" + a + "'" + hint);
        } else if (scene.empty()) {
            scene = a;
        } else {
            return usage_error("more than one scene given ('" + scene + "' and '" + a + "')");
        }
    }
    if (scene.empty()) return usage_error(command + " needs a scene file");
    if (command == "check" && !options.out_dir.empty())
        return usage_error("check writes no outputs; --out does not apply");
    return command == "run" ? grist::scene::run_scene(scene, options)
                            : grist::scene::check_scene(scene, options);
}
