#include "convolution/mass_ends.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>

#include <Eigen/LU>
#include <boost/math/tools/toms748_solve.hpp>

#include "core/solver.hpp"
#include "validation/exact/chebyshev.hpp"

namespace stringimpact::convolution {
namespace {

constexpr std::size_t kMaxBreakpoints = 100000;
constexpr std::size_t kMaxPanels = 100000;
constexpr int kMaxDepth = 24;
constexpr int kSamples = 96;

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

// J1(z y)/y → z/2 as y → 0 (entire in y²).
double j1_over(double h, double y) {
  const double z = h * y;
  if (z < 1e-3) {
    const double z2 = z * z;
    return 0.5 * h * (1 - z2 / 8 * (1 - z2 / 24));
  }
  return ::j1(z) / y;
}

// The antiderivative on [−1, 1] (times `half`, zero at −1) of Σ c_k T_k.
std::vector<double> antiderivative(const std::vector<double>& c, double half) {
  const std::size_t n = c.size();
  std::vector<double> C(n + 1, 0.0);
  const auto at = [&](std::size_t k) { return k < n ? c[k] : 0.0; };
  C[1] = at(0) - 0.5 * at(2);
  for (std::size_t k = 2; k <= n; ++k) C[k] = (at(k - 1) - at(k + 1)) / (2.0 * k);
  double s = 0;
  for (std::size_t k = 1; k <= n; ++k) s += (k % 2 ? -1.0 : 1.0) * C[k];
  C[0] = -s;
  for (double& v : C) v *= half;
  return C;
}

// A x = b by LU with partial pivoting (A is n × n, row-major; b overwritten by x).
void solve_dense(std::vector<double>& A, std::vector<double>& b, int n) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::PartialPivLU<RowMajor> lu(Eigen::Map<const RowMajor>(A.data(), n, n));
  if (!(lu.matrixLU().diagonal().cwiseAbs().minCoeff() > 0))
    throw SolverError("integral: moving mass on ends: singular panel system");
  const Eigen::VectorXd x = lu.solve(Eigen::Map<const Eigen::VectorXd>(b.data(), n));
  std::copy(x.data(), x.data() + n, b.begin());
}

}  // namespace

