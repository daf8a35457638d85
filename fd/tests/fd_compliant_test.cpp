// fd/tests/fd_compliant_test.cpp — fd's compliant head (the explicit piano-hammer coupling,
// fd/fd.hpp): its order measured against the linear spring's closed form and against the
// head's ODE on the infinite h = 0 string, the energy balance of a Hertzian head (and of the
// damping's share), a bounded string against its delay ODE (the images of the ends), and the
// stability limit: where fd refuses, where the limit is real, and that a stiff head converges
// to the rigid contact.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "fd/fd.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
namespace va = stringimpact::validation;

namespace {

// The canonical scene (ρ = T = 1, a = 1, m = 2, μ = 1, v1 = 1) with a compliant head.
si::Scene head_scene(double K, double p, double alpha, double beta, double t_max) {
  si::Scene s = si::canonical_scene(beta, 0, t_max);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = p;
  s.contact.damping = alpha;
  return s;
}

struct HeadRun {
  si::RunResult r;
  si::fd::HeadSummary head;
};
HeadRun raw(const si::Scene& s, int n, bool hold = true) {
  si::RunObserver quiet;
  si::fd::FdDiscretisation d;
  d.hold_coupling_limit = hold;
  HeadRun h;
  h.r = d.run(s, n, quiet, &h.head);
  return h;
}

double order(double coarse, double fine) { return std::log2(coarse / fine); }

// The linear spring (p = 1, α = 0) on the infinite h = 0 string, in closed form. The string
// point under a point force moves with w' = −F/(2ρa), so δ = w − u0 obeys
//   m δ'' + (m K/(2ρa)) δ' + K δ = 0,  δ(0) = 0, δ'(0) = v1:
//   δ = (v1/ω_d) e^(−ζ ω0 t) sin(ω_d t),  ω0² = K/m,  ζ = √(K m)/(4ρa),  ω_d = ω0 √(1 − ζ²).
// The contact ends at δ = 0: t* = π/ω_d; u0'(t*) = −v1 + (K/m)∫δ = v1 e^(−ζπ/√(1−ζ²)); the
// largest compression, where tan(ω_d t) = ω_d/(ζω0):
//   δ_max = (v1/ω0) e^(−(ζ/√(1−ζ²)) atan(√(1−ζ²)/ζ)).
struct SpringEnd {
  double t_star, v_end, delta_max;
};
SpringEnd linear_spring_end(double K, double m, double rho, double a, double v1) {
  const double w0 = std::sqrt(K / m), zeta = std::sqrt(K * m) / (4 * rho * a);
  const double r = std::sqrt(1 - zeta * zeta);
  return {std::numbers::pi / (w0 * r), v1 * std::exp(-zeta * std::numbers::pi / r),
          (v1 / w0) * std::exp(-(zeta / r) * std::atan(r / zeta))};
}

// The head's ODE on a point of the canonical string (ρ = a = 1, m = 2, v1 = 1) with h = 0, by
// RK4 at a fine step: y = (u0, u0', w, lost). The string point under a point force moves with
//   w'(t) = −(1/(2ρa)) [F(t) + Σ_j s_j F(t − d_j)]
// (physics.md: the images of fixed ends, d_j their delays, s_j = ±1 summed per delay; none on
// the infinite string); F = s (1 + α δ'), s = K δ^p, δ' = w' − u0', solved for F. The force is
// continued smoothly past its zero (s odd in δ) so the step across the end keeps its order;
// the end (δ = 0, or F = 0) by cubic Hermite interpolation in that step.
struct Image {
  double delay, weight;
};
// The images of ends at distances dl, dr from the point: x0 + 2kD (+, k ≠ 0) and the mirror
// points at 2dr + 2kD, 2dl + 2kD (−), D = dl + dr, up to delay t_max.
std::vector<Image> images(double dl, double dr, double t_max) {
  std::vector<Image> out;
  const double D = dl + dr;
  for (int k = 0; 2 * k * D < t_max; ++k) {
    if (k > 0) out.push_back({2 * k * D, 2});
    out.push_back({2 * dr + 2 * k * D, -1});
    out.push_back({2 * dl + 2 * k * D, -1});
  }
  return out;
}
struct OdeEnd {
  double t_star, v_end, lost, max_force;
};
OdeEnd head_ode(double K, double p, double alpha, const std::vector<Image>& imgs = {},
                double h = 2e-4) {
  const double m = 2, rho = 1, a = 1;
  std::vector<double> F_hist{0.0};  // F at the steps
  const auto F_past = [&](double t) {  // F(t), cubic through the stored steps (t < now)
    const double s = t / h;
    if (s <= 0) return 0.0;
    const long long j = std::min<long long>(static_cast<long long>(s), F_hist.size() - 3);
    const long long j0 = std::max<long long>(0, j - 1);
    double out = 0;
    for (long long i = j0; i < j0 + 4; ++i) {
      double w = 1;
      for (long long k = j0; k < j0 + 4; ++k)
        if (k != i) w *= (s - k) / static_cast<double>(i - k);
      out += w * F_hist[static_cast<std::size_t>(i)];
    }
    return out;
  };
  struct Eval {
    double F, wdot, ddelta;
  };
  const auto force = [&](double t, const std::array<double, 4>& y) {
    const double delta = y[2] - y[0], v = y[1];
    const double s = K * std::copysign(std::pow(std::abs(delta), p), delta);
    double H = 0;  // the images' share of w'
    for (const Image& im : imgs) H += im.weight * F_past(t - im.delay) / (2 * rho * a);
    // δ' = w' − v = −F/(2ρa) − H − v.
    const double F = s * (1 + alpha * (-H - v)) / (1 + s * alpha / (2 * rho * a));
    const double wdot = -F / (2 * rho * a) - H;
    return Eval{F, wdot, wdot - v};
  };
  const auto rhs = [&](double t, const std::array<double, 4>& y) {
    const Eval e = force(t, y);
    return std::array<double, 4>{y[1], e.F / m, e.wdot,
                                 alpha * K * std::pow(std::max(0.0, y[2] - y[0]), p) * e.ddelta *
                                     e.ddelta};
  };
  std::array<double, 4> y{0, -1, 0, 0};
  double t = 0, max_force = 0;
  for (long long n = 0; n < 100000000; ++n) {
    std::array<double, 4> k1 = rhs(t, y), k2, k3, k4, z;
    for (int i = 0; i < 4; ++i) z[i] = y[i] + 0.5 * h * k1[i];
    k2 = rhs(t + 0.5 * h, z);
    for (int i = 0; i < 4; ++i) z[i] = y[i] + 0.5 * h * k2[i];
    k3 = rhs(t + 0.5 * h, z);
    for (int i = 0; i < 4; ++i) z[i] = y[i] + h * k3[i];
    k4 = rhs(t + h, z);
    std::array<double, 4> y1;
    for (int i = 0; i < 4; ++i) y1[i] = y[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    const Eval e0 = force(t, y), e1 = force(t + h, y1);
    F_hist.push_back(e1.F);
    max_force = std::max(max_force, e1.F);
    const double d0 = y[2] - y[0], d1 = y1[2] - y1[0];
    if (n > 0 && (d1 <= 0 || e1.F <= 0)) {
      // The zero of δ (or of F) in the step: cubic Hermite, then the state there likewise.
      const auto hermite = [h](double f0, double f1, double df0, double df1, double s) {
        const double s2 = s * s, s3 = s2 * s;
        return (2 * s3 - 3 * s2 + 1) * f0 + (s3 - 2 * s2 + s) * h * df0 + (-2 * s3 + 3 * s2) * f1 +
               (s3 - s2) * h * df1;
      };
      const std::array<double, 4> f0 = rhs(t, y), f1 = rhs(t + h, y1);
      const bool by_delta = d1 <= 0;
      double lo = 0, hi = 1;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double val = by_delta ? hermite(d0, d1, e0.ddelta, e1.ddelta, mid)
                                    : e0.F + mid * (e1.F - e0.F);
        (val > 0 ? lo : hi) = mid;
      }
      const double s = 0.5 * (lo + hi);
      return {t + s * h, hermite(y[1], y1[1], f0[1], f1[1], s),
              hermite(y[3], y1[3], f0[3], f1[3], s), max_force};
    }
    y = y1;
    t += h;
  }
  return {t, y[1], y[3], max_force};
}

// The whole energy of a compliant trace row: the string's, the head's kinetic and its spring's.
double trace_energy(const si::Outcome& o, std::size_t i, double K, double p) {
  const double d = std::max(0.0, o.trace.compression[i]);
  return o.trace.string_energy[i] + o.trace.point_energy[i] + K * std::pow(d, p + 1) / (p + 1);
}

}  // namespace

