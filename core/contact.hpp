// core/contact.hpp — the physics of the contact shared by every solver:
// the point's state, the summary reported at the end of contact, the
// dimensionless groups of seed 000, energies, and the balance-law bookkeeping.
#pragma once

#include <string_view>

#include <optional>
#include <vector>

#include "core/numerics/interpolation.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// The point's state: position (l, u0) and velocity (l', u0') at time t.
struct PointState {
  double t = 0, u0 = 0, v = 0, l = 0, w = 0;  // v = u0', w = l'
};

// The state at t = 0: u0 = 0, u0' = −v1, l = position, l' = v2.
PointState initial_state(const Scene& scene);

// The point's state at `time` from the degree-(n − 1) interpolant of node histories on
// nodes s … s + n − 1 (the solvers' end-of-contact and output interpolation).
inline PointState interpolate_state(const std::vector<double>& t, const std::vector<double>& u0,
                                    const std::vector<double>& v, const std::vector<double>& l,
                                    const std::vector<double>& w, int s, int n, double time) {
  PointState p;
  p.t = time;
  p.u0 = lagrange(&t[s], &u0[s], n, time);
  p.v = lagrange(&t[s], &v[s], n, time);
  p.l = lagrange(&t[s], &l[s], n, time);
  p.w = lagrange(&t[s], &w[s], n, time);
  return p;
}

// K, φ* and the rest from the state at the end of contact (or at t_max).
ContactSummary summarize(const Scene& scene, const PointState& end, bool ended);

// The contacts of the run o reports, the first of them made the summary's (o.contact and
// o.accuracy: the extrapolated answer, where the run's own record is one level's).
void set_contacts(Outcome& o, const std::vector<ContactRecord>& contacts, bool complete);

// β, τ* = 2ρa t*/m, z* = 2ρ l(t*)/m (slide, measured from the start), φ0.
struct Dimensionless {
  double beta = 0, tau_star = 0, z_star = 0, impact_angle_deg = 0;
};
Dimensionless dimensionless(const Scene& scene, const ContactSummary& c);

// ½ m (u0'² + l'²).
double point_energy(const Scene& scene, const PointState& s);
// ½ m (v1² + v2²): the total energy, all of it in the point at t = 0.
double initial_energy(const Scene& scene);
// m V0: the scale for relative wave-momentum drift (P* itself is m v2 at t = 0).
double momentum_scale(const Scene& scene);

// A trace recorded a few steps past the end (for the end-of-contact interpolation): cut it
// back to end.t and close it with the end state (absolute l). At the end the string's
// energy is the last recorded total minus the point's energy there.
void finish_trace(Trace& trace, const Scene& scene, const PointState& end, bool ended);

// A lower bound on the duration of the first contact, in the scene's time unit, for
// predicting a run's work before it starts. On the infinite string the exact central impact
// lasts τ*(β) ≥ max(π/√β, 1.84/β) (measured against `analytic` for β = 1e-3 … 1e5, ratio
// 1.00–1.39) and a skew impact lasts longer (moc: β = 1e-3 … 1e4 with φ0 ≤ 85° at V0 = a,
// and β = 0.01, 1, 100 with V0 = 0.01a … 3a); 0.9 of that bound, in μ, is returned. A fixed end can end the contact when its reflection arrives, not before
// d/a (d the distance to the nearer end). Never more than run.t_max; h = 0 on the infinite
// string: t_max (the contact never ends). A compliant head: also at most 0.9 of
// head_contact_lower_bound (below).
double contact_duration_lower_bound(const Scene& scene);

// ---- a compliant head ([contact] law = "hertz") -------------------------------------------
// δ_m = ((p + 1) m v1²/(2K))^(1/(p+1)): the compression that stops the head against a wall at
// its impact speed (K δ_m^(p+1)/(p+1) = ½ m v1², the largest the energy allows), in
// logarithms (v1 may be 1e100 a). δ_m/v1 is the head's own time scale, which every solver's
// first level resolves.
double head_stop_compression(const Scene& scene);
// A lower bound on a compliant head's first contact, in the scene's time unit, for
// contact_duration_lower_bound: the contact lasts at least min(τ_rigid, τ_dashpot), τ_dashpot
// the same head against the h = 0 string (an exact ODE), and τ_dashpot ≥ max(the head
// against a wall, 2 I_p δ_m/v1; π μ). Measured (moc, --tol 1e-5, t_max 1000): τ_c /
// min(τ_rigid, that bound) ≥ 1.001 over K = 0.01 … 1e4, p = 1 and 2.5, k = 1e-3 … 1e4
// (central) and k = 0.01, 1, 100 (φ0 = 45°); central p = 1.5 as well for k = 0.1, 1, 10.
// With damping (α > 0) only half the wall's compression time δ_m/v1 is claimed.
double head_contact_lower_bound(const Scene& scene);
// K δ₊^(p+1)/(p+1): the head's potential energy at compression δ.
double head_potential(const ContactParams& contact, double delta);
// The error exponents of a second-order, time-symmetric step with a compliant head: the even
// powers, and for a non-integer p the powers k p + 1 + j (k ≥ 1, j ≥ 0) that the force's start
// F ~ (v1 t)^p adds (Navot's expansion of the trapezoid on t^p); ascending, at most 12
// (moc's and integral's --tol levels).
std::vector<double> compliant_error_exponents(double p);

// A moving load's steady state under the load (physics.md, "Moving loads"): on an infinite
// string with a support (h > 0), a prescribed path below the wave speed (|v2| < a) and a force
// P > 0, the deflection under the load tends to −P/(2 √(kT(1 − v2²/a²))) (a mass riding there
// carries F = P at rest relative to the load); none otherwise. In the scene's units.
std::optional<double> moving_load_steady_deflection(const Scene& scene);

// Throws SolverError("<solver>: non-finite state; …") unless every component is finite.
void require_finite(const PointState& s, std::string_view solver);

}  // namespace stringimpact
