// Micro-benchmark of sphere-mesh contact (geometry/sphere_mesh, triangle_grid)
// on the situations the engine meets, with the engine's call pattern
// (engine/system.cpp build_mesh_contacts, engine/contact_kernels.hpp
// mesh_batch): at a neighbour rebuild, TriangleGrid::query over the centre
// +- (r + skin) and a closest_feature filter to r + skin ("gather"; "query"
// alone); every step, sphere_mesh_contacts on those candidates with
// max_out 4 ("contacts").
//
//   box       scenes/catalogue/meshes/tiled_box.stl (inward, 4800 triangles of
//             5 mm), r = 1.5 mm, skin 0.75 mm (the dense-bed beads), centres
//             in the box at [0.8 r, r + skin) from a wall: a third touch;
//   bed       the same box, centres at [0.99 r, r) from a wall: all touch, as
//             in the settled dense bed (about 4 candidates, 1 face contact);
//   impeller  scenes/catalogue/meshes/paddle_impeller.stl (3168 triangles,
//             long fan slivers on the caps), r = 4 mm, skin 1.8 mm (the
//             paddle blender), centres outside at [0.8 r, r + skin);
//   plane     a square tiled by 0.5 mm right triangles (200 x 200 squares,
//             80,000 triangles) in z = 0, r = 1.5 mm, skin 0.75 mm, centres
//             at [0.8 r, r + skin): dozens of coplanar candidates each.
//
// Centres are drawn with SplitMix64 (fixed seeds), then put in cell order
// like the engine's spatially sorted particles. Each timing is one pass over
// all centres, repeated (--reps, default 15) in interleaved order; the
// program prints min and median ns per call, the contacts found by kind, and
// FNV-1a checksums of every output byte of each kind of call, so two builds
// can be compared for bitwise-equal results.
//
//   build/bench/mesh_micro [--reps N] [--queries N] [--only box|bed|impeller|plane]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "mesh.hpp"
#include "sphere_mesh.hpp"
#include "triangle_grid.hpp"

namespace {

using grist::Vec3;
using namespace grist::geometry;

// SplitMix64 (Steele, Lea, Flood 2014).
struct Rng {
    std::uint64_t state;
    std::uint64_t next() {
        std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double uniform(double lo, double hi) {
        return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
    }
};

struct Fnv {
    std::uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    }
    template <class T>
    void value(const T& v) {
        bytes(&v, sizeof v);
    }
};

struct Case {
    std::string name;
    TriangleMesh mesh;
    TriangleGrid grid;
    double radius, skin;
    double near_lo, near_hi;  // centres at a distance in [near_lo, near_hi) from the surface
    std::vector<Vec3> centre;
    std::vector<std::uint32_t> begin{0}, candidates;  // CSR, as the engine stores them
};

// The engine's gather (system.cpp build_mesh_contacts).
void gather(const Case& k, const Vec3& c, std::vector<std::uint32_t>& out) {
    out.clear();
    const double reach = k.radius + k.skin;
    const MeshReport& rep = k.mesh.report();
    for (int a = 0; a < 3; ++a)
        if (c[a] < rep.bounds_lo[a] - reach || c[a] > rep.bounds_hi[a] + reach) return;
    const Vec3 box{reach, reach, reach};
    k.grid.query(c - box, c + box, out);
    std::size_t kept = 0;
    for (std::uint32_t t : out)
        if (closest_feature(k.mesh, t, c).distance2 < reach * reach) out[kept++] = t;
    out.resize(kept);
}

// Distance of c to the surface (brute force over the candidates) and whether
// c is on the normal side of the nearest triangle.
bool near_surface(const Case& k, const Vec3& c, const std::vector<std::uint32_t>& cand,
                  bool require_front) {
    double best2 = INFINITY;
    std::uint32_t best_t = 0;
    for (std::uint32_t t : cand) {
        const double d2 = closest_feature(k.mesh, t, c).distance2;
        if (d2 < best2) best2 = d2, best_t = t;
    }
    const double d = std::sqrt(best2);
    if (!(d >= k.near_lo && d < k.near_hi)) return false;
    if (!require_front) return true;
    const Vec3& a = k.mesh.vertex(k.mesh.triangle(best_t)[0]);
    return dot(c - a, k.mesh.normal(best_t)) > 0.0;
}

void add_centres(Case& k, int queries, std::uint64_t seed, bool require_front) {
    Rng rng{seed};
    const MeshReport& rep = k.mesh.report();
    const double reach = k.radius + k.skin;
    std::vector<std::uint32_t> cand;
    while (static_cast<int>(k.centre.size()) < queries) {
        Vec3 c;
        for (int a = 0; a < 3; ++a)
            c[a] = rng.uniform(rep.bounds_lo[a] - reach, rep.bounds_hi[a] + reach);
        if (k.name == "box" || k.name == "bed") {
            // Inside, near a wall: pull one coordinate to the wanted distance from its wall.
            const int axis = static_cast<int>(rng.next() % 3);
            const double side = (rng.next() & 1) ? 1.0 : -1.0;
            for (int a = 0; a < 3; ++a) c[a] = rng.uniform(rep.bounds_lo[a], rep.bounds_hi[a]);
            c[axis] = side * (rep.bounds_hi[axis] - rng.uniform(k.near_lo, k.near_hi));
        } else if (k.name == "plane") {
            c.z = rng.uniform(-reach, reach);
            if (c.x < rep.bounds_lo.x + reach || c.x > rep.bounds_hi.x - reach ||
                c.y < rep.bounds_lo.y + reach || c.y > rep.bounds_hi.y - reach)
                continue;
        }
        gather(k, c, cand);
        if (cand.empty() || !near_surface(k, c, cand, require_front)) continue;
        k.centre.push_back(c);
    }
    // Cell order (x fastest, cells of 2 (r + skin)), as the engine's periodic
    // spatial sort leaves the particles: neighbouring calls touch
    // neighbouring triangles.
    auto cell = [&](const Vec3& c) {
        std::uint64_t key = 0;
        for (int a = 2; a >= 0; --a)
            key = key * 4096 +
                  static_cast<std::uint64_t>((c[a] - rep.bounds_lo[a] + reach) / (2 * reach));
        return key;
    };
    std::stable_sort(k.centre.begin(), k.centre.end(),
                     [&](const Vec3& x, const Vec3& y) { return cell(x) < cell(y); });
    for (const Vec3& c : k.centre) {
        gather(k, c, cand);
        k.candidates.insert(k.candidates.end(), cand.begin(), cand.end());
        k.begin.push_back(static_cast<std::uint32_t>(k.candidates.size()));
    }
}

TriangleMesh tiled_plane(int n, double s) {
    std::vector<Vec3> v;
    std::vector<std::array<std::uint32_t, 3>> t;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) v.push_back({i * s, j * s, 0.0});
    auto id = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return TriangleMesh::from_triangles(v, t, 0.0);
}