// p = 1, α = 0, K = 2 (ζ = 1/2) on the infinite h = 0 string: t*, u0'(t*) and δ_max against
// the closed form at n = 32 … 512. u0' and δ_max converge at second order, evenly; t* at
// second order too, unevenly at coarse n (measured: t* n² = 0.078, 0.22, 0.10, 0.16, 0.14).
TEST(FdCompliant, LinearSpringMatchesTheClosedFormAtSecondOrder) {
  const double K = 2;
  const SpringEnd ex = linear_spring_end(K, 2, 1, 1, 1);
  const si::Scene s = head_scene(K, 1, 0, 0, 3 * ex.t_star);
  ASSERT_FALSE(s.contact_never_ends());
  const int ns[5] = {32, 64, 128, 256, 512};
  double et[5], ev[5], ed[5];
  for (int k = 0; k < 5; ++k) {
    const HeadRun h = raw(s, ns[k]);
    ASSERT_TRUE(h.r.ended);
    et[k] = std::abs(h.r.end.t - ex.t_star);
    ev[k] = std::abs(h.r.end.v - ex.v_end);
    ed[k] = std::abs(h.head.max_compression - ex.delta_max);
    EXPECT_NEAR(h.head.max_force, K * h.head.max_compression, 1e-12);  // F = K δ at its peak
    EXPECT_EQ(h.head.energy_lost, 0.0);
    std::printf("n %4d: t* %.10f (exact %.10f) error %.2e; u0'(t*) error %.2e; delta_max error "
                "%.2e; energy drift %.2e\n",
                ns[k], h.r.end.t, ex.t_star, et[k], ev[k], ed[k], h.r.diagnostics.energy_drift);
    EXPECT_LT(et[k] * ns[k] * ns[k], 0.3) << ns[k];  // second order, with a bounded constant
  }
  for (int k = 0; k + 1 < 5; ++k) {
    const double pv = order(ev[k], ev[k + 1]), pd = order(ed[k], ed[k + 1]);
    std::printf("orders n = %d -> %d: u0' %.2f, delta_max %.2f, t* %.2f\n", ns[k], ns[k + 1], pv,
                pd, order(et[k], et[k + 1]));
    EXPECT_GT(pv, 1.85);
    EXPECT_LT(pv, 2.2);
    EXPECT_GT(pd, 1.7);
    EXPECT_LT(pd, 2.6);
  }
  EXPECT_LT(ev[4], 2e-7);
  EXPECT_LT(et[4], 1e-6);
}

