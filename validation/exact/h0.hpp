// validation/exact/h0.hpp — the exact h = 0 reduction on the infinite string (physics.md,
// "Exact results" 1), shared by the `analytic` solver and the h = 0 path of `integral`.
//
// With no support (h = 0) on the infinite string, a point of mass m striking at any angle
// (normal speed v1, tangential speed v2, |v2| < a) stays in contact for all t, with
// μ = m/(2ρa):
//   u0'' = (v1/μ) e^{−t/μ},  u0' = −v1 e^{−t/μ},  u0 = μ v1 (e^{−t/μ} − 1),
//   a² ln(l'/v2) − (l'² − v2²)/2 = −(v1²/2)(1 − e^{−2t/μ})   (l' by Newton, to rounding),
// and l(t) from the reduced law l'' = −μ u0''² l'/(a² − l'²), integrated by Boost.Odeint
// (dense-output Dormand–Prince, absolute and relative tolerance 1e-14).
#pragma once

#include <vector>

#include "core/contact.hpp"
#include "core/scene.hpp"

namespace stringimpact::validation {

// The exact state at time t for an h = 0 infinite-string scene (any v2).
PointState h0_state(const Scene& scene, double t);
// The state at t from the closed-form u0, u0' and the given l (absolute) and l'.
PointState h0_point(const Scene& scene, double t, double l, double w);
// l'(t) from the implicit closed form (Newton), for the test of the Odeint path.
double h0_tangential_velocity(const Scene& scene, double t);
// The limit v* of l'(t) as t → ∞: ln(v*/v2) = (v*² − v1² − v2²)/(2a²).
double h0_terminal_tangential_velocity(const Scene& scene);
// l(t) and l'(t) at the sorted times `ts` (ts[0] may be 0), by Boost.Odeint on the reduced
// law above. l includes impactor.position.
void h0_integrate(const Scene& scene, const std::vector<double>& ts, std::vector<double>& l,
                  std::vector<double>& w);

}  // namespace stringimpact::validation
