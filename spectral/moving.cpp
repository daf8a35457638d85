// spectral/moving.cpp — moving loads on the infinite string below the wave speed (spectral.hpp,
// MOVING LOADS): the massless force as a closed-form sum over the periodic box's modes, the
// guided mass by the Lorentz boost to the load's rest frame, where it is a central impact that
// the periodic runner solves (with the weight P and a held contact).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/contact.hpp"
#include "spectral/detail.hpp"
#include "spectral/spectral.hpp"

namespace stringimpact::spectral {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double kMaxForceModes = 1 << 22;  // the massless force's finest level (modes per half)

double lorentz_gamma(const Scene& s) {
  const double v = s.impactor.tangential_speed / s.string.wave_speed();
  return std::sqrt(1 - v * v);
}

// The massless force P on l = x0 + v t: u(l(t), t) = −(P/(ρL)) Σ_n ∫₀ᵗ sin(ω_n s) cos(k_n v s)/ω_n
// ds on the box L = 2.2 a t_max (no image reaches the load before t_max), each mode in closed
// form; the h = 0 part of the sum (ω → a|k|), Σ_{n≠0} = L t/(2a) − t²/2 (and L/(2a) − t for
// the velocity), exactly, so only the modes' difference from it is truncated.
struct ForceSum {
  double P, rho, a, h, v, L;
  int N;  // modes 0 < n ≤ N each side
  // u0 and u0' at t.
  void at(double t, double& u, double& ud) const {
    const double dk = 2 * pi / L;
    double su, sv;
    if (h > 0) {
      su = (1 - std::cos(h * t)) / (h * h);
      sv = std::sin(h * t) / h;
    } else {
      su = 0.5 * t * t;
      sv = t;
    }
    su += L * t / (2 * a) - 0.5 * t * t;
    sv += L / (2 * a) - t;
    double du = 0, dv = 0;
    for (int n = N; n >= 1; --n) {  // small terms first
      const double k = dk * n, kap = k * v, om = std::sqrt(a * a * k * k + h * h), c = a * k;
      // ±n together: I(ω, κ) + I(ω, −κ), I = ∫₀ᵗ sin(ωs) cos(κs)/ω ds; the same with ω → ak.
      const double p = om + kap, m = om - kap, p0 = c + kap, m0 = c - kap;
      const double I = (1 - std::cos(p * t)) / (om * p) + (1 - std::cos(m * t)) / (om * m);
      const double I0 = (1 - std::cos(p0 * t)) / (c * p0) + (1 - std::cos(m0 * t)) / (c * m0);
      du += I - I0;
      // The velocity's next term in h²/(ak), ω ≈ ak + h²/(2ak), summed in closed form below.
      const double V1 = std::cos(kap * t) * h * h *
                        (t * std::cos(c * t) / (c * c) - std::sin(c * t) / (c * c * c));
      dv += 2 * std::cos(kap * t) * (std::sin(om * t) / om - std::sin(c * t) / c) - V1;
    }
    // Σ_{n≥1} cos(nθ)/n² and sin(nθ)/n³ on [0, 2π] (Bernoulli polynomials), θ± = (a ± v) dk t
    // ≤ 2π for t ≤ L/(a + |v|).
    {
      const auto C2 = [](double th) { return pi * pi / 6 - pi * th / 2 + th * th / 4; };
      const auto S3 = [](double th) {
        return pi * pi * th / 6 - pi * th * th / 4 + th * th * th / 12;
      };
      const double tp = (a + std::abs(v)) * dk * t, tm = (a - std::abs(v)) * dk * t;
      sv += h * h * (t / (2 * a * a * dk * dk) * (C2(tp) + C2(tm)) -
                     (S3(tp) + S3(tm)) / (2 * a * a * a * dk * dk * dk));
    }
    const double s = -P / (rho * L);
    u = s * (su + du);
    ud = s * (sv + dv);
  }
};

// The largest |u0| over [0, t_max] (signed): samples, then golden section around the largest.
double force_max_deflection(const ForceSum& f, double t_max, int samples) {
  double best = 0, tb = 0;
  for (int i = 1; i <= samples; ++i) {
    const double t = t_max * i / samples;
    double u, ud;
    f.at(t, u, ud);
    if (std::abs(u) > std::abs(best)) { best = u; tb = t; }
  }
  if (tb < t_max) {
    const double dt = t_max / samples;
    const double lo = std::max(0.0, tb - dt), hi = std::min(t_max, tb + dt);
    const double m = detail::golden_max(
        [&](double t) { double u, ud; f.at(t, u, ud); return std::abs(u); }, lo, hi);
    if (m > std::abs(best)) best = best < 0 ? -m : m;
  }
  return best;
}

Outcome massless_solve(const Scene& scene, const SolverOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const double rho = scene.string.density, a = scene.string.wave_speed();
  const double h = scene.string.support_frequency(), v = scene.impactor.tangential_speed;
  const double T = scene.run.t_max, P = scene.impactor.force;
  const double V = scene.speed_scale(), tu = scene.time_unit();
  ForceSum f{P, rho, a, h, v, 2.2 * a * T, 0};
  const double g = lorentz_gamma(scene);
  // Samples for the largest deflection: 16 a period of J0(hγ t), at least 64.
  const int samples = static_cast<int>(std::min(1e5, std::max(64.0, 16 * h * g * T / pi)));
  const double tol = opt.effective_tol();
  // The levels: N = 256, 512, … modes each side; the answer the finest (not extrapolated), its
  // estimate the change from the level before (order ≥ 2, oscillating in N: not divided).
  const bool fixed = opt.resolution.has_value();
  int N = fixed ? std::max(8, *opt.resolution / 2) : 256;
  double u = 0, ud = 0, pu = 0, pud = 0, est = 1, prev_est = 1;
  int levels = 0;
  long long work = 0;
  std::string stopped;
  for (; !fixed; N *= 2) {
    f.N = N;
    f.at(T, u, ud);
    work += N;
    if (levels > 0) {
      prev_est = est;
      est = std::max(std::abs(u - pu) / (V * tu), std::abs(ud - pud) / V);
    }
    pu = u;
    pud = ud;
    ++levels;
    if (levels >= 3 && std::max(est, prev_est / 4) <= tol) break;
    if (2.0 * N > kMaxForceModes) {
      stopped = "; stopped at the work limit (" + detail::g3(2.0 * N) + " modes)";
      break;
    }
  }
  if (fixed) {  // --resolution M: the answer at M/2 a side, its estimate against M/4
    f.N = N;
    levels = 2;
    work = N + N / 2;
    f.at(T, u, ud);
    double uc, udc;
    ForceSum c = f;
    c.N = std::max(4, f.N / 2);
    c.at(T, uc, udc);
    est = std::max(std::abs(u - uc) / (V * tu), std::abs(ud - udc) / V);
  } else {
    est = std::max(est, prev_est / 4);
  }
  Outcome o;
  o.solver = "spectral";
  PointState end;
  end.t = T;
  end.u0 = u;
  end.v = ud;
  end.l = scene.impactor.position + v * T;
  end.w = v;
  o.contact = summarize(scene, end, false);
  o.contact.max_force = P;
  o.contact.min_force = P;
  o.contact.max_deflection = force_max_deflection(f, T, samples);
  o.contact.steady_state_deflection = moving_load_steady_deflection(scene);
  o.accuracy.error_estimate = est;
  o.accuracy.method = std::string("fourier-mode-sum (the level before; order 2 in M, not "
                                  "extrapolated)") + stopped;
  if (!fixed) {
    o.accuracy.requested_tol = tol;
    o.accuracy.tolerance_met = est <= tol;
  }
  o.diagnostics.balance_checked = false;  // the string's energy is not evaluated
  o.cost.path = "moving-force-mode-sum";
  o.cost.resolution = 2LL * f.N;
  o.cost.work = work * samples / std::max(1, levels);
  o.cost.levels = levels;
  if (opt.record_trace) {
    const int nt = std::min(samples, 4096);
    for (int i = 0; i <= nt; ++i) {
      const double t = T * i / nt;
      double ui, vi;
      f.at(t, ui, vi);
      o.trace.push(t, ui, vi, scene.impactor.position + v * t, v, P, 0, 0);
    }
    TraceLevel tl;
    tl.resolution = 2LL * f.N;
    tl.description = "the finest level, sampled (the string's energy is not evaluated: 0)";
    o.trace_level = tl;
  }
  if (!std::isfinite(u) || !std::isfinite(ud) || !std::isfinite(est))
    throw SolverError("spectral: the moving force's sum is not finite");
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

}  // namespace

// The load's rest frame (x' = (x − x0 − v t)/γ, t' = γ (t − v (x − x0)/a²)) with γ = √(1 − v²/a²):
// the Klein–Gordon operator is invariant, the load stands at x' = 0 (the light cone of its
// start too), its proper time is t' = γ t, and δ(x − l(t)) = δ(x')/γ, so the string carries
// F' = F/γ there; m d²u0/dt² = F − P is m γ d²u0/dt'² = F' − P/γ: a central impact of the mass
// γm with the weight P/γ at the speed V0/γ over γ t_max.
Scene boosted_scene(const Scene& scene) {
  const double g = lorentz_gamma(scene);
  Scene b = scene;
  b.impactor.tangential_speed = 0;
  b.impactor.mass *= g;
  b.impactor.normal_speed /= g;
  b.impactor.force /= g;
  b.contact.stiffness /= g;  // F' = F/γ = (K/γ) δ (the held linear spring; 0 when rigid)
  b.run.t_max *= g;
  b.output.snapshot_times.clear();
  return b;
}

Support moving_support(const Scene& scene, const SpectralDiscretisation& d) {
  const double a = scene.string.wave_speed(), v = scene.impactor.tangential_speed;
  if (!scene.string.infinite())
    return Support::no("spectral: moving loads only on the infinite string (fixed ends: not "
                       "solved yet)");
  if (scene.contact.compliant()) {
    const ContactParams& c = scene.contact;
    if (!c.hold || c.exponent != 1 || c.damping != 0)
      return Support::no("spectral: a moving load with a compliant head is solved only as the "
                         "held linear spring (contact.hold, exponent 1, damping 0: the moving "
                         "oscillator); a head that may lift off is not solved yet; use integral");
    if (!(scene.impactor.normal_speed > 0))
      return Support::no("spectral: the moving oscillator set down at rest (normal_speed 0) is "
                         "not solved (the head's time scale is taken from V0); use integral");
  }
  if (v != 0 && !scene.impactor.prescribed())
    return Support::no("spectral: a moving-load key on a free skew path (tangential_speed != 0 "
                       "without impactor.path = \"prescribed\") is not solved; use moc");
  if (!(std::abs(v) < a))
    return Support::no("spectral: a moving load at or above the wave speed (|tangential_speed| "
                       ">= a) is not solved (only |v| < a, by the load's rest frame); use moc");
  if (!(scene.impactor.mass > 0)) {
    if (!(scene.impactor.force > 0))
      return Support::no("spectral: a massless point needs a force P > 0");
    return Support::yes();
  }
  if (!(scene.impactor.normal_speed > 0) && !(scene.impactor.force > 0))
    return Support::no("spectral: normal_speed must be positive (or a force P > 0 set down)");
  if (v == 0) return Support::yes();
  return d.supports(boosted_scene(scene));
}

Outcome SpectralSolver::solve(const Scene& scene, const SolverOptions& opt) const {
  if (!scene.moving_load()) return Driven<SpectralDiscretisation>::solve(scene, opt);
  if (const Support s = supports(scene); !s) throw SolverError(s.reason);
  if (!(scene.impactor.mass > 0)) return massless_solve(scene, opt);
  const double v = scene.impactor.tangential_speed;
  if (v == 0) return Driven<SpectralDiscretisation>::solve(scene, opt);
  const auto start = std::chrono::steady_clock::now();
  const double g = lorentz_gamma(scene), x0 = scene.impactor.position;
  Outcome o = Driven<SpectralDiscretisation>::solve(boosted_scene(scene), opt);
  PointState end;
  end.t = o.contact.duration / g;
  end.u0 = o.contact.deflection;
  end.v = o.contact.normal_velocity * g;
  end.l = x0 + v * end.t;
  end.w = v;
  const ContactSummary b = o.contact;
  o.contact = summarize(scene, end, b.ended);
  o.contact.end_reason = b.end_reason.empty() ? o.contact.end_reason : b.end_reason;
  if (b.max_force) o.contact.max_force = *b.max_force * g;
  if (b.min_force) o.contact.min_force = *b.min_force * g;
  o.contact.max_deflection = b.max_deflection;
  o.contact.max_compression = b.max_compression;  // δ: the same event in either frame
  o.contact.energy_lost = b.energy_lost;          // 0: the held spring has no damping
  o.contact.steady_state_deflection = moving_load_steady_deflection(scene);
  for (ContactRecord& c : o.contacts) {
    c.start /= g;
    c.end /= g;
    c.normal_velocity *= g;
    c.tangential_velocity = v;
  }
  if (!o.contacts.empty()) {
    o.contacts.front().restitution = o.contact.restitution;
    o.contacts.front().end = o.contact.duration;
  }
  Trace& tr = o.trace;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    tr.t[i] /= g;
    tr.u0_dot[i] *= g;
    tr.l[i] = x0 + v * tr.t[i];
    tr.l_dot[i] = v;
    tr.contact_force[i] *= g;
  }
  o.snapshots.clear();
  o.diagnostics = {};
  o.diagnostics.balance_checked = false;  // P and the guide do work the boosted run does not count
  o.cost.path += " (in the load's rest frame: Lorentz boost at v, gamma = " + detail::g3(g) + ")";
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

}  // namespace stringimpact::spectral