// The overdamped linear spring (ζ ≥ 1) never lets go on the infinite h = 0 string: fd does
// not look for an end, and reports the state at t_max.
TEST(FdCompliant, OverdampedSpringRunsToTMax) {
  const si::Scene s = head_scene(8, 1, 0, 0, 6);  // ζ = √(8·2)/4 = 1
  ASSERT_TRUE(s.contact_never_ends());
  const HeadRun h = raw(s, 64);
  EXPECT_FALSE(h.r.ended);
  EXPECT_DOUBLE_EQ(h.r.end.t, 6);
  EXPECT_LT(h.r.end.v, 0);  // the head still moves into the string
  EXPECT_TRUE(std::isfinite(h.r.end.u0));
}

// A damped Hertzian head (p = 1.5, α = 0.3) on the infinite h = 0 string against the head's ODE
// (RK4): t*, u0'(t*), the damping's energy and the peak force converge at second order.
TEST(FdCompliant, DampedHertzHeadConvergesToTheOde) {
  const double K = 5, p = 1.5, alpha = 0.3;
  const OdeEnd ex = head_ode(K, p, alpha);
  const si::Scene s = head_scene(K, p, alpha, 0, 3 * ex.t_star);
  const int ns[4] = {32, 64, 128, 256};
  double e[4][4];
  for (int k = 0; k < 4; ++k) {
    const HeadRun h = raw(s, ns[k]);
    ASSERT_TRUE(h.r.ended);
    e[k][0] = std::abs(h.r.end.t - ex.t_star);
    e[k][1] = std::abs(h.r.end.v - ex.v_end);
    e[k][2] = std::abs(h.head.energy_lost - ex.lost);
    e[k][3] = std::abs(h.head.max_force - ex.max_force);
    std::printf("n %3d: t* %.9f (ode %.9f) u0' %.9f (ode %.9f) lost %.9f (ode %.9f) max F %.9f "
                "(ode %.9f); errors %.2e %.2e %.2e %.2e; drift %.2e\n",
                ns[k], h.r.end.t, ex.t_star, h.r.end.v, ex.v_end, h.head.energy_lost, ex.lost,
                h.head.max_force, ex.max_force, e[k][0], e[k][1], e[k][2], e[k][3],
                h.r.diagnostics.energy_drift);
  }
  EXPECT_GT(ex.lost, 0.03);  // the damping takes a real share of the energy ½ m v1² = 1
  for (int q = 0; q < 4; ++q) {
    const double o1 = order(e[1][q], e[3][q]) / 2;  // over two doublings: smooths unevenness
    EXPECT_GT(o1, 1.7) << q;
    EXPECT_LT(o1, 2.5) << q;
  }
  EXPECT_LT(e[3][0], 2e-5);
  EXPECT_LT(e[3][1], 2e-6);
}

