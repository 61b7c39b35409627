// The energy audit (scene key output.energy_audit): the work done on the
// particles by gravity and by the walls against the change of their kinetic
// and stored elastic energy and the energy the contact laws dissipate. The
// residual is the run's integration error. The kernels fill one
// ContactAudit per contact only when the audit is on (a compile-time flag of
// the kernels, contact_kernels.hpp), so a run without it executes the same
// code as before and keeps no extra array. See docs/architecture.md.
#pragma once

#include <algorithm>
#include <cmath>

namespace grist {

// One contact's terms of the current step (J), written by the audited
// kernels. The dissipated terms are this step's energy, the stored ones the
// energy held now.
struct ContactAudit {
    double damping = 0.0;  // dashpots, normal + tangential: c rate^2 dt
    double friction =
        0.0;  // Coulomb sliding: -F_t . (xi_trial - xi_old) - k_t (|xi|^2 - |xi_old|^2) / 2
    double plastic_work = 0.0;  // hysteretic laws: F_el rate dt (the plastic loss is this minus the
                                // recoverable change)
    double rolling = 0.0;       // rolling resistance: -torque . relative rotation rate dt
    double stored = 0.0;        // elastic energy now: normal closed form + `spring`
    double spring =
        0.0;  // tangential spring k_t |xi|^2 / 2 + EPSD rolling spring |M_k|^2 / (2 k_r), now
    double spring_change = 0.0;  // this step's change of `spring` at this step's stiffness
    double recoverable = 0.0;    // hysteretic laws: the part of `stored` that is F^2 / (2 K_unload)
    double wall_work =
        0.0;  // walls: F_on_particle . v_wall(contact point) dt + rolling torque . omega_wall dt
};

// Cumulative terms from t = 0 (J), kept by System when the audit is on.
struct EnergyAudit {
    double gravity_work = 0.0;  // sum m g . (x_new - x_old)
    double wall_work = 0.0;     // walls and bodies on the particles
    double exchanged = 0.0;     // kinetic + stored energy of particles added (+) or removed (-)
    double kinetic_initial = 0.0;
    double kinetic = 0.0;  // now, translational + rotational
    double stored_initial = 0.0;
    double stored = 0.0;  // contacts + bonds, now
    double damping = 0.0;
    double friction = 0.0;
    double plastic = 0.0;  // plastic_work_sum - (recoverable - recoverable_initial)
    double rolling = 0.0;
    double bond_breakage = 0.0;  // stored energy of the bonds when they broke
    // Energy the incremental springs (tangential, EPSD rolling) lose when
    // their stiffness falls with the overlap or their contact ends with the
    // spring forgotten (force-laws.md section 5 rule 3):
    // spring_change_sum - (spring - spring_initial).
    double spring_loss = 0.0;
    double spring_change_sum = 0.0;
    double spring_now = 0.0;
    double spring_initial = 0.0;
    // Bookkeeping of the hysteretic laws: sum of F_el rate dt and the recoverable energy now.
    double plastic_work_sum = 0.0;
    double recoverable = 0.0;
    double recoverable_initial = 0.0;

    double dissipated() const {
        return damping + friction + plastic + rolling + bond_breakage + spring_loss;
    }
    double input() const { return gravity_work + wall_work + exchanged; }
    double delta_kinetic() const { return kinetic - kinetic_initial; }
    double delta_stored() const { return stored - stored_initial; }
    // residual = inputs - (delta kinetic + delta stored + dissipated)
    double residual() const { return input() - (delta_kinetic() + delta_stored() + dissipated()); }
    // residual over the energy in play: the sum of the absolute terms plus
    // the initial kinetic and stored energy (an elastic bounce changes
    // nothing in the end, yet its energy was in play).
    double relative_residual() const {
        const double scale = std::fabs(gravity_work) + std::fabs(wall_work) + std::fabs(exchanged) +
                             std::fabs(delta_kinetic()) + std::fabs(delta_stored()) +
                             std::fabs(damping) + std::fabs(friction) + std::fabs(plastic) +
                             std::fabs(rolling) + std::fabs(bond_breakage) +
                             std::fabs(spring_loss) + std::fabs(kinetic_initial) +
                             std::fabs(stored_initial);
        return residual() / std::max(scale, 1e-300);
    }
};

}  // namespace grist