// cheb_ at 4 points at least: p.nodes < 4 is refused below.
MassEndsMarch::MassEndsMarch(const MassEndsParams& p, double t_max)
    : p_(p), cheb_(std::max(4, p.nodes)) {
  if (!(p.rho > 0 && p.a > 0 && p.h >= 0 && p.mass > 0 && p.force >= 0 && p.v1 >= 0 &&
        std::isfinite(p.h) && std::isfinite(p.mass) && std::isfinite(p.force) &&
        std::isfinite(p.v1) && std::isfinite(p.speed) && std::isfinite(p.x0)))
    throw SolverError("integral: moving mass on ends: rho, a, mass > 0; h, force, v1 >= 0");
  if (!p.left && !p.right) throw SolverError("integral: moving mass on ends: no end");
  if ((p.left && !(*p.left < p.x0)) || (p.right && !(p.x0 < *p.right)))
    throw SolverError("integral: moving mass on ends: x0 must lie strictly between the ends");
  if (!(t_max > 0 && std::isfinite(t_max)))
    throw SolverError("integral: moving mass on ends: t_max must be positive and finite");
  const double a = p.a, v = p.speed;
  if (!(std::abs(v) < a)) throw SolverError("integral: moving mass on ends: |v| >= a");
  if (p.nodes < 4 || p.quad < p.nodes) throw SolverError("integral: moving mass on ends: nodes");
  Z_ = 2 * p.rho * a;
  mu_ = p.mass / Z_;
  gamma_ = std::sqrt((1 - v / a) * (1 + v / a));
  double t_e = std::numeric_limits<double>::infinity();
  if (v > 0 && p.right) t_e = (*p.right - p.x0) / v;
  if (v < 0 && p.left) t_e = (*p.left - p.x0) / v;
  if (!(t_max < t_e))
    throw SolverError("integral: moving mass on ends: t_max = " + num(t_max) +
                      " reaches the end at t = " + num(t_e));
  validation::gauss_legendre(p.quad, glx_, glw_);

  // The images and the breakpoints, as analytic's 5d (validation/exact/images.hpp).
  std::vector<double> br;
  try {
    images_ = validation::path_images(a, v, p.x0, p.left, p.right, t_max, 100000);
  } catch (const std::length_error&) {
    throw SolverError("integral: moving mass on ends: more than 2e5 images before t_max");
  }
  try {
    br = validation::front_arrivals(images_, t_max, 1e-13 * std::max(t_max, mu_), kMaxBreakpoints);
  } catch (const std::length_error&) {
    throw SolverError(
        "integral: moving mass on ends: more than " + std::to_string(kMaxBreakpoints) +
        " breakpoints (front arrivals at the load) before t_max = " + num(t_max) +
        ": the reflections between the load and the end it approaches accumulate at the time "
        "it reaches it; shorten run.t_max");
  }
  n_breaks_ = br.size();
  br.push_back(t_max);

  // Panels: at most μ/2 and 2/h wide (the kernel's oscillation), halved until the tail is met.
  double width = 0.5 * mu_;
  if (p.h > 0) width = std::min(width, 2.0 / p.h);
  if (p.width > 0) width = p.width;
  if (p.refine < 1) throw SolverError("integral: moving mass on ends: refine >= 1");
  // The work, predicted from the panels before any halving: at each panel's N points, every
  // image's finished panels below s_i (and the load's own below α) at Q points each.
  if (p.h > 0) {
    std::vector<double> starts;
    for (std::size_t k = 0; k + 1 < br.size(); ++k) {
      const double lo = br[k], hi = br[k + 1];
      if (!(hi > lo)) continue;
      const int pieces = p.refine * static_cast<int>(std::ceil((hi - lo) / width * (1 - 1e-12)));
      for (int i = 0; i < pieces; ++i) starts.push_back(lo + (hi - lo) * i / pieces);
    }
    double predicted = 0;
    for (std::size_t k = 0; k < starts.size(); ++k) {
      const double t = k + 1 < starts.size() ? starts[k + 1] : t_max;
      double below = static_cast<double>(k);
      for (const validation::PathImage& im : images_) {
        const double S = im.s(t);
        if (S > 0)
          below += static_cast<double>(std::lower_bound(starts.begin(), starts.end(), S) -
                                       starts.begin());
      }
      predicted += below;
    }
    predicted *= static_cast<double>(p.nodes) * p.quad;
    predicted_ = predicted;
    if (predicted > p.max_evals)
      throw SolverError("integral: refused before starting: a mass on a string with ends is "
                        "predicted at ~" + num(predicted) + " kernel evaluations (" +
                        std::to_string(starts.size()) + " panels, " +
                        std::to_string(images_.size()) + " images: the images' sums over the "
                        "history), over the " + num(p.max_evals) + " allowed; lower run.t_max");
  }

  t_stop_ = t_max;
  double Fscale = Z_ * p.v1 + p.force;
  max_force_ = min_force_ = Z_ * p.v1;
  for (std::size_t k = 0; k + 1 < br.size() && !lifted_; ++k) {
    const double lo = br[k], hi = br[k + 1];
    if (!(hi > lo)) continue;
    const int pieces = p.refine * static_cast<int>(std::ceil((hi - lo) / width * (1 - 1e-12)));
    struct Item {
      double a, b;
      int depth;
      double parent;
    };
    std::vector<Item> work;
    for (int i = pieces - 1; i >= 0; --i)
      work.push_back({lo + (hi - lo) * i / pieces,
                      i + 1 == pieces ? hi : lo + (hi - lo) * (i + 1) / pieces, 0,
                      std::numeric_limits<double>::infinity()});
    while (!work.empty() && !lifted_) {
      const auto [pa, pb, depth, parent] = work.back();
      work.pop_back();
      Panel pn;
      const double ratio = build_panel(pa, pb, pn, Fscale);
      if (ratio > p.tail && depth < kMaxDepth && ratio < 0.5 * parent) {
        const double mid = 0.5 * (pa + pb);
        work.push_back({mid, pb, depth + 1, ratio});
        work.push_back({pa, mid, depth + 1, ratio});
        continue;
      }
      tail_ = std::max(tail_, ratio);
      if (panels_.size() >= kMaxPanels)
        throw SolverError("integral: moving mass on ends: more than " +
                          std::to_string(kMaxPanels) + " panels before t_max = " + num(t_max) +
                          "; shorten run.t_max");
      if (!p.hold) {  // lift-off: F below zero at the panel's start, or its first zero inside
        const double f0 = validation::clenshaw(pn.F, -1.0);
        if (pa > 0 && f0 < 0) {
          lifted_ = true;
          t_stop_ = pa;
          break;
        }
        double prev = f0;
        for (int i = 1; i <= kSamples; ++i) {
          const double x = -1 + 2.0 * i / kSamples, f = validation::clenshaw(pn.F, x);
          if (f < 0 && (prev > 0 || (prev == 0 && pa > 0))) {
            std::uintmax_t it = 100;
            const auto fz = [&](double y) { return validation::clenshaw(pn.F, y); };
            const auto r = boost::math::tools::toms748_solve(
                fz, -1 + 2.0 * (i - 1) / kSamples, x, prev, f,
                boost::math::tools::eps_tolerance<double>(52), it);
            t_stop_ = 0.5 * (pa + pb) + 0.25 * (pb - pa) * (r.first + r.second);
            lifted_ = true;
            break;
          }
          prev = f;
        }
      }
      panels_.push_back(std::move(pn));
      const Panel& q = panels_.back();
      const double end = std::min(q.b, t_stop_);
      double prev_t = q.a, prev_v = at(q.a).v;
      for (int i = 0; i <= kSamples; ++i) {
        const double t = q.a + (end - q.a) * i / kSamples;
        const MassEndsState s = at(t);
        max_force_ = std::max(max_force_, s.force);
        min_force_ = std::min(min_force_, s.force);
        if (std::abs(s.u0) > std::abs(max_deflection_)) max_deflection_ = s.u0;
        Fscale = std::max(Fscale, std::abs(s.force));
        // A smooth extreme of u0 inside: the zero of u0' (smooth on the panel), to rounding.
        if (i > 0 && ((prev_v < 0 && s.v > 0) || (prev_v > 0 && s.v < 0))) {
          std::uintmax_t it = 100;
          const auto r = boost::math::tools::toms748_solve(
              [&](double x) { return at(x).v; }, prev_t, t, prev_v, s.v,
              boost::math::tools::eps_tolerance<double>(52), it);
          const double u = at(0.5 * (r.first + r.second)).u0;
          if (std::abs(u) > std::abs(max_deflection_)) max_deflection_ = u;
        }
        prev_t = t;
        prev_v = s.v;
      }
    }
  }
}

