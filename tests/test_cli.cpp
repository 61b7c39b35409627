// End-to-end tests of the `grist` command: they run the real executable
// (GRIST_BINARY) on small scenes written to a fresh temporary folder and check
// what a user sees: exit codes, messages on stderr and stdout, and the output
// folder (summary.json, particles.pvd and its frames, series.csv, walls.csv,
// final_particles.csv), including after a blow-up and after Ctrl-C. The
// children get OMP_WAIT_POLICY=passive (unless it is already set) so that
// OpenMP threads sleep instead of spinning on a busy shared machine; results
// do not depend on it.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;  // exit status, or -signal when the child was killed
    std::string out, err;
};

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_text(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << "cannot write " << p;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

// 1-based number of the first line of `text` containing `needle`, 0 if none.
int line_containing(const std::string& text, const std::string& needle) {
    const std::vector<std::string> lines = lines_of(text);
    for (std::size_t k = 0; k < lines.size(); ++k)
        if (lines[k].find(needle) != std::string::npos) return static_cast<int>(k + 1);
    return 0;
}

// A JSON string value of summary.json (flat object, one key per line).
std::optional<std::string> json_string(const std::string& json, const std::string& key) {
    const std::regex re("\"" + key + "\": \"([^\"]*)\"");
    std::smatch m;
    if (!std::regex_search(json, m, re)) return std::nullopt;
    return m[1].str();
}

// A JSON number value; NaN when the key is missing or null.
double json_number(const std::string& json, const std::string& key) {
    const std::regex re("\"" + key + "\": ([-+0-9.eE]+)");
    std::smatch m;
    if (!std::regex_search(json, m, re)) return std::nan("");
    return std::strtod(m[1].str().c_str(), nullptr);
}

bool json_has(const std::string& json, const std::string& key) {
    return json.find("\"" + key + "\":") != std::string::npos;
}

class Child {
  public:
    // Starts GRIST_BINARY with `args`, stdout and stderr into files in `dir`.
    Child(const std::vector<std::string>& args, const fs::path& dir)
        : out_file_(dir / "child.stdout"), err_file_(dir / "child.stderr") {
        std::vector<std::string> argv_s{GRIST_BINARY};
        argv_s.insert(argv_s.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (std::string& a : argv_s) argv.push_back(a.data());
        argv.push_back(nullptr);

        std::vector<std::string> env_s;
        bool have_wait_policy = false;
        for (char** e = environ; *e != nullptr; ++e) {
            env_s.emplace_back(*e);
            if (env_s.back().rfind("OMP_WAIT_POLICY=", 0) == 0) have_wait_policy = true;
        }
        if (!have_wait_policy) env_s.emplace_back("OMP_WAIT_POLICY=passive");
        std::vector<char*> env;
        for (std::string& e : env_s) env.push_back(e.data());
        env.push_back(nullptr);

        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
        posix_spawn_file_actions_addopen(&actions, 1, out_file_.c_str(),
                                         O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_addopen(&actions, 2, err_file_.c_str(),
                                         O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int rc =
            posix_spawn(&pid_, argv_s[0].c_str(), &actions, nullptr, argv.data(), env.data());
        posix_spawn_file_actions_destroy(&actions);
        if (rc != 0) pid_ = -1;
    }
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;
    ~Child() {
        if (pid_ > 0 && !reaped_) {
            ::kill(pid_, SIGKILL);
            int status = 0;
            ::waitpid(pid_, &status, 0);
        }
    }

    bool started() const { return pid_ > 0; }
    void signal(int sig) const { ::kill(pid_, sig); }

    // Waits up to `timeout`; kills the child and returns code -SIGKILL if it
    // has not finished by then.
    Result wait(std::chrono::seconds timeout = std::chrono::seconds(120)) {
        Result r;
        if (pid_ <= 0) return r;
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        int status = 0;
        for (;;) {
            const pid_t done = ::waitpid(pid_, &status, WNOHANG);
            if (done == pid_) break;
            if (done < 0 && errno != EINTR) return r;
            if (std::chrono::steady_clock::now() > deadline) {
                ::kill(pid_, SIGKILL);
                ::waitpid(pid_, &status, 0);
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        reaped_ = true;
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
        r.out = read_text(out_file_);
        r.err = read_text(err_file_);
        return r;
    }

  private:
    pid_t pid_ = -1;
    bool reaped_ = false;
    fs::path out_file_, err_file_;
};

// Materials, interactions and a closed box; `extra` is appended (particles,
// output) and `time` is the time map.
std::string box_scene(const std::string& time, const std::string& particles,
                      const std::string& extra = "") {
    return "grist: 1\n"
           "name: cli test\n"
           "seed: 3\n"
           "domain: {min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.05]}\n"
           "time: " +
           time +
           "\n"
           "materials:\n"
           "  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}\n"
           "interactions:\n"
           "  - {materials: [glass, glass], restitution: 0.5, friction: 0.4, rolling_friction: "
           "0.01}\n"
           "walls:\n"
           "  - {name: bin, type: box, material: glass, min: [-0.01, -0.01, 0], max: [0.01, 0.01, "
           "0.02]}\n"
           "particles:\n" +
           particles + extra;
}

// 200 spheres of 1 mm thrown down into the box: they hit the floor, the walls
// and each other within a few milliseconds.
const std::string kFill200 =
    "  - name: beads\n"
    "    material: glass\n"
    "    radius: 1.0e-3\n"
    "    velocity: [0.3, -0.2, -0.8]\n"
    "    fill:\n"
    "      region: {type: box, min: [-0.009, -0.009, 0.001], max: [0.009, 0.009, 0.019]}\n"
    "      count: 200\n";

std::string drop_scene(double duration,
                       const std::string& output = "output: {every: 0.005, plot: true}\n") {
    char time[64];
    std::snprintf(time, sizeof time, "{duration: %g}", duration);
    return box_scene(time, kFill200, output);
}

std::vector<fs::path> tmp_files_under(const fs::path& dir) {
    std::vector<fs::path> found;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.path().filename().string().find(".tmp") != std::string::npos)
            found.push_back(e.path());
    return found;
}

// Every frame listed by particles.pvd exists and is a complete VTK file; the
// .pvd itself is complete. Returns the number of frames listed.
std::size_t check_pvd(const fs::path& dir) {
    const std::string pvd = read_text(dir / "particles.pvd");
    EXPECT_EQ(pvd.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\"", 0), 0u) << pvd;
    EXPECT_TRUE(pvd.ends_with("  </Collection>\n</VTKFile>\n")) << pvd;
    const std::regex entry(
        "<DataSet timestep=\"([^\"]+)\" group=\"\" part=\"0\" file=\"([^\"]+)\"/>");
    std::size_t frames = 0;
    double last_time = -1.0;
    for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry);
         it != std::sregex_iterator(); ++it) {
        ++frames;
        const double t = std::strtod((*it)[1].str().c_str(), nullptr);
        EXPECT_GT(t, last_time) << "frame times must increase";
        last_time = t;
        const fs::path frame = dir / (*it)[2].str();
        EXPECT_EQ(frame.extension(), ".vtp");
        EXPECT_TRUE(fs::is_regular_file(frame))
            << frame << " is listed in particles.pvd but missing";
        const std::string vtp = read_text(frame);
        EXPECT_EQ(vtp.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\"", 0), 0u) << frame;
        EXPECT_TRUE(vtp.ends_with("</AppendedData>\n</VTKFile>\n")) << frame << " is truncated";
        for (const char* array : {"\"id\"", "\"radius\"", "\"material\"", "\"velocity\"",
                                  "\"angular_velocity\"", "\"force\""})
            EXPECT_NE(vtp.find(std::string("Name=") + array), std::string::npos)
                << frame << " lacks " << array;
    }
    EXPECT_GE(frames, 1u);
    // No frame files beyond those listed.
    std::size_t on_disk = 0;
    for (const auto& e : fs::directory_iterator(dir / "particles"))
        if (e.path().extension() == ".vtp") ++on_disk;
    EXPECT_EQ(on_disk, frames) << "particles/ holds frames that particles.pvd does not list";
    return frames;
}

class Cli : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("grist_cli_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        if (HasFailure())
            std::fprintf(stderr, "test files kept in %s\n", dir_.c_str());
        else
            fs::remove_all(dir_);
    }

    fs::path write(const std::string& name, const std::string& text) {
        const fs::path p = dir_ / name;
        write_text(p, text);
        return p;
    }

    Result grist(const std::vector<std::string>& args) {
        Child child(args, dir_);
        EXPECT_TRUE(child.started()) << "cannot start " << GRIST_BINARY;
        return child.wait();
    }

    fs::path dir_;
};

