// Contact lists: the Verlet candidate pairs and particle-wall candidates with
// their per-contact history, grouped into contiguous batches by contact law so
// each batch runs one templated kernel. Every particle receives its contact
// forces in an order fixed by the lists alone, so the result is independent
// of the thread count (bitwise).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "contact_laws.hpp"
#include "energy_audit.hpp"
#include "materials.hpp"
#include "vec3.hpp"

namespace grist {

// Contiguous index ranges of a contact list, one per law: batch L is
// [begin[L], begin[L+1]).
using LawRanges = std::array<std::uint32_t, kLawCount + 1>;

// The laws whose batch is not empty, in law order. It is set together with
// its LawRanges at every rebuild, so the per-step passes visit only those
// batches instead of testing all kLawCount ranges of each list on every step.
struct LawList {
    std::array<std::uint8_t, kLawCount> ids{};
    int size = 0;
    void assign(const LawRanges& begin) {
        size = 0;
        for (int l = 0; l < kLawCount; ++l)
            if (begin[l] < begin[l + 1]) ids[size++] = static_cast<std::uint8_t>(l);
    }
    const std::uint8_t* begin() const { return ids.data(); }
    const std::uint8_t* end() const { return ids.data() + size; }
};

// Compressed rows: for particle p the entries entry[row[p] .. row[p+1]).
struct ParticleRows {
    std::vector<std::uint32_t> row;
    std::vector<std::uint32_t> entry;
};

// What every contact list keeps per contact for its laws, in law batches:
// the history a contact carries from step to step (the tangential spring
// and the extra state of the laws that keep one) and the per-contact
// constants. One type for pair and analytic-wall lists, so one routine
// saves and carries their history across a rebuild (System::rebuild).
struct LawHistory {
    std::vector<Vec3> xi;                 // tangential spring displacement, m
    std::vector<LinearCoefficients> lin;  // linear-law batches only, offset by linear_base
    std::uint32_t linear_base = 0;
    // Extra per-contact history, sized only for the batches of the laws that
    // keep it (contact_laws.hpp, force-laws.md section 5) and offset like lin:
    // the laws' normal state, EPSD's rolling spring (N m, from i's side).
    std::vector<NormalState> normal_state;
    std::uint32_t normal_state_base = 0;
    std::vector<Vec3> rolling_spring;
    std::uint32_t rolling_base = 0;
    LawRanges law_begin{};  // batch L is [law_begin[L], law_begin[L + 1])
    LawList laws;           // the non-empty batches of law_begin
};

struct PairContacts : LawHistory {
    // Particle indices; the pair is oriented so that id[i] < id[j], and the
    // history is stored from i's side (force-laws.md section 5).
    std::vector<std::uint32_t> i, j;
    // Inside each law batch the pairs are grouped by layer (cell slabs across
    // the grid's longest axis; a pair belongs to the lower layer of its two
    // particles): group (law, layer) is [layer_begin[law * layers + layer],
    // layer_begin[... + 1]). Layers two apart never share a particle, so they
    // run in parallel without races or reordering.
    std::vector<std::uint32_t> layer_begin;
    std::uint32_t layers = 1;
    // Touching pairs per group at the last force pass: with the candidate
    // count, the cost estimate that shares the layers among threads.
    std::vector<std::uint32_t> layer_touching;
    std::vector<double> overlap;          // > 0 in contact, else 0
    std::vector<std::uint32_t> touching;  // scratch of the force pass, one per pair
    // The touching pairs' particles (touching_i[m] = i[touching[m]]), written
    // with `touching` for the laws with an AVX-512 law pass, which then reads
    // them in order instead of gathering them.
    std::vector<std::uint32_t> touching_i, touching_j;
    std::vector<ContactAudit> audit;  // energy audit only (else empty), one per pair

    std::size_t size() const { return i.size(); }
};

struct WallContacts : LawHistory {
    std::vector<std::uint32_t> particle;
    std::vector<std::uint16_t> wall;
    std::vector<std::uint8_t> feature;
    std::vector<Vec3> force, torque;
    std::vector<double> overlap;
    std::vector<ContactAudit> audit;  // energy audit only (else empty), one per slot
    ParticleRows rows;                // entry = slot