const MassEndsMarch::Panel& MassEndsMarch::panel_of(double t) const {
  auto it = std::upper_bound(panels_.begin(), panels_.end(), t,
                             [](double x, const Panel& p) { return x < p.a; });
  if (it != panels_.begin()) --it;
  return *it;
}

static double local(double t, double a, double b) {
  return std::clamp((2 * t - a - b) / (b - a), -1.0, 1.0);
}

double MassEndsMarch::F_at(double t) const {
  const Panel& p = panel_of(t);
  return validation::clenshaw(p.F, local(t, p.a, p.b));
}
double MassEndsMarch::G_at(double t) const {
  if (!(t > 0)) return 0.0;
  const Panel& p = panel_of(t);
  return p.G0 + validation::clenshaw(p.G, local(t, p.a, p.b));
}
double MassEndsMarch::H_at(double t) const {
  if (!(t > 0)) return 0.0;
  const Panel& p = panel_of(t);
  return p.H0 + validation::clenshaw(p.H, local(t, p.a, p.b));
}

template <class K>
double MassEndsMarch::past_integral(double S, const K& k) const {
  double I = 0;
  const int Q = p_.quad;
  for (const Panel& pn : panels_) {
    if (!(pn.a < S)) break;
    if (pn.b <= S) {
      for (int q = 0; q < Q; ++q) I += pn.w[q] * k(pn.s[q]) * pn.Fq[q];
    } else {  // the partial panel [a, S]
      const double half = 0.5 * (S - pn.a), mid = 0.5 * (S + pn.a);
      double J = 0;
      for (int q = 0; q < Q; ++q) {
        const double s = mid + half * glx_[q];
        J += glw_[q] * k(s) * validation::clenshaw(pn.F, local(s, pn.a, pn.b));
      }
      I += half * J;
    }
  }
  return I;
}

// The equation's right side at t from the finished panels (all of them end at or before α).
double MassEndsMarch::explicit_part(double t, double alpha) const {
  const double v = p_.speed, a2 = p_.a * p_.a, h = p_.h;
  double r = Z_ * p_.v1 + p_.force * t / mu_;
  long long ev = 0;
  for (const validation::PathImage& im : images_) {
    double c = 0;
    const double S = im.s(t, &c);
    if (!(S > 0)) continue;
    r -= im.sign * c * F_at(S);
    if (h > 0) {
      const double x = im.off + v * t;
      r += im.sign * h * past_integral(S, [&](double s) {
        const double tau = t - s, D = x - im.V * s, rr = std::abs(D) / p_.a;
        const double y = std::sqrt(std::max(0.0, (tau - rr) * (tau + rr)));
        ++ev;
        return j1_over(h, y) * (tau - D * v / a2);
      });
    }
  }
  if (h > 0 && alpha > 0) {
    const double hk = h * gamma_;
    r += hk * past_integral(alpha, [&](double s) {
      ++ev;
      return ::j1(hk * (t - s));
    });
  }
  evals_ += ev;
  return r;
}