// Hertz (p = 1.5, α = 0) on a supported infinite string (β = 1/2): string + ½ m u0'² +
// K δ^(p+1)/(p+1) is conserved to the scheme's second order (the run's largest drift), and the
// trace carries δ with string_energy excluding the head's spring.
TEST(FdCompliant, HertzEnergyIsConservedAtSecondOrder) {
  const double K = 20, p = 1.5;
  const si::Scene s = head_scene(K, p, 0, 0.5, 30);
  double drift[4];
  const int ns[4] = {32, 64, 128, 256};
  for (int k = 0; k < 4; ++k) {
    const HeadRun h = raw(s, ns[k]);
    ASSERT_TRUE(h.r.ended);
    drift[k] = h.r.diagnostics.energy_drift;
    std::printf("n %3d: t* %.9f u0' %.9f energy drift %.3e\n", ns[k], h.r.end.t, h.r.end.v,
                drift[k]);
  }
  EXPECT_GT(order(drift[0], drift[1]), 1.4);  // measured 1.55, then 1.95, 2.08
  for (int k = 1; k + 1 < 4; ++k) {
    EXPECT_GT(order(drift[k], drift[k + 1]), 1.8) << ns[k];
    EXPECT_LT(order(drift[k], drift[k + 1]), 2.3) << ns[k];
  }
  EXPECT_LT(drift[3], 3e-6);

  // The same through the driver, with the trace.
  si::SolverOptions o;
  o.resolution = 128;
  o.record_trace = true;
  const si::Outcome out = si::fd::FdSolver{}.solve(s, o);
  ASSERT_TRUE(out.contact.ended);
  ASSERT_TRUE(out.contact.max_force && out.contact.max_compression && out.contact.energy_lost);
  EXPECT_EQ(*out.contact.energy_lost, 0.0);
  EXPECT_NEAR(*out.contact.max_force, K * std::pow(*out.contact.max_compression, p),
              1e-3 * *out.contact.max_force);
  const si::Trace& tr = out.trace;
  ASSERT_EQ(tr.compression.size(), tr.t.size());
  ASSERT_GT(tr.t.size(), 100u);
  EXPECT_DOUBLE_EQ(tr.t.back(), out.contact.duration);
  EXPECT_EQ(tr.compression.back(), 0.0);
  EXPECT_EQ(tr.compression.front(), 0.0);
  double worst = 0, peak = 0;
  for (std::size_t i = 0; i + 1 < tr.t.size(); ++i) {
    worst = std::max(worst, std::abs(trace_energy(out, i, K, p) - 1.0));
    peak = std::max(peak, tr.compression[i]);
    EXPECT_NEAR(tr.contact_force[i], K * std::pow(std::max(0.0, tr.compression[i]), p), 1e-12);
  }
  EXPECT_LT(worst, 4 * drift[2]);
  EXPECT_NEAR(peak, *out.contact.max_compression, 1e-3 * peak);
  std::printf("trace: %zu rows, largest energy error %.2e, peak compression %.6f\n", tr.t.size(),
              worst, peak);
}