using Clock = std::chrono::steady_clock;

struct Timings {
    std::vector<double> ns;
    void add(Clock::duration d, std::size_t calls) {
        ns.push_back(std::chrono::duration<double, std::nano>(d).count() /
                     static_cast<double>(calls));
    }
    double min() const { return *std::min_element(ns.begin(), ns.end()); }
    double median() const {
        std::vector<double> s = ns;
        std::sort(s.begin(), s.end());
        const std::size_t m = s.size() / 2;
        return s.size() % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
    }
};

volatile std::uint64_t g_sink;

void add_contacts(Fnv& sum, int n, const MeshContact* out) {
    sum.value(n);
    for (int i = 0; i < n; ++i) {
        const MeshContact& m = out[i];
        sum.value(m.point);
        sum.value(m.normal);
        sum.value(m.distance);
        sum.value(m.triangle);
        sum.value(m.kind);
        sum.value(m.feature);
        sum.value(m.from_back_side);
    }
}

// The calls timed, in the order of each round.
enum Timed { kContacts, kGather, kQuery, kTimed };
const char* const kTimedName[kTimed] = {"contacts", "gather", "query"};

// Not inlined: a profiler can then count this function alone (callgrind
// --toggle-collect), without the set-up.
[[gnu::noinline]] void run(Case& k, int reps) {
    const std::size_t nq = k.centre.size();
    const double reach = k.radius + k.skin;
    const Vec3 box{reach, reach, reach};
    auto cand = [&](std::size_t q) { return k.candidates.data() + k.begin[q]; };
    auto cand_count = [&](std::size_t q) { return static_cast<int>(k.begin[q + 1] - k.begin[q]); };
    // Results and checksums (outside the timed loops): every output byte of
    // each call, per form of the call.
    Fnv sum[kTimed];
    int by_kind[3] = {0, 0, 0}, touching = 0;
    std::vector<std::uint32_t> buf;
    for (std::size_t q = 0; q < nq; ++q) {
        MeshContact out[4];
        const int n =
            sphere_mesh_contacts(k.mesh, cand(q), cand_count(q), k.centre[q], k.radius, out, 4);
        add_contacts(sum[kContacts], n, out);
        touching += n > 0;
        for (int i = 0; i < n; ++i) ++by_kind[static_cast<int>(out[i].kind)];
        gather(k, k.centre[q], buf);
        sum[kGather].value(buf.size());
        sum[kGather].bytes(buf.data(), buf.size() * sizeof(std::uint32_t));
        buf.clear();
        k.grid.query(k.centre[q] - box, k.centre[q] + box, buf);
        sum[kQuery].value(buf.size());
        sum[kQuery].bytes(buf.data(), buf.size() * sizeof(std::uint32_t));
    }
    Timings timing[kTimed];
    for (int rep = 0; rep < reps; ++rep) {
        std::uint64_t sink = 0;
        for (int what = 0; what < kTimed; ++what) {
            const auto t0 = Clock::now();
            for (std::size_t q = 0; q < nq; ++q) {
                MeshContact out[4];
                switch (what) {
                    case kContacts:
                        sink += static_cast<std::uint64_t>(sphere_mesh_contacts(
                            k.mesh, cand(q), cand_count(q), k.centre[q], k.radius, out, 4));
                        break;
                    case kGather:
                        gather(k, k.centre[q], buf);
                        sink += buf.size();
                        break;
                    default:
                        buf.clear();
                        k.grid.query(k.centre[q] - box, k.centre[q] + box, buf);
                        sink += buf.size();
                }
            }
            timing[what].add(Clock::now() - t0, nq);
        }
        g_sink = sink;
    }
    std::printf(
        "%-9s %6zu triangles, cell %.2f mm, %zu centres, %.1f candidates/centre, "
        "%.0f%% touching, contacts face/edge/vertex %d/%d/%d\n",
        k.name.c_str(), k.mesh.triangle_count(), 1e3 * k.grid.cell_size(), nq,
        static_cast<double>(k.candidates.size()) / static_cast<double>(nq),
        100.0 * touching / static_cast<double>(nq), by_kind[0], by_kind[1], by_kind[2]);
    for (int what = 0; what < kTimed; ++what)
        std::printf("  %-14s ns/call min %8.1f median %8.1f   checksum %016llx\n", kTimedName[what],
                    timing[what].min(), timing[what].median(),
                    static_cast<unsigned long long>(sum[what].h));
}

}  // namespace