double MassEndsMarch::build_panel(double a, double b, Panel& out, double scale) {
  const int N = p_.nodes, Q = p_.quad;
  const validation::ChebyshevNodes& ch = cheb_;
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a), hk = p_.h * gamma_;
  const double G0 = panels_.empty() ? 0.0 : panels_.back().G0 + validation::clenshaw(panels_.back().G, 1.0);
  const double H0 = panels_.empty() ? 0.0 : panels_.back().H0 + validation::clenshaw(panels_.back().H, 1.0);
  // (I + A/μ − B) F = r − G0/μ, A_jk = ∫_a^{t_j} ℓ_k, B_jk = hγ ∫_a^{t_j} J1(hγ(t_j − s)) ℓ_k.
  std::vector<double> M(N * N, 0.0), rhs(N), l;
  for (int j = 0; j < N; ++j) {
    const double tj = mid + half * ch.x[j];
    rhs[j] = explicit_part(tj, a) - G0 / mu_;
    M[j * N + j] = 1;
    const double hj = 0.5 * (tj - a), mj = 0.5 * (tj + a);
    for (int q = 0; q < Q; ++q) {
      const double s = mj + hj * glx_[q];
      ch.basis((s - mid) / half, l);
      double wq = hj * glw_[q] / mu_;
      if (hk > 0) {
        wq -= hj * glw_[q] * hk * ::j1(hk * (tj - s));
        ++evals_;
      }
      for (int k = 0; k < N; ++k) M[j * N + k] += wq * l[k];
    }
  }
  if (static_cast<double>(evals_) > p_.max_evals)
    throw SolverError("integral: moving mass on ends: over " + num(p_.max_evals) +
                      " kernel evaluations (the images' sums over the history); lower run.t_max");
  solve_dense(M, rhs, N);
  out.a = a;
  out.b = b;
  out.G0 = G0;
  out.H0 = H0;
  out.F = ch.coefficients(rhs);
  out.G = antiderivative(out.F, half);
  out.H = antiderivative(out.G, half);
  // H's constant-G part: G0 (t − a) = G0 half (1 + x) (T0 + T1).
  out.H[0] += G0 * half;
  out.H[1] += G0 * half;
  out.s.resize(Q);
  out.w.resize(Q);
  out.Fq.resize(Q);
  for (int q = 0; q < Q; ++q) {
    out.s[q] = mid + half * glx_[q];
    out.w[q] = half * glw_[q];
    out.Fq[q] = validation::clenshaw(out.F, glx_[q]);
  }
  double fs = 0;
  for (double x : rhs) fs = std::max(fs, std::abs(x));
  const double sc = std::max({scale, fs, 1e-300});
  return validation::chebyshev_tail(out.F) / sc;
}

MassEndsState MassEndsMarch::at(double t) const {
  MassEndsState s;
  s.t = t;
  const double G = G_at(t), H = H_at(t);
  s.u0 = -p_.v1 * t + (H - 0.5 * p_.force * t * t) / p_.mass;
  s.v = -p_.v1 + (G - p_.force * t) / p_.mass;
  s.force = t > 0 ? F_at(t) : Z_ * p_.v1;
  return s;
}

double MassEndsMarch::image_deflection(double t) const {
  if (!(t > 0)) return 0.0;
  const double v = p_.speed, h = p_.h, hk = h * gamma_;
  double W = 0;
  for (const validation::PathImage& im : images_) {
    const double S = im.s(t);
    if (!(S > 0)) continue;
    if (h == 0) {
      W += im.sign * G_at(S);
      continue;
    }
    const double x = im.off + v * t;
    W += im.sign * past_integral(S, [&](double s) {
      const double tau = t - s, D = x - im.V * s, rr = std::abs(D) / p_.a;
      return ::j0(h * std::sqrt(std::max(0.0, (tau - rr) * (tau + rr))));
    });
  }
  W += h == 0 ? G_at(t) : past_integral(t, [&](double s) { return ::j0(hk * (t - s)); });
  return -W / Z_;
}

// The march's parameters of a scene (mass_ends.hpp).
MassEndsParams mass_ends_params(const Scene& scene) {
  MassEndsParams q;
  q.rho = scene.string.density;
  q.a = scene.string.wave_speed();
  q.h = scene.string.support_frequency();
  q.mass = scene.impactor.mass;
  q.force = scene.impactor.force;
  q.v1 = scene.impactor.normal_speed;
  q.speed = scene.impactor.tangential_speed;
  q.x0 = scene.impactor.position;
  q.left = scene.string.left_end;
  q.right = scene.string.right_end;
  q.hold = scene.contact.hold;
  return q;
}

}  // namespace stringimpact::convolution