// Strong Hunt–Crossley damping (α = 30) on a supported string (β = 1): the head lets go where
// 1 + α δ' reaches zero, the layer still compressed; the energy the damping took (during the
// contact α K δ^p δ'², and the layer's spring energy where it lets go) is accounted: the
// balance with it closes at second order. α raises the head's stiffness bound (1 + α v1), so
// the stability limit moves up too (n = 86 here).
TEST(FdCompliant, DampingLetsGoCompressedAndItsEnergyIsAccounted) {
  const double K = 20, p = 1.5, alpha = 30;
  const si::Scene s = head_scene(K, p, alpha, 1, 30);
  const si::fd::FdDiscretisation d;
  EXPECT_GT(d.stable_resolution(s), 64);
  EXPECT_THROW(raw(s, 64), si::SolverError);
  const HeadRun c = raw(s, 128), f = raw(s, 512);
  ASSERT_TRUE(c.r.ended && f.r.ended);
  std::printf("alpha 30: t* %.9f / %.9f, u0' %.9f / %.9f, lost %.8f / %.8f, drift %.2e / %.2e\n",
              c.r.end.t, f.r.end.t, c.r.end.v, f.r.end.v, c.head.energy_lost, f.head.energy_lost,
              c.r.diagnostics.energy_drift, f.r.diagnostics.energy_drift);
  EXPECT_GT(f.head.energy_lost, 0.08);
  EXPECT_LT(f.r.diagnostics.energy_drift, 1e-5);
  EXPECT_GT(order(c.r.diagnostics.energy_drift, f.r.diagnostics.energy_drift) / 2, 1.8);
  EXPECT_NEAR(f.head.energy_lost, c.head.energy_lost, 1e-4);
  EXPECT_NEAR(f.r.end.t, c.r.end.t, 1e-4);  // the release converges (measured 2.8e-5)
  EXPECT_NEAR(f.r.end.v, c.r.end.v, 1e-4);
  // The trace: the layer is still compressed at the last row before the release.
  si::SolverOptions o;
  o.resolution = 256;
  o.record_trace = true;
  const si::Outcome out = si::fd::FdSolver{}.solve(s, o);
  ASSERT_GE(out.trace.compression.size(), 2u);
  const double last = out.trace.compression[out.trace.compression.size() - 2];
  std::printf("compression at the last row before the release %.6f\n", last);
  EXPECT_GT(last, 0.05);
  EXPECT_NEAR(*out.contact.energy_lost, f.head.energy_lost, 1e-4);
}

// Bounded strings: a soft Hertzian head stays on past the reflections' return and lets go;
// against the delay ODE (the ends' images, head_ode). Seed 001's canonical string (ends at ±1,
// the point on a node) and ends at −1, +√3 (no simple ratio: the point between two nodes,
// where δ takes the kink under the force, fd.cpp couple_head), undamped and with α = 3 (the
// head then lets go by the damping). The runs end, converge at second order, and keep the
// energy (with the kink's share and the damping's) to second order.
TEST(FdCompliant, BoundedStringsMatchTheDelayOde) {
  const double K = 5, p = 1.5;
  const std::array<std::array<double, 2>, 3> cases{{{1.0, 0.0}, {std::sqrt(3.0), 0.0},
                                                    {std::sqrt(3.0), 3.0}}};
  for (const auto& [right, alpha] : cases) {
    const OdeEnd ex = head_ode(K, p, alpha, images(1.0, right, 20));
    ASSERT_GT(ex.t_star, 2.2);  // the reflections are in it
    si::Scene s = si::canonical_bounded_scene(1.0, 20);
    s.string.right_end = right;
    s.impactor.path = si::PathKind::Prescribed;  // fd's coupling holds the head at x0
    s.contact.law = si::ContactLaw::Hertz;
    s.contact.stiffness = K;
    s.contact.exponent = p;
    s.contact.damping = alpha;
    const int ns[4] = {32, 64, 128, 256};
    double et[4], ev[4], drift[4];
    for (int k = 0; k < 4; ++k) {
      const HeadRun h = raw(s, ns[k]);
      ASSERT_TRUE(h.r.ended);
      et[k] = std::abs(h.r.end.t - ex.t_star);
      ev[k] = std::abs(h.r.end.v - ex.v_end);
      drift[k] = h.r.diagnostics.energy_drift;
      std::printf("ends -1, %.4f, alpha %g, n %3d: t* %.9f (delay ode %.9f) u0' %.9f (%.9f) "
                  "errors %.2e %.2e drift %.2e\n",
                  right, alpha, ns[k], h.r.end.t, ex.t_star, h.r.end.v, ex.v_end, et[k], ev[k],
                  drift[k]);
    }
    EXPECT_GT(order(et[1], et[3]) / 2, 1.7) << right;
    EXPECT_GT(order(ev[1], ev[3]) / 2, 1.7) << right;
    // Measured 2.0, 2.0 and (damped, between nodes) 1.55: unevenly, 2.4e-4 … 3.3e-6 (and
    // 1.1e-8 at n = 4096).
    EXPECT_GT(order(drift[1], drift[3]) / 2, alpha > 0 ? 1.4 : 1.8) << right;
    EXPECT_LT(et[3], 1e-4) << right;
    EXPECT_LT(ev[3], 1e-4) << right;
  }
  // Through the driver with --tol: the estimate covers the error.
  si::Scene s = si::canonical_bounded_scene(1.0, 20);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = p;
  const OdeEnd ex = head_ode(K, p, 0, images(1.0, 1.0, 20));
  si::SolverOptions o;
  o.tol = 1e-4;
  const si::Outcome out = si::fd::FdSolver{}.solve(s, o);
  const double err = std::max(std::abs(out.contact.duration - ex.t_star) / ex.t_star,
                              std::abs(out.contact.normal_velocity - ex.v_end));
  std::printf("--tol 1e-4: t* %.9f u0' %.9f error %.2e estimate %.2e (n = %lld)\n",
              out.contact.duration, out.contact.normal_velocity, err, out.accuracy.error_estimate,
              out.cost.resolution);
  EXPECT_LE(err, out.accuracy.error_estimate);
}

