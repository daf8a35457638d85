// h0_euler.cpp — the discretisation of h0_euler.hpp.
#include "h0_euler.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/contact.hpp"

namespace h0euler {

using namespace stringimpact;

namespace {

constexpr double kMaxSteps = 1e8;  // a run

// u0, u0', slide l − x0, l', and the string's energy and pseudo-momentum.
using State = std::array<double, 6>;

struct Rhs {
  double mu, a, rho;
  State operator()(const State& y) const {
    const double v = y[1], w = y[3];
    const double acc = -v / mu;         // u0''
    const double c2 = a * a - w * w;    // > 0: the point is slower than the waves
    return {v, acc, w, -mu * acc * acc * w / c2, 2 * rho * a * a * a * v * v / c2,
            2 * rho * a * a * v * v * w / c2};
  }
};

double steps_for(const Scene& scene, double n, double t_run) {
  return std::max(1.0, std::ceil(n * t_run / scene.mass_ratio_time()));
}

}  // namespace

SolverTraits H0EulerDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "modified Euler (explicit midpoint) on the exact h = 0 reduction; infinite string, no "
      "support, any angle (the out-of-tree example)";
  t.description =
      "the modified Euler method (explicit midpoint, order 2) on the exact h = 0 reduction "
      "u0'' = -u0'/mu, l'' = -mu u0''^2 l'/(a^2 - l'^2) (examples/out-of-tree-solver); "
      "infinite string without support only, the run ends at run.t_max";
  t.order = 2;
  t.error_exponents = {2, 3, 4};  // a one-step method that is not symmetric: every power
  t.resolution_unit = "time steps per μ = m/(2ρa)";
  t.order_note = "2 (explicit midpoint), Richardson in 1/n; 1e8 steps a run, refused before working";
  // Every case it cannot do is refused by supports(); nothing to declare in skips.
  return t;
}

Support H0EulerDiscretisation::supports(const Scene& scene) const {
  if (scene.string.support_stiffness != 0)
    return Support::no("h0-euler: the support stiffness k = " +
                       detail::sci(scene.string.support_stiffness) +
                       " is not 0: the h = 0 reduction does not hold; use moc, spectral, "
                       "integral or analytic");
  if (!scene.string.infinite())
    return Support::no("h0-euler: the string has a fixed end: its reflection would reach the "
                       "point, which the h = 0 reduction leaves out; use moc or fd");
  if (!(std::abs(scene.impactor.tangential_speed) < scene.string.wave_speed()))
    return Support::no("h0-euler: |tangential_speed| must be below the wave speed a");
  return Support::yes();
}

int H0EulerDiscretisation::start_resolution(const Scene&) const { return 4; }

WorkModel H0EulerDiscretisation::work_model(const Scene& scene) const {
  WorkModel m;
  m.solver = std::string(name);
  m.unit = "time steps";
  m.limit = kMaxSteps;
  m.limit_note = "";
  // Every run covers [0, run.t_max] (the contact never ends): n steps per mu.
  m.work = [scene](double n, double t_run) { return steps_for(scene, n, t_run); };
  return m;
}

RunResult H0EulerDiscretisation::run(const Scene& scene, int n, RunObserver& obs) const {
  if (const Support s = supports(scene); !s) throw SolverError(s.reason);
  if (!obs.field_times().empty())
    throw SolverError("h0-euler: it integrates the point only and has no field u(x, t) for "
                      "output.snapshot_times; drop them or use another solver");
  const double mu = scene.mass_ratio_time(), a = scene.string.wave_speed();
  const double m = scene.impactor.mass, x0 = scene.impactor.position;
  const double t_max = scene.run.t_max;
  const double steps = steps_for(scene, std::max(n, 1), t_max);
  if (steps > kMaxSteps)
    throw SolverError("h0-euler: refused: resolution " + std::to_string(n) + " needs " +
                      detail::sci(steps) + " time steps, over the limit 1e8");
  const long long N = static_cast<long long>(steps);
  const double dt = t_max / steps;
  const Rhs f{mu, a, scene.string.density};

  const double E0 = initial_energy(scene), P0 = m * scene.impactor.tangential_speed,
               Pscale = momentum_scale(scene);
  RunResult r;
  State y = {0, -scene.impactor.normal_speed, 0, scene.impactor.tangential_speed, 0, 0};
  const auto visit = [&](double t) {
    const PointState p{t, y[0], y[1], x0 + y[2], y[3]};
    const double ep = point_energy(scene, p);
    r.diagnostics.energy_drift = std::max(r.diagnostics.energy_drift, std::abs(ep + y[4] - E0) / E0);
    r.diagnostics.wave_momentum_drift =
        std::max(r.diagnostics.wave_momentum_drift, std::abs(m * y[3] + y[5] - P0) / Pscale);
    if (obs.active()) obs.point(t, p, m * (-y[1] / mu), y[4]);
    return p;
  };
  visit(0);
  for (long long k = 0; k < N; ++k) {
    const State k1 = f(y);
    State mid = y;
    for (int i = 0; i < 6; ++i) mid[i] += 0.5 * dt * k1[i];
    const State k2 = f(mid);
    for (int i = 0; i < 6; ++i) y[i] += dt * k2[i];
    // The last node at t_max exactly: the summary's t* is t_max by definition here.
    r.end = visit(k + 1 == N ? t_max : static_cast<double>(k + 1) * dt);
    if (!(std::abs(y[3]) < a))
      throw SolverError("h0-euler: at resolution " + std::to_string(n) +
                        " the point reached the wave speed (l' = " + detail::sci(y[3]) +
                        "): the steps are too coarse");
  }
  require_finite(r.end, name);
  r.ended = false;  // at h = 0 the contact never ends
  r.work = N;
  r.steps = steps;
  r.event_class = 0;
  return r;
}

}  // namespace h0euler