// ------------------------------------------------------------ command line

TEST_F(Cli, VersionNamesTheLibraries) {
    const Result r = grist({"--version"});
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.rfind("grist ", 0), 0u) << r.out;
    for (const char* lib : {"FCL", "assimp", "Bullet"})
        EXPECT_NE(r.out.find(lib), std::string::npos)
            << "--version does not mention " << lib << ":\n"
            << r.out;
}

TEST_F(Cli, VersionMatchesTheVersionInSummaries) {
    const Result v = grist({"--version"});
    ASSERT_EQ(v.code, 0);
    const std::string first_line = lines_of(v.out).at(0);
    const fs::path scene = write("short.yaml", drop_scene(0.0005));
    const Result r = grist(
        {"run", scene.string(), "--out", (dir_ / "out").string(), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    const auto version = json_string(read_text(dir_ / "out" / "summary.json"), "grist_version");
    ASSERT_TRUE(version.has_value());
    EXPECT_EQ(first_line, "grist " + *version) << "`grist --version` and summary.json disagree";
}

TEST_F(Cli, HelpAndUsageErrors) {
    Result r = grist({"--help"});
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("usage:"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("grist run SCENE.yaml"), std::string::npos) << r.out;

    r = grist({"run", "--help"});
    EXPECT_EQ(r.code, 0) << "help after a command: " << r.err;
    EXPECT_NE(r.out.find("usage:"), std::string::npos) << r.out;

    r = grist({});
    EXPECT_EQ(r.code, 2) << "no arguments is a usage error";
    EXPECT_NE(r.out.find("usage:"), std::string::npos) << "no arguments should print the usage";

    r = grist({"rnu", "x.yaml"});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("unknown command 'rnu'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("did you mean 'run'"), std::string::npos) << r.err;

    const fs::path scene = write("s.yaml", drop_scene(0.001));
    r = grist({"run", scene.string(), "--qiuet"});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("unknown option '--qiuet'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("did you mean '--quiet'"), std::string::npos) << r.err;

    for (const char* bad : {"0", "-3", "two", "2x", "100000"}) {
        r = grist({"run", scene.string(), "--threads", bad, "--out", (dir_ / "never").string()});
        EXPECT_EQ(r.code, 2) << "--threads " << bad;
        EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
    }
    r = grist({"run", scene.string(), "--threads"});
    EXPECT_EQ(r.code, 2) << "--threads without a value";
    r = grist({"run"});
    EXPECT_EQ(r.code, 2) << "run without a scene";
    r = grist({"run", scene.string(), scene.string()});
    EXPECT_EQ(r.code, 2) << "two scenes";
    r = grist({"check", scene.string(), "--out", (dir_ / "never").string()});
    EXPECT_EQ(r.code, 2) << "check takes no --out";
    EXPECT_FALSE(fs::exists(dir_ / "never"));
}

// ------------------------------------------------------------ a good run

TEST_F(Cli, RunWritesEveryOutput) {
    const fs::path scene = write("drop.yaml", drop_scene(0.02));
    const fs::path out = dir_ / "out";
    const Result r =
        grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << "--quiet run printed: " << r.out;

    const std::string summary = read_text(out / "summary.json");
    EXPECT_EQ(json_string(summary, "status"), "completed") << summary;
    for (const char* key :
         {"steps", "steps_planned", "particles", "wall_seconds", "particle_steps_per_second",
          "max_overlap_over_radius", "kinetic_energy_final", "dt", "time_simulated", "frames"})
        EXPECT_FALSE(std::isnan(json_number(summary, key)))
            << "summary.json lacks a number for " << key << ":\n"
            << summary;
    EXPECT_FALSE(json_has(summary, "error"));
    EXPECT_EQ(json_number(summary, "particles"), 200.0);
    EXPECT_EQ(json_number(summary, "steps"), json_number(summary, "steps_planned"));
    const double dt = json_number(summary, "dt");
    EXPECT_EQ(json_number(summary, "steps"), std::ceil(0.02 / dt - 1e-9));
    EXPECT_GE(json_number(summary, "time_simulated"), 0.02 - 1e-12);
    EXPECT_GT(json_number(summary, "particle_steps_per_second"), 0.0);
    EXPECT_GT(json_number(summary, "max_overlap_over_radius"), 0.0)
        << "the particles should have collided";
    EXPECT_LT(json_number(summary, "max_overlap_over_radius"), 0.2);
    EXPECT_GT(json_number(summary, "kinetic_energy_final"), 0.0);

    const std::size_t frames = check_pvd(out);
    EXPECT_EQ(static_cast<double>(frames), json_number(summary, "frames"));
    EXPECT_GE(frames, 5u) << "output.every 0.005 over 0.02 s: frames at 0, 0.005, ..., 0.02";

    const std::vector<std::string> series = lines_of(read_text(out / "series.csv"));
    ASSERT_GE(series.size(), 3u);
    EXPECT_EQ(series[0], "time,particles,kinetic_energy,contacts,max_overlap_over_radius");
    double max_contacts = 0.0;
    for (std::size_t k = 1; k < series.size(); ++k) {
        std::vector<double> v;
        std::stringstream ss(series[k]);
        for (std::string cell; std::getline(ss, cell, ',');)
            v.push_back(std::strtod(cell.c_str(), nullptr));
        ASSERT_EQ(v.size(), 5u) << series[k];
        EXPECT_EQ(v[1], 200.0);
        max_contacts = std::max(max_contacts, v[3]);
    }
    EXPECT_GT(max_contacts, 0.0);
    EXPECT_EQ(std::strtod(series.back().c_str(), nullptr), json_number(summary, "time_simulated"))
        << "the last series row is the final state";

    const std::vector<std::string> walls = lines_of(read_text(out / "walls.csv"));
    ASSERT_EQ(walls.size(), series.size()) << "one walls.csv row per series.csv row";
    EXPECT_EQ(walls[0], "time,bin_fx,bin_fy,bin_fz,bin_tx,bin_ty,bin_tz");

    const std::vector<std::string> final_rows = lines_of(read_text(out / "final_particles.csv"));
    ASSERT_EQ(final_rows.size(), 201u);
    EXPECT_EQ(final_rows[0], "x,y,z,radius,material,vx,vy,vz");
    EXPECT_NE(final_rows[1].find(",0.001,glass,"), std::string::npos) << final_rows[1];

    if (fs::exists("/usr/bin/gnuplot")) {
        const std::string png = read_text(out / "kinetic_energy.png");
        EXPECT_EQ(png.rfind("\x89PNG\r\n\x1a\n", 0), 0u) << "kinetic_energy.png is not a PNG";
    }
    EXPECT_TRUE(tmp_files_under(out).empty()) << tmp_files_under(out).front();
}

TEST_F(Cli, RerunReplacesPreviousOutputs) {
    const fs::path scene =
        write("drop.yaml", drop_scene(0.002, "output: {every: 0.0005, plot: false}\n"));
    const fs::path out = dir_ / "out";
    Result r = grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_GE(check_pvd(out), 4u);
    // Leftovers of an earlier run with more frames, and of a killed one.
    write_text(out / "particles" / "particles_000099.vtp", "stale");
    write_text(out / "summary.json.tmp", "stale");
    write_text(out / "kinetic_energy.png", "stale");
    r = grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1", "--set",
               "output.every=0"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(check_pvd(out), 2u) << "output.every 0: first and last frame only";
    EXPECT_FALSE(fs::exists(out / "kinetic_energy.png"))
        << "a stale plot of the previous run was left";
    EXPECT_TRUE(tmp_files_under(out).empty());
}

TEST_F(Cli, CheckPrintsTheTimeStepReportAndCost) {
    const fs::path scene = write("drop.yaml", drop_scene(0.02));
    const Result r = grist({"check", scene.string(), "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("particles      200"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Rayleigh time"), std::string::npos) << r.out;
    EXPECT_TRUE(
        std::regex_search(r.out, std::regex(R"(dt +[0-9.e+-]+ s \(auto\) = [0-9.]+ x Rayleigh)")))
        << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(cost +[0-9.e+]+ particle-steps)"))) << r.out;
    EXPECT_NE(r.out.find("scene is valid"), std::string::npos) << r.out;
}

// ------------------------------------------------------------ refused scenes

TEST_F(Cli, BrokenSceneReportsEveryProblemAndRunsNothing) {
    std::string text = drop_scene(0.02);
    text.replace(text.find("seed: 3\n"), 8, "seed: 3\nbogus_key: 1\n");
    text.replace(text.find("poisson_ratio: 0.25"), 19, "poisson_ratio: 0.7");
    const fs::path scene = write("broken.yaml", text);
    const fs::path out = dir_ / "out";
    const Result r = grist({"run", scene.string(), "--out", out.string(), "--quiet"});
    EXPECT_EQ(r.code, 2) << r.err;
    const int key_line = line_containing(text, "bogus_key");
    const int poisson_line = line_containing(text, "poisson_ratio");
    const std::string file = scene.string();
    EXPECT_NE(r.err.find(file + ":" + std::to_string(key_line) +
                         ":1: bogus_key: unknown key 'bogus_key'"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(file + ":" + std::to_string(poisson_line) + ":"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("materials[0].poisson_ratio: poisson_ratio 0.7 is outside [0, 0.5)"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("2 problem(s)"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    EXPECT_FALSE(fs::exists(out)) << "a refused scene must not create its output folder";
}

TEST_F(Cli, ExplicitDtAboveTheLimitIsRefusedUnlessAllowed) {
    const std::string text =
        box_scene("\n  duration: 0.02\n  dt: 1.0e-3", kFill200, "output: {plot: false}\n");
    const fs::path scene = write("bigdt.yaml", text);
    const fs::path out = dir_ / "out";
    Result r = grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1"});
    EXPECT_EQ(r.code, 2) << r.err;
    const int dt_line = line_containing(text, "dt: 1.0e-3");
    ASSERT_GT(dt_line, 0);
    EXPECT_NE(r.err.find(scene.string() + ":" + std::to_string(dt_line) + ":"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("time.dt: dt = 0.001 s is above the stable limit"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("--allow-large-dt"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));

    r = grist({"check", scene.string(), "--threads", "1"});
    EXPECT_EQ(r.code, 2) << "check refuses the same dt";

    // Accepted when asked for, for a few steps (the run itself may well be
    // unphysical at this step size).
    r = grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1",
               "--allow-large-dt", "--set", "time.duration=0.003"});
    EXPECT_EQ(r.code, 0) << r.err;
    const std::string summary = read_text(out / "summary.json");
    EXPECT_EQ(json_string(summary, "status"), "completed") << summary;
    EXPECT_EQ(json_number(summary, "steps"), 3.0);
    EXPECT_EQ(json_number(summary, "dt"), 1.0e-3);
    EXPECT_NE(summary.find("\"dt_auto\": false"), std::string::npos) << summary;
}

TEST_F(Cli, WallNamesThatWouldBreakTheCsvOutputsAreRefused) {
    std::string text = drop_scene(0.001);
    text.replace(text.find("name: bin,"), 10, "name: \"bin,left\",");
    const fs::path scene = write("comma.yaml", text);
    const Result r = grist({"run", scene.string(), "--out", (dir_ / "out").string(), "--quiet"});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("walls[0].name: wall name 'bin,left' cannot contain commas"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ------------------------------------------------------------ failed runs

// A plane piston driven at 1e300 m/s: at the first step every particle is
// ~1e295 m deep into it and the Hertz force (delta^1.5) overflows to Inf.
TEST_F(Cli, NonFiniteStateStopsTheRunWithIdStepAndTime) {
    const std::string text =
        "grist: 1\n"
        "domain: {min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.05]}\n"
        "time: {duration: 0.001, characteristic_velocity: 1.0}\n"
        "materials:\n"
        "  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}\n"
        "interactions:\n"
        "  - {materials: [glass, glass]}\n"
        "walls:\n"
        "  - {name: piston, type: plane, material: glass, point: [0, 0, 0], normal: [0, 0, 1],\n"
        "     motion: {velocity: [0, 0, 1.0e300]}}\n"
        "particles:\n"
        "  - {name: beads, material: glass, radius: 1.0e-3,\n"
        "     fill: {region: {type: box, min: [-0.01, -0.01, 0.001], max: [0.01, 0.01, 0.01]}, "
        "count: 20}}\n"
        "output: {every: 0.0001}\n";
    const fs::path scene = write("blowup.yaml", text);
    const fs::path out = dir_ / "out";
    const Result r =
        grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1"});
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_TRUE(std::regex_search(
        r.err, std::regex(R"(non-finite \w+ of particle id \d+ at step 1 \(t = [0-9.e+-]+ s\))")))
        << r.err;
    const std::string summary = read_text(out / "summary.json");
    EXPECT_EQ(json_string(summary, "status"), "failed") << summary;
    const auto error = json_string(summary, "error");
    ASSERT_TRUE(error.has_value()) << summary;
    EXPECT_NE(error->find("particle id"), std::string::npos) << *error;
    EXPECT_EQ(json_number(summary, "steps"), 1.0);
    EXPECT_FALSE(fs::exists(out / "final_particles.csv"))
        << "a failed run writes no final particle file";
    check_pvd(out);  // the frames before the failure stay readable
    EXPECT_TRUE(tmp_files_under(out).empty());

    const Result c = grist({"check", scene.string(), "--threads", "1"});
    EXPECT_EQ(c.code, 1) << "check's trial steps blow up too:\n" << c.out << c.err;
    EXPECT_NE(c.err.find("trial run failed: non-finite"), std::string::npos) << c.err;
    EXPECT_EQ(c.out.find("scene is valid"), std::string::npos) << c.out;
}

TEST_F(Cli, InterruptLeavesValidOutputsMarkedInterrupted) {
    // Several seconds of computing; interrupted after about one.
    const fs::path scene =
        write("long.yaml", drop_scene(3.0, "output: {every: 0.002, log_every: 0.001}\n"));
    const fs::path out = dir_ / "out";
    Child child({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1"}, dir_);
    ASSERT_TRUE(child.started());
    // particles.pvd appears once the signal handlers are installed.
    const auto start = std::chrono::steady_clock::now();
    while (!fs::exists(out / "particles.pvd") &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_TRUE(fs::exists(out / "particles.pvd")) << "the run never started writing";
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    child.signal(SIGINT);
    const Result r = child.wait(std::chrono::seconds(60));
    ASSERT_EQ(r.code, 130) << r.err;
    EXPECT_NE(r.err.find("interrupted at t ="), std::string::npos) << r.err;

    const std::string summary = read_text(out / "summary.json");
    EXPECT_EQ(json_string(summary, "status"), "interrupted") << summary;
    EXPECT_LT(json_number(summary, "steps"), json_number(summary, "steps_planned")) << summary;
    EXPECT_LT(json_number(summary, "time_simulated"), 3.0);
    const std::size_t frames = check_pvd(out);
    EXPECT_GE(frames, 2u);
    EXPECT_EQ(static_cast<double>(frames), json_number(summary, "frames"));
    // The final state is written for an interrupted run too.
    EXPECT_EQ(lines_of(read_text(out / "final_particles.csv")).size(), 201u);
    const std::vector<std::string> series = lines_of(read_text(out / "series.csv"));
    ASSERT_GE(series.size(), 2u);
    EXPECT_EQ(std::strtod(series.back().c_str(), nullptr), json_number(summary, "time_simulated"));
    EXPECT_TRUE(tmp_files_under(out).empty()) << tmp_files_under(out).front();
}

// ------------------------------------------------------------ --set, threads, particle files

TEST_F(Cli, SetOverridesAKeyAndRefusesABadPath) {
    const fs::path scene = write("drop.yaml", drop_scene(0.02, "output: {plot: false}\n"));
    const fs::path out = dir_ / "out";
    Result r = grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1",
                      "--set", "time.duration=0.001"});
    ASSERT_EQ(r.code, 0) << r.err;
    std::string summary = read_text(out / "summary.json");
    const double dt = json_number(summary, "dt");
    const double short_steps = json_number(summary, "steps");
    EXPECT_EQ(short_steps, std::ceil(0.001 / dt - 1e-9)) << summary;

    r = grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1", "--set",
               "time.duration=0.002"});
    ASSERT_EQ(r.code, 0) << r.err;
    summary = read_text(out / "summary.json");
    EXPECT_EQ(json_number(summary, "dt"), dt) << "dt does not depend on the duration";
    EXPECT_EQ(json_number(summary, "steps"), std::ceil(0.002 / dt - 1e-9));
    EXPECT_NEAR(json_number(summary, "steps"), 2.0 * short_steps, 1.0);

    const fs::path never = dir_ / "never";
    for (const char* bad : {"walls.nosuch.material=glass", "walls[3].material=glass",
                            "time.durtion=1", "time.duration=-1", "noequals"}) {
        r = grist({"run", scene.string(), "--out", never.string(), "--quiet", "--set", bad});
        EXPECT_EQ(r.code, 2) << "--set " << bad << "\n" << r.err;
        EXPECT_FALSE(fs::exists(never)) << "--set " << bad;
    }
    r = grist({"run", scene.string(), "--out", never.string(), "--quiet", "--set",
               "walls.nosuch.material=glass"});
    EXPECT_NE(r.err.find("--set walls.nosuch.material: no entry named 'nosuch'"), std::string::npos)
        << r.err;
    r = grist(
        {"run", scene.string(), "--out", never.string(), "--quiet", "--set", "time.durtion=1"});
    EXPECT_NE(r.err.find("did you mean 'duration'"), std::string::npos) << r.err;
}

// output.energy_audit (docs/outputs.md): summary.json's energy_audit object
// beside particle_steps_per_second, its terms closing the balance
// residual = inputs - (delta kinetic + delta stored + dissipated) to round-off,
// the series.csv columns only when on, and final_particles.csv unchanged.
TEST_F(Cli, EnergyAuditWritesSummaryAndSeriesAndChangesNoParticle) {
    const fs::path scene = write("drop.yaml", drop_scene(0.01, "output: {plot: false}\n"));
    const fs::path off = dir_ / "off", on = dir_ / "on";
    Result r = grist({"run", scene.string(), "--out", off.string(), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    r = grist({"run", scene.string(), "--out", on.string(), "--quiet", "--threads", "1", "--set",
               "output.energy_audit=true"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(read_text(off / "final_particles.csv"), read_text(on / "final_particles.csv"));
    EXPECT_FALSE(json_has(read_text(off / "summary.json"), "energy_audit"));
    EXPECT_EQ(read_text(off / "series.csv").find("energy_"), std::string::npos);
    const std::string summary = read_text(on / "summary.json");
    ASSERT_TRUE(json_has(summary, "energy_audit")) << summary;
    ASSERT_TRUE(json_has(summary, "particle_steps_per_second"));
    const double in = json_number(summary, "gravity_work") + json_number(summary, "wall_work") +
                      json_number(summary, "exchanged");
    const double out = json_number(summary, "delta_kinetic") +
                       json_number(summary, "delta_stored") + json_number(summary, "dissipated");
    EXPECT_GT(json_number(summary, "gravity_work"), 0.0) << summary;
    EXPECT_NEAR(json_number(summary, "residual"), in - out, 1e-9 * std::fabs(in)) << summary;
    EXPECT_LT(std::fabs(json_number(summary, "relative_residual")), 0.05) << summary;
    const std::string header = lines_of(read_text(on / "series.csv")).front();
    for (const char* c : {"energy_gravity_work", "energy_damping", "energy_friction",
                          "energy_residual", "energy_relative_residual"})
        EXPECT_NE(header.find(c), std::string::npos) << c << " in " << header;
}

TEST_F(Cli, ResultsDoNotDependOnTheThreadCount) {
    const fs::path scene = write("drop.yaml", drop_scene(0.01, "output: {plot: false}\n"));
    const fs::path out1 = dir_ / "t1", out2 = dir_ / "t2";
    Result r = grist({"run", scene.string(), "--out", out1.string(), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    r = grist({"run", scene.string(), "--out", out2.string(), "--quiet", "--threads", "2"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(json_number(read_text(out1 / "summary.json"), "threads"), 1.0);
    EXPECT_EQ(json_number(read_text(out2 / "summary.json"), "threads"), 2.0);
    EXPECT_GT(json_number(read_text(out1 / "summary.json"), "max_overlap_over_radius"), 0.0)
        << "no contacts: the comparison would prove little";
    const std::string a = read_text(out1 / "final_particles.csv"),
                      b = read_text(out2 / "final_particles.csv");
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << "final_particles.csv differs between --threads 1 and --threads 2";
    EXPECT_TRUE(read_text(out1 / "series.csv") == read_text(out2 / "series.csv"));
    EXPECT_TRUE(read_text(out1 / "walls.csv") == read_text(out2 / "walls.csv"));
}

// --no-simd runs the scalar contact kernels; the AVX-512 ones (where the CPU
// has them) must give the same bits. Two catalogue scenes: the rotating drum
// (Hertz-Mindlin with CDT, a rotating cylinder wall with caps, 0.05 s) and
// the paddle blender (a turning mesh impeller in a mesh bowl, 0.03 s).
TEST_F(Cli, NoSimdGivesTheSameBits) {
    for (auto [name, duration] :
         {std::pair{"rotating_drum", "0.05"}, std::pair{"paddle_blender", "0.03"}}) {
        const std::string scene =
            std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue/" + name + ".yaml";
        const fs::path simd = dir_ / (std::string(name) + "_simd"),
                       scalar = dir_ / (std::string(name) + "_scalar");
        const std::vector<std::string> common{
            "--quiet", "--threads",        "1", "--set", std::string("time.duration=") + duration,
            "--set",   "output.plot=false"};
        std::vector<std::string> a{"run", scene, "--out", simd.string()};
        std::vector<std::string> b{"run", scene, "--out", scalar.string(), "--no-simd"};
        a.insert(a.end(), common.begin(), common.end());
        b.insert(b.end(), common.begin(), common.end());
        Result r = grist(a);
        ASSERT_EQ(r.code, 0) << r.err;
        r = grist(b);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_NE(read_text(scalar / "summary.json").find("\"simd_kernels\": false"),
                  std::string::npos);
        EXPECT_GT(json_number(read_text(simd / "summary.json"), "max_overlap_over_radius"), 0.0)
            << name;
        EXPECT_TRUE(read_text(simd / "final_particles.csv") ==
                    read_text(scalar / "final_particles.csv"))
            << name;
        EXPECT_TRUE(read_text(simd / "walls.csv") == read_text(scalar / "walls.csv")) << name;
        EXPECT_TRUE(read_text(simd / "series.csv") == read_text(scalar / "series.csv")) << name;
    }
}

TEST_F(Cli, ParticleFileSourceIsRead) {
    // A 3 x 3 x 3 lattice with velocities, resting above the box floor.
    std::string csv = "x,y,z,radius,material,vx,vy,vz\n";
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) {
                char row[160];
                std::snprintf(row, sizeof row, "%g,%g,%g,1.0e-3,glass,%g,0,-0.1\n",
                              -0.003 + 0.003 * i, -0.003 + 0.003 * j, 0.002 + 0.003 * k,
                              0.05 * (i - 1));
                csv += row;
            }
    write("lattice.csv", csv);
    const fs::path scene =
        write("file.yaml", box_scene("{duration: 0.001}",
                                     "  - {name: lattice, material: glass, file: lattice.csv}\n",
                                     "output: {plot: false}\n"));
    const fs::path out = dir_ / "out";
    Result r = grist({"run", scene.string(), "--out", out.string(), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(json_number(read_text(out / "summary.json"), "particles"), 27.0);
    const std::vector<std::string> rows = lines_of(read_text(out / "final_particles.csv"));
    ASSERT_EQ(rows.size(), 28u);

    // final_particles.csv is itself a particle file: a settled state can seed
    // the next scene.
    fs::copy_file(out / "final_particles.csv", dir_ / "restart.csv");
    const fs::path restart =
        write("restart.yaml", box_scene("{duration: 0.001}",
                                        "  - {name: again, material: glass, file: restart.csv}\n",
                                        "output: {plot: false}\n"));
    r = grist(
        {"run", restart.string(), "--out", (dir_ / "out2").string(), "--quiet", "--threads", "1"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(json_number(read_text(dir_ / "out2" / "summary.json"), "particles"), 27.0);
}

TEST_F(Cli, MalformedParticleFileNamesFileAndLine) {
    const fs::path scene = write(
        "file.yaml",
        box_scene("{duration: 0.001}", "  - {name: lattice, material: glass, file: bad.csv}\n"));
    const fs::path out = dir_ / "out";
    // Line 3 has a missing value, then a value that is not a number.
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"x,y,z,radius\n0,0,0.002,1e-3\n0.004,0,0.002\n", "row has 3 values, header has 4"},
        {"x,y,z,radius\n0,0,0.002,1e-3\n0.004,zero,0.002,1e-3\n",
         "column 'y': 'zero' is not a finite number"},
        {"x,y,z,radius,material\n0,0,0.002,1e-3,glass\n0.004,0,0.002,1e-3,glas\n",
         "unknown material 'glas'"},
    };
    for (const auto& [text, message] : cases) {
        write("bad.csv", text);
        const Result r = grist({"run", scene.string(), "--out", out.string(), "--quiet"});
        EXPECT_EQ(r.code, 2) << r.err;
        EXPECT_NE(r.err.find("bad.csv:3:"), std::string::npos) << "no file:line in\n" << r.err;
        EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out));
    }
}

}  // namespace