// A stiff head (K = 1000, p = 1, on β = 1): the explicit coupling is stable only from
// stable_resolution and resolves the head's spring from start_resolution (fd.hpp, STABILITY);
// below the limit --resolution is refused with the reason; the --tol levels start where the
// head is resolved and the contact approaches the rigid one (K → ∞).
TEST(FdCompliant, StiffHeadIsResolvedNotExploded) {
  const si::Scene s = head_scene(1000, 1, 0, 1, 10);
  const si::fd::FdDiscretisation d;
  const int n_s = d.stable_resolution(s), n_0 = d.start_resolution(s);
  std::printf("K = 1000: stable from n = %d, --tol starts at %d\n", n_s, n_0);
  // Ω² = Δt² K (1/m + 1/(ρΔx)) with Δx = 1/n, Δt = 1/(2n): ≈ K/(4n); at most 1.8 and 0.25.
  EXPECT_NEAR(n_s, 1000 / (4 * 1.8 * 0.999), 2);
  EXPECT_NEAR(n_0, 1000, 2);
  EXPECT_TRUE(d.supports(s));
  si::SolverOptions below;
  below.resolution = n_s / 2;
  try {
    si::fd::FdSolver{}.solve(s, below);
    ADD_FAILURE() << "a resolution below the stability limit ran";
  } catch (const si::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("stability limit"), std::string::npos) << e.what();
  }
  below.resolution = n_s + 2;  // its check at n_s/2 + 1 is below the limit
  try {
    si::fd::FdSolver{}.solve(s, below);
    ADD_FAILURE() << "a --resolution check below the stability limit ran";
  } catch (const si::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("checks itself"), std::string::npos) << e.what();
  }
  const va::CentralEnd rigid = va::central_impact_end(1.0);
  si::SolverOptions o;
  o.tol = 1e-3;
  const si::Outcome out = si::fd::FdSolver{}.solve(s, o);
  std::printf("K = 1000, --tol 1e-3: t* %.8f (rigid %.8f) u0' %.8f (rigid %.8f) estimate %.2e, "
              "n = %lld, %d levels, max F %.6f, max delta %.3e\n",
              out.contact.duration, rigid.tau_star, out.contact.normal_velocity, rigid.w_dot,
              out.accuracy.error_estimate, out.cost.resolution, out.cost.levels,
              *out.contact.max_force, *out.contact.max_compression);
  ASSERT_TRUE(out.contact.ended);
  EXPECT_GE(out.cost.resolution, n_0);
  // The compliant contact lasts a little longer than the rigid one (~2/K here) …
  EXPECT_GT(out.contact.duration, rigid.tau_star);
  EXPECT_LT(out.contact.duration - rigid.tau_star, 4e-3 + out.accuracy.error_estimate);
  EXPECT_NEAR(out.contact.normal_velocity, rigid.w_dot, 2e-3 + out.accuracy.error_estimate);
  // … and the peak force approaches the rigid one, 2ρa v1 = 2 at t = 0+.
  EXPECT_NEAR(*out.contact.max_force, 2.0, 0.05);
}

