// The `grist run` and `grist check` commands: load and validate a scene,
// build the simulation, run the time loop with progress, outputs and
// interruption handling, and report.
#pragma once

#include <string>
#include <vector>

namespace grist::scene {

struct RunOptions {
    std::string out_dir;                 // empty = out/<scene file stem>
    int threads = 0;                     // 0 = OpenMP default
    std::vector<std::string> overrides;  // --set key.path=value
    bool allow_large_dt = false;
    bool quiet = false;    // no progress output
    bool no_simd = false;  // --no-simd: scalar kernels only (same bits, slower)
    // --fixed-threads: every step on the team of --threads threads, even
    // when one thread is faster (System::adaptive_threads; same bits)
    bool fixed_threads = false;
};

// Exit codes shared by the commands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the run failed (non-finite state, I/O)
inline constexpr int kExitBadInput = 2;  // scene or command line refused
inline constexpr int kExitInterrupted = 130;

int run_scene(const std::string& scene_path, const RunOptions& options);
int check_scene(const std::string& scene_path, const RunOptions& options);

}  // namespace grist::scene