    std::size_t size() const { return particle.size(); }
};

// History saved before a rebuild, addressable by (stable id a, key b): rows
// by id a (ids are dense and never reused), a short scan over b inside a row.
template <class T>
struct KeyedValues {
    std::vector<std::uint32_t> row;
    std::vector<std::uint64_t> key_b;
    std::vector<T> xi;

    void build(std::size_t id_count, const std::vector<std::uint64_t>& a,
               const std::vector<std::uint64_t>& b, const std::vector<T>& values) {
        row.assign(id_count + 1, 0);
        for (std::uint64_t ka : a) ++row[ka + 1];
        for (std::size_t k = 0; k < id_count; ++k) row[k + 1] += row[k];
        key_b.resize(a.size());
        xi.resize(a.size());
        std::vector<std::uint32_t> fill(row.begin(), row.end() - 1);
        for (std::size_t k = 0; k < a.size(); ++k) {
            const std::uint32_t at = fill[a[k]]++;
            key_b[at] = b[k];
            xi[at] = values[k];
        }
    }
    T find(std::uint64_t a, std::uint64_t b) const {
        if (a + 1 >= row.size()) return {};
        for (std::uint32_t k = row[a]; k < row[a + 1]; ++k)
            if (key_b[k] == b) return xi[k];
        return {};
    }
};
using KeyedHistory = KeyedValues<Vec3>;

// Particle-mesh contacts. One group per (particle, mesh wall) whose mesh
// came within the skin at the last rebuild, holding the candidate triangles
// (body frame, from the wall's grid) and up to kMeshSlots live contacts.
// Each step the group's contacts are found anew from its candidates
// (geometry/sphere_mesh.hpp, counted once) and each takes the tangential
// history of the previous step's contact whose normal is closest (a contact
// sliding onto the next triangle keeps its spring). Slot s of group g is
// g * kMeshSlots + s.
inline constexpr int kMeshSlots = 4;
// A new contact inherits an old one's spring when their normals are within
// 60 degrees; distinct simultaneous contacts (a concave corner) are ~90 apart.
inline constexpr double kMeshHandoverCosine = 0.5;

struct MeshContacts {
    std::vector<std::uint32_t> particle;
    std::vector<std::uint16_t> wall;
    std::vector<std::uint32_t> candidate_begin;  // groups + 1
    std::vector<std::uint32_t> candidate;        // triangle ids, ascending per group
    std::vector<LinearCoefficients> lin;         // linear-law groups, offset by linear_base
    std::uint32_t linear_base = 0;
    // Per slot of the groups of the laws that keep them: slot s of group g
    // is (g - base) * kMeshSlots + s; handed over by normal like xi.
    std::vector<NormalState> normal_state;
    std::uint32_t normal_state_base = 0;
    std::vector<Vec3> rolling_spring;
    std::uint32_t rolling_base = 0;
    LawRanges law_begin{};
    LawList laws;                    // the non-empty batches of law_begin
    std::vector<std::uint8_t> live;  // contacts in slots [0, live) of each group
    // Per slot.
    std::vector<Vec3> xi;         // tangential spring, m
    std::vector<Vec3> normal;     // world, centre -> surface (handover)
    std::vector<double> overlap;  // m, > 0 for live slots
    std::vector<std::uint32_t> triangle;
    std::vector<Vec3> slot_force;     // on the particle, N
    std::vector<Vec3> slot_torque;    // on the particle about its centre, N m
    std::vector<Vec3> slot_point;     // world contact point, m
    std::vector<ContactAudit> audit;  // energy audit only (else empty), per slot
    // Per group: the sum over its slots, added to the particle in row order.
    std::vector<Vec3> force, torque;
    ParticleRows rows;  // entry = group

    std::size_t size() const { return particle.size(); }
};

}  // namespace grist