// The limit is real: with the guard off, K = 1e4 on β = 1 run on to t = 5 (a snapshot there,
// so the head strikes again after its first, cut-short contact). Above the limit (Ω² ≈ 2.5)
// the chattering contact pumps energy into the string (the balance off by O(1) or more, or the
// run stops with SolverError); inside it (Ω² ≈ 1.56) the balance holds. Never NaN.
TEST(FdCompliant, StabilityLimitIsReal) {
  const si::Scene s = head_scene(1e4, 1, 0, 1, 10);
  struct Snap : si::RunObserver {
    std::vector<double> ts{5.0};
    double max_u = 0;
    bool active() const override { return true; }
    const std::vector<double>& field_times() const override { return ts; }
    int field_points() const override { return 41; }
    void field(std::size_t, si::Snapshot snap) override {
      for (double u : snap.u) max_u = std::max(max_u, std::abs(u));
    }
  };
  si::fd::FdDiscretisation d;
  d.hold_coupling_limit = false;
  const int n_s = d.stable_resolution(s);
  EXPECT_THROW(raw(s, n_s - 1), si::SolverError);  // held: refused below the limit
  const auto drift_at = [&](int n) {
    Snap obs;
    try {
      const si::RunResult r = d.run(s, n, obs);
      std::printf("n %d (Omega^2 %.2f): energy drift %.3g, max |u(x, 5)| %.3g\n", n,
                  2500.0 / n, r.diagnostics.energy_drift, obs.max_u);
      EXPECT_TRUE(std::isfinite(r.end.t) && std::isfinite(r.end.v));
      return r.diagnostics.energy_drift;
    } catch (const si::SolverError& e) {
      std::printf("n %d: %s\n", n, e.what());
      return std::numeric_limits<double>::infinity();
    }
  };
  EXPECT_GT(drift_at(1000), 1.0);     // Ω² ≈ 2.5, past the limit 1.8
  EXPECT_LT(drift_at(1600), 1e-2);    // Ω² ≈ 1.56, inside it
}

// A head too stiff for fd to afford: refused up front, naming the stability limit; skew impact
// refused for the compliant head as for the rigid one. The registry's guard reads the trait.
TEST(FdCompliant, RefusalsSayWhy) {
  const si::fd::FdDiscretisation d;
  EXPECT_TRUE(si::fd::FdDiscretisation::traits().compliant_contact);
  const si::Scene stiff = head_scene(1e12, 1.5, 0, 1, 10);
  const si::Support a = d.supports(stiff);
  EXPECT_FALSE(a);
  EXPECT_NE(a.reason.find("too stiff"), std::string::npos) << a.reason;
  EXPECT_NE(a.reason.find("stable only from resolution"), std::string::npos) << a.reason;
  std::printf("%s\n", a.reason.c_str());
  si::SolverOptions o;
  o.tol = 1e-4;
  EXPECT_THROW(si::fd::FdSolver{}.solve(stiff, o), si::SolverError);
  si::Scene skew = head_scene(10, 1.5, 0, 1, 10);
  skew.impactor.normal_speed = std::cos(0.3);
  skew.impactor.tangential_speed = std::sin(0.3);
  const si::Support b = d.supports(skew);
  EXPECT_FALSE(b);
  EXPECT_NE(b.reason.find("tangential_speed"), std::string::npos) << b.reason;
  EXPECT_TRUE(d.supports(head_scene(10, 1.5, 0.2, 1, 10)));
  si::Scene bounded = si::canonical_bounded_scene(0.5);
  bounded.contact = head_scene(10, 2.5, 0.1, 0, 1).contact;
  EXPECT_TRUE(d.supports(bounded));
  // The rigid contact's summary has no head figures.
  si::SolverOptions r;
  r.resolution = 64;
  r.record_trace = true;
  const si::Outcome rigid = si::fd::FdSolver{}.solve(si::canonical_scene(1, 0, 10), r);
  EXPECT_FALSE(rigid.contact.max_force || rigid.contact.max_compression ||
               rigid.contact.energy_lost);
  EXPECT_TRUE(rigid.trace.compression.empty());
}
