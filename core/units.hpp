// core/units.hpp — every solver runs in the canonical units of physics.md.
//
// The physics is invariant under a change of units and under a shift of x: the scene
// (ρ, T, k, m, v1, v2, x0, ends, t_max) is equivalent to the canonical one with ρ = T = 1,
// m = 2 (so a = 1 and μ = m/(2ρa) = 1), k = β², velocities in units of a, x measured from
// the impact position in units of aμ, and times in units of μ. Solving that scene keeps
// every number the solvers handle of order one whatever units the user chose (a scene whose
// tension is 1e36 or whose impact position is at 1e17 costs no digits and does not overflow;
// what remains is β, the one group the physics depends on), and the outcome is converted
// back exactly once.
//
// What is converted back: the contact summary and every contact record (times ×μ, velocities
// ×a, lengths ×aμ), the trace (t, u0, u0', l + x0, l', force, energies) and the snapshots
// (t, x + x0, u). K, φ*, the relative drifts and error estimates, and the cost (resolution in
// steps per μ or modes) are unit-free.
#pragma once

#include <string>

#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

struct UnitScales {
  double time = 1;     // μ = m/(2ρa)
  double length = 1;   // aμ
  double speed = 1;    // a
  double mass = 1;     // m/2
  double origin = 0;   // the impact position x0
  double force() const { return mass * length / (time * time); }
  double energy() const { return mass * speed * speed; }
};

// The canonical scene equivalent to `scene`, and the scales that map it back.
Scene to_canonical(const Scene& scene, UnitScales& scales);

// Converts an outcome computed on the canonical scene back to the scene's units.
void from_canonical(Outcome& outcome, const UnitScales& scales);

// For a solver's message about the canonical scene (times in μ, lengths in aμ): "" when the
// scene is canonical already, else " [in this scene mu = …, a mu = …]".
std::string units_note(const UnitScales& scales);

}  // namespace stringimpact