int main(int argc, char** argv) {
    int reps = 15, queries = 20000;
    std::string only;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--queries" && i + 1 < argc)
            queries = std::max(1, std::atoi(argv[++i]));
        else if (a == "--only" && i + 1 < argc)
            only = argv[++i];
        else {
            std::fprintf(
                stderr,
                "usage: mesh_micro [--reps N] [--queries N] [--only box|bed|impeller|plane]\n");
            return 2;
        }
    }
    const std::string meshes = std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue/meshes/";
    // A case: the mesh, its grid (built from it first) and the centres
    // (radius, skin, distance range from the surface, seed).
    auto make = [&](const std::string& name, TriangleMesh mesh, double r, double skin,
                    double near_lo, double near_hi, std::uint64_t seed, bool require_front) {
        TriangleGrid grid(mesh);
        auto k = std::make_unique<Case>(
            Case{name, std::move(mesh), std::move(grid), r, skin, near_lo, near_hi, {}, {0}, {}});
        add_centres(*k, queries, seed, require_front);
        return k;
    };
    auto wanted = [&](const char* name) { return only.empty() || only == name; };
    std::vector<std::unique_ptr<Case>> cases;
    const double bead = 1.5e-3, bead_skin = 0.75e-3;
    if (wanted("box"))
        cases.push_back(make("box", load_mesh(meshes + "tiled_box.stl"), bead, bead_skin,
                             0.8 * bead, bead + bead_skin, 1, false));
    if (wanted("bed"))
        cases.push_back(make("bed", load_mesh(meshes + "tiled_box.stl"), bead, bead_skin,
                             0.99 * bead, bead, 4, false));
    if (wanted("impeller"))
        cases.push_back(make("impeller", load_mesh(meshes + "paddle_impeller.stl"), 4e-3, 1.8e-3,
                             0.8 * 4e-3, 4e-3 + 1.8e-3, 2, true));
    if (wanted("plane"))
        cases.push_back(make("plane", tiled_plane(200, 0.5e-3), bead, bead_skin, 0.8 * bead,
                             bead + bead_skin, 3, false));
    for (const auto& k : cases) run(*k, reps);
    return 0;
}
