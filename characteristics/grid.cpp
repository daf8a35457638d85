// characteristics/grid.cpp — the fitted characteristic grid: one run with a fixed step (the
// class MocGrid); see moc.hpp for the scheme, moc.cpp for the solver that drives it.
#include "characteristics/grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/numerics/budget.hpp"
#include "core/contact.hpp"
#include "core/numerics/roots.hpp"
#include "core/numerics/interpolation.hpp"

namespace stringimpact::characteristics {

// The graded map (moc.hpp): with y = 1 + t/L, z = ln y solves g(z) = z + (e^z − 1)/W − s = 0,
// s = σ/L. g is increasing and convex in z, and both s and ln(1 + W s) bound the root from
// above, so Newton from the smaller of them converges monotonically (to rounding in a few
// iterations; e^z never overflows).
namespace {
// From |x| = 8 on, erf(x) = ±1 and e^{−x²} − 1 = −1 in double (from 6.12 on, measured), so
// both are taken without the calls: the same bits. A refined map is evaluated at every step
// and sums over every stretch, most of them far from t.
constexpr double kErfOne = 8;
double erf_(double x) {
  if (x >= kErfOne) return 1.0;
  if (x <= -kErfOne) return -1.0;
  return std::erf(x);
}
// ∫₀ˣ erf = x erf(x) + (e^{−x²} − 1)/√π.
double erf_integral(double x) {
  if (x >= kErfOne || x <= -kErfOne)
    return x * erf_(x) + -1.0 / std::sqrt(std::numbers::pi);
  return x * std::erf(x) + std::expm1(-x * x) / std::sqrt(std::numbers::pi);
}
}  // namespace

// The refined map (moc.hpp): σ(t) = t + Σ (R − 1) s/2 [E((t − t1)/s) − E(−t1/s)
// − E((t − t2)/s) + E(−t2/s)], E = ∫erf; increasing with 1 ≤ σ' ≤ 1 + Σ(R − 1), so Newton
// safeguarded by bisection inverts it.
static double refined_sigma(const std::vector<Refinement>& rs, double t) {
  double s = t;
  for (const Refinement& r : rs)
    s += (r.R - 1) * 0.5 * r.s *
         (erf_integral((t - r.t1) / r.s) - erf_integral(-r.t1 / r.s) -
          erf_integral((t - r.t2) / r.s) + erf_integral(-r.t2 / r.s));
  return s;
}
static double refined_rate(const std::vector<Refinement>& rs, double t) {
  double d = 1;
  for (const Refinement& r : rs)
    d += (r.R - 1) * 0.5 * (erf_((t - r.t1) / r.s) - erf_((t - r.t2) / r.s));
  return d;
}

double StepMap::peak_refinement() const {
  double top = 1;
  for (const Refinement& r : refine) top += r.R - 1;
  return top;
}

double StepMap::time(double k) const {
  if (refined()) {
    const double target = k * dt;
    const double top = peak_refinement();
    // Newton inside the bracket [lo, hi]; a bisection where Newton leaves the bracket or
    // does not halve |f| (at the stretch's edges σ'' changes sign and plain Newton can
    // alternate between the two sides for ever).
    double lo = target / top, hi = target, t = target,
           f_prev = std::numeric_limits<double>::infinity();
    for (int it = 0; it < 200; ++it) {
      const double f = refined_sigma(refine, t) - target;
      if (f > 0) hi = t; else lo = t;
      double tn = t - f / refined_rate(refine, t);
      if (!(tn > lo && tn < hi) || std::abs(f) > 0.5 * f_prev) tn = 0.5 * (lo + hi);
      f_prev = std::abs(f);
      if (std::abs(tn - t) <= 4e-16 * std::max(std::abs(t), dt) || hi - lo <= 4e-16 * hi) {
        t = tn;
        break;
      }
      t = tn;
    }
    return t;
  }
  if (!graded()) return k * dt;
  const double L = growth_length, W = max_ratio, sg = k * dt / L;
  if (!std::isfinite(W)) return L * std::expm1(sg);
  double z = std::min(sg, std::log1p(W * sg));
  for (int it = 0; it < 60; ++it) {
    const double ez = std::exp(z);
    const double dz = (z + (ez - 1) / W - sg) / (1 + ez / W);
    z -= dz;
    if (!(std::abs(dz) > 1e-16 * std::max(1.0, z))) break;
  }
  return L * std::expm1(z);
}

double StepMap::index(double t) const {
  if (refined()) return refined_sigma(refine, t) / dt;
  if (!graded()) return t / dt;
  const double L = growth_length, W = max_ratio;
  return L * (std::log1p(t / L) + (std::isfinite(W) ? t / (L * W) : 0.0)) / dt;
}

double StepMap::step_at(double t) const {
  if (refined()) return dt / refined_rate(refine, t);
  if (!graded()) return dt;
  const double y = 1 + t / growth_length, W = max_ratio;
  return dt * (std::isfinite(W) ? y * W / (y + W) : y);
}

namespace {

constexpr int kInterp = 8;    // points of the end-of-contact interpolation (degree 7)
constexpr int kMaxOrder = 3;  // kinks tracked: jumps in u_x (order 1), u_xx (2), u_xxx (3)
constexpr int kRing = 10;     // checkpoints kept for rewinding to an event

// A characteristic line carrying a jump in a derivative of u: α = value (moving left) or
// β = value (moving right). Steps land on them, so they lie on grid lines.
struct Kink {
  double value;
  int order;
};

// A field value wanted on a snapshot slice, at characteristic coordinates (α, β).
struct Sample {
  double alpha, beta;
  std::size_t snap, index;
};

// Sorted insertion; a line already present keeps the lower order.
void insert_kink(std::vector<Kink>& v, double value, int order, double eps) {
  if (order > kMaxOrder) return;
  auto it = std::lower_bound(v.begin(), v.end(), value,
                             [](const Kink& k, double x) { return k.value < x; });
  if (it != v.end() && std::abs(it->value - value) <= eps) {
    it->order = std::min(it->order, order);
    return;
  }
  if (it != v.begin() && std::abs(std::prev(it)->value - value) <= eps) {
    std::prev(it)->order = std::min(std::prev(it)->order, order);
    return;
  }
  v.insert(it, Kink{value, order});
}

// Lagrange interpolation and its derivative at x.
std::pair<double, double> lagrange_d(const double* xs, const double* ys, int n, double x) {
  double val = 0, der = 0;
  for (int k = 0; k < n; ++k) {
    double w = 1, dw = 0;
    for (int j = 0; j < n; ++j) {
      if (j == k) continue;
      const double den = xs[k] - xs[j], f = (x - xs[j]) / den;
      dw = dw * f + w / den;
      w *= f;
    }
    val += w * ys[k];
    der += dw * ys[k];
  }
  return {val, der};
}

struct History {
  std::vector<double> t, u0, v, l, w, us;  // nodal values (us: the string at the point)
  std::vector<double> tf, f;               // contact force at mid-steps (0 in flight)
  std::vector<std::size_t> breaks;         // nodes where the point's motion is not smooth
  // A compliant head only (empty otherwise): the compression δ and the energy the damping
  // took at the nodes, the force F at the mid-steps (f holds the end indicator then).
  std::vector<double> d, lost, fc;
  void push(double t_, double u0_, double v_, double l_, double w_, double us_) {
    t.push_back(t_); u0.push_back(u0_); v.push_back(v_); l.push_back(l_); w.push_back(w_);
    us.push_back(us_);
  }
  void truncate(std::size_t nodes) {
    for (auto* x : {&t, &u0, &v, &l, &w, &us}) x->resize(nodes);
    tf.resize(nodes - 1);
    f.resize(nodes - 1);
    if (!d.empty()) { d.resize(nodes); lost.resize(nodes); fc.resize(nodes - 1); }
    while (!breaks.empty() && breaks.back() >= nodes) breaks.pop_back();
  }
  // The smooth piece of nodes [lo, hi) containing node c (breaks split pieces).
  std::pair<int, int> piece(int c) const {
    int lo = 0, hi = static_cast<int>(t.size());
    for (std::size_t b : breaks) {
      const int bi = static_cast<int>(b);
      if (bi <= c) lo = bi;
      else { hi = bi + 1; break; }
    }
    return {lo, hi};
  }
  // The state at `time` by interpolation within the piece [lo, hi) of nodes.
  PointState at(double time, int lo, int hi) const {
    const int n = hi - lo;
    const auto it = std::lower_bound(t.begin() + lo, t.begin() + hi, time);
    const int c = static_cast<int>(it - t.begin()) - lo;
    const int w0 = std::min(kInterp, n);
    return interpolate_state(t, u0, v, l, w, lo + window_start(c, w0, n), w0, time);
  }
  PointState at(double time) const {
    const auto it = std::upper_bound(t.begin(), t.end(), time);
    const int c = std::max(0, static_cast<int>(it - t.begin()) - 1);
    const auto [lo, hi] = piece(c);
    return at(time, lo, hi);
  }
};

// The zero of the contact force between mid-steps k−1 (f > 0) and k (f ≤ 0). The force is
// interpolated within smooth pieces; a break between the two samples (a wave front
// reaching the point) may itself be the end: the force jumps below zero there.
double force_zero(const History& h, int k) {
  // Steps s lie in the piece of node s; samples of one piece are steps [lo, hi−1).
  auto fit = [&](int step) {
    const auto [lo, hi] = h.piece(step);
    const int n = std::max(1, hi - 1 - lo);
    const int w0 = std::min(kInterp, n);
    const int s = lo + window_start(step - lo, w0, n);
    return std::pair{s, w0};
  };
  const double lo_t = h.tf[k - 1], hi_t = h.tf[k];
  const auto [s1, w1] = fit(k - 1);
  const auto [s2, w2] = fit(k);
  auto F1 = [&](double x) { return lagrange(&h.tf[s1], &h.f[s1], w1, x); };
  auto F2 = [&](double x) { return lagrange(&h.tf[s2], &h.f[s2], w2, x); };
  if (h.piece(k - 1) == h.piece(k)) {  // one smooth piece: the window centred on k
    const double flo = F2(lo_t), fhi = F2(hi_t);
    if (!(flo > 0) || fhi > 0) return lo_t + (hi_t - lo_t) * h.f[k - 1] / (h.f[k - 1] - h.f[k]);
    return falling_root(F2, lo_t, hi_t, flo, fhi);
  }
  // A break at node k (time t_k) separates the samples.
  const double tb = h.t[k];
  const double f1b = F1(tb);
  if (f1b <= 0) {
    const double flo = F1(lo_t);
    if (flo > 0) return falling_root(F1, lo_t, tb, flo, f1b);
    return lo_t;
  }
  const double f2b = F2(tb);
  if (f2b <= 0) return tb;  // the force jumps below zero as the front arrives
  const double f2hi = F2(hi_t);
  if (f2hi > 0) return hi_t;
  return falling_root(F2, tb, hi_t, f2b, f2hi);
}

// The end decided at the front arriving at node k: the zero of the force of the piece
// before it, near the front. It may lie a little past the front when this run's force is
// still positive there but the extrapolated one is not (the decision is MocSolver's).
double front_zero(const History& h, int k) {
  const auto [lo, hi] = h.piece(k - 1);
  const int n = std::max(1, hi - 1 - lo);
  const int w0 = std::min(kInterp, n);
  const int s = lo + window_start(k - 1 - lo, w0, n);
  auto F = [&](double x) { return lagrange(&h.tf[s], &h.f[s], w0, x); };
  const double tb = h.t[k], t0 = h.tf[k - 1], span = tb - t0;
  const double fb = F(tb);
  if (fb <= 0) {
    const double f0 = F(t0);
    return f0 > 0 ? falling_root(F, t0, tb, f0, fb) : t0;
  }
  const double t1 = tb + 4 * span, f1 = F(t1);
  if (f1 < 0) return falling_root(F, tb, t1, fb, f1);
  return tb;
}

// The balance laws at a node: the string's and the point's energies, and the residuals,
// signed and relative: (E_string + E_point − E0)/E0 and (m l' + P_string − P0)/(m V0) (the
// second meaningful until a reflection reaches the lines).
struct Balance {
  double t, es, ep, energy, momentum;
};

// The last row and column. Their nodes below jr / jl (GridState) have left the string
// through an end: zero, never written again (jr, jl only grow), so copies of the lines (the
// saved lines of a step, the checkpoints) copy only the live part from jr / jl on
// (copy_live). With an end the lines still hold every node of the run, and whole copies
// (three of each line a step) were most of a long bounded run's time: V0 = a/2 at 80° from
// x0 = 0.5 on ends ∓1 at --tol 1e-6, 28% in memmove and 16% in the kernel.
struct GridLines {
  std::vector<double> row{0.0}, col{0.0};
};

// dst = src on [from, end), dst's size src's; below `from` dst is left as it is (zeros, or a
// checkpoint's stale values that are never read).
void copy_live(std::vector<double>& dst, const std::vector<double>& src, std::size_t from) {
  if (dst.size() != src.size()) dst.resize(src.size());
  from = std::min(from, src.size());
  std::copy(src.begin() + static_cast<std::ptrdiff_t>(from), src.end(),
            dst.begin() + static_cast<std::ptrdiff_t>(from));
}

// The state of a run that a rewind restores (with the lines): the point, the kinks in
// flight, the contact's bookkeeping and the snapshot slices being swept.
struct GridState {
  std::size_t jr = 0, jl = 0;  // first node inside the string on the row / column
  std::size_t scheduled = 0;   // snapshot slices scheduled so far (in time order)
  PointState s;
  double w_dot_prev = 0;
  long long lattice = 1;  // the next regular node is t = map.time(lattice)
  long long cells = 0;    // grid-cell updates
  bool contact = true, armed = false;
  int end_mid = -1, contact_first_step = 0;
  // The balance at the (at most three) nodes after the first contact's force crossed zero,
  // for the residuals at its end (MocRun).
  std::vector<Balance> end_balance;
  int cross_node = -1;  // in flight: the first node where the string is above the point
  // A compliant head: the compression at the last node and the energy the damping has taken.
  double head_delta = 0, head_lost = 0;
  // A moving load: the guide's work v2 Σ I_s ū_x and impulse Σ I_s ū_x so far (I_s the
  // string's impulse on the point over a step, ū_x the step's mean slope).
  double guide_work = 0, guide_impulse = 0;
  std::vector<Kink> in_a, in_b, out_a, out_b;  // incoming (not yet at the point) / outgoing
  std::vector<Sample> right_pending, left_pending;
  std::vector<Snapshot> snaps;  // empty unless snapshots are being taken
};

// Everything a rewind restores: the state, and the lengths of the node lists and the trace.
struct Checkpoint {
  std::size_t nodes = 0, trace_n = 0;
  GridState state;
  GridLines lines;  // the live part (from state.jr / state.jl on)
};

// One run on the fitted grid with step dt: the grid (its node coordinates, the history of
// the point) and the state (GridState, copied to checkpoints and back on a rewind). Each
// step goes through the phases below in order: choose the step, advance the row and the
// column, solve the point step, commit, let the kinks arrive, check the balance, sweep the
// snapshots, then the events (separation, end of contact, new contact).
class MocGrid : GridState, GridLines {
 public:
  MocGrid(const Scene& scene, const StepMap& map, const RunPlan& plan);
  MocRun run();

 private:
  enum class Land { time, alpha, beta };
  enum class Pending { none, separation, recontact };
  static constexpr double inf = std::numeric_limits<double>::infinity();

  // One time step; true once the run is finished.
  bool step(long long steps);
  void check_limits(long long steps) const;
  // The phases of a step.
  void choose_step();
  void advance_lines();
  void advance_fused();
  void advance_both(double Ap, double Bp, bool redo);
  // A line's diamond recurrence, from node j on: S (the old node before j), E and dE (the
  // new one and its d/dA), kA = κA/2; done: nothing left to march (h = 0, or no line).
  struct LineMarch {
    std::size_t j = 1, first = 0;
    double S = 0, E = 0, dE = 0, kA = 0;
    bool done = false;
  };
  // h = 0 with an end: the shift of the line past its first inside node and its d/dA, left
  // for commit to add in the same pass as the correction (shifted: false where none is due).
  struct LineShift {
    bool shifted = false;
    double shift = 0, d = 0;
  };
  LineShift shift_r, shift_l;
  LineMarch start_line(std::vector<double>& line, std::vector<double>& dline,
                       const std::vector<double>& old, const std::vector<double>& coord,
                       std::size_t j_old, double b_old, double b_new,
                       const std::vector<Kink>& kinks, double A0_, LineShift& sh) const;
  void march_line(std::vector<double>& line, std::vector<double>& dline,
                  const std::vector<double>& width, LineMarch& m) const;
  std::pair<double, double> line_at(const std::vector<double>& line,
                                    const std::vector<double>& coord, std::size_t j0, double b,
                                    const std::vector<Kink>& kinks, double x) const;
  void step_point();
  void commit_line(std::vector<double>& line, const std::vector<double>& dline, std::size_t j0,
                   const LineShift& sh, double dA);
  struct PointInputs {  // what the point step reads from the lines, fixed during the step
    double rowN = 0, colN = 0, drowN = 0, dcolN = 0;
  };
  double point_map(double Wc, const PointInputs& in, double& Un, double& Vn);
  double point_map_compliant(double Wc, const PointInputs& in, double& Un, double& Vn);
  double head_force(double d, double dd) const;
  double head_impulse(double dA, double dB, double dC, double dD) const;
  double compliant_zero(int k) const;
  void head_extremes(int last_mid, int last_node, double t_end);
  void load_extremes(double t_end, double u_end, bool ended);
  double string_at(double t) const;
  PointState state_at(double t) const;
  bool iterate_point();
  // The stages of the point step: its start, the fixed-point iteration (the bracketed root
  // where that does not converge).
  void start_point(PointInputs& in);
  bool point_fixed_point(const PointInputs& in, std::string& overshoot);
  bool solve_point_bracketed(const PointInputs& in);
  void sizes(double Wc);
  bool ends_unmoved() const;
  void commit();
  void arrive_kinks();
  void front_reaches_point();
  void take_snapshots();
  void schedule_snapshots();
  void sweep(std::vector<Sample>& pending, double Sample::*sweep_c, double Sample::*pos_c,
             double lo, double width, const std::vector<double>& grid, double pos_width,
             const std::vector<double>& old_line, const std::vector<double>& new_line,
             std::size_t j_in, double b_new);
  // Events.
  void land_forced();
  void separate(std::size_t nd);
  void recontact();
  bool contact_events();
  bool end_contact();
  void record_first_end(const PointState& e, double t_star);
  double end_rounding(double t_star) const;
  void cut_at_t_max();
  bool near_reached_end() const;
  bool reaching_end() const;
  void cut_at_end();
  void flight_events();
  void find_recontact(int nn);
  bool no_further_contact() const;
  void close_contact(const PointState& e, double t_end, bool ended);
  // Kinks leaving the point.
  void add_out_b(double b, int order);
  void add_out_a(double al, int order);
  // Balance and output.
  void staircase(const std::vector<double>& line, const std::vector<double>& coord,
                 std::size_t j0, double b, double& e, double& p) const;
  Balance balance(const PointState& p) const;
  std::pair<double, double> check_balance(const PointState& p);
  void residual_at_end(double t_star);
  bool snapshots_done() const {
    return scheduled == order.size() && right_pending.empty() && left_pending.empty();
  }
  MocRun finish();
  // Checkpoints.
  void save(Checkpoint& c) const;
  void restore(const Checkpoint& c);
  bool rewind_to(double tt);

  // The boundary on the row α (right end) and on the column β (left end).
  double bound_r(double al) const { return has_R ? al - cR : -inf; }
  double bound_l(double be) const { return has_L ? be - cL : -inf; }

  const Scene& scene;
  const RunPlan& plan;
  const StepMap map;
  const double dt;  // the first (smallest) step
  const double rho, a, T, m, h;
  const double kappa;  // u_αβ = −κ u
  // A compliant head (moc.hpp, COMPLIANT HEAD): F = K δ₊^p (1 + α δ′)₊.
  const bool compliant;
  const double Kc, pc, alc;
  // impactor.path = "prescribed" (v2 = 0: supports()): a guide holds l′ at its start value.
  const bool guided;
  const double g;      // 1/μ
  const double t_max, x0, V0;
  // A moving load (Scene::moving_load; moc.hpp, MOVING LOADS): the force P on the point
  // (m u0'' = F − P), a massless point (the string carries F = P), a held (bilateral)
  // contact; vscale the speed scale (V0 unless a load sets it down at rest).
  const bool moving, massless, hold;
  const double Pf, vscale;
  const bool has_R, has_L, bounded;
  // A guided load moving towards a fixed end (moc.hpp, MOVING LOADS, "With fixed ends"): the
  // time it reaches it (internal; ∞ if it never does). The run stops there (cut_at_end).
  double t_reach = std::numeric_limits<double>::infinity();
  // c = 2d/a: a right-moving line β = b reaches the right end at α = b + c_R and comes back
  // as the left-moving line α = b + c_R (odd reflection); likewise at the left end.
  const double cR, cL;
  const double eps;  // lines closer than this are one line
  const bool snapshots;
  const bool go_on;  // rewinds are needed only to go on past the end of a contact
  const long long planned;
  const long long check_every;
  double E0 = 0, P0 = 0, Pscale = 0, f_noise = 0;
  // A moving load: the largest energy scale of the balance so far (its terms can all vanish
  // together: a massless force at rest on a string with ends, h = 0, at a whole period).
  mutable double escale_seen = 0;

  // The grid: node coordinates and cell widths along the point's path, scratch lines.
  std::vector<double> alpha{0.0}, beta{0.0};
  std::vector<double> drow{0.0}, dcol{0.0}, row_save, col_save;
  // With ends, the lines before the step (advance_lines): this step's checkpoint's where one
  // was just taken (the same values: one copy of each line a step instead of two), else
  // row_save / col_save.
  const std::vector<double>* row_prev = &row_save;
  const std::vector<double>* col_prev = &col_save;
  std::vector<double> width_a{0.0}, width_b{0.0};
  std::vector<double> row_old, col_old;  // the lines before the step (snapshots)
  std::vector<std::size_t> order;        // snapshot slices in time order
  std::vector<Checkpoint> ring;

  MocRun out;
  History hist;

  // The run's events (not rewound).
  int end_at_front = -1;  // the end was decided at the front arriving at this node
  double forced_t = -1;   // land on this time (an event found after the fact)
  Pending pending = Pending::none;
  bool first_done = false, complete = false, closed = false;  // closed: past t_max
  int first_class = 0;
  ContactRecord current{0, 0, false, 0, 0, 0, 0, ""};

  // The step under way (set by choose_step, read by the later phases).
  std::size_t N = 0, node = 0;
  int n = 0;
  double t_n = 0, dt_s = 0;
  bool to_lattice = true, hits_forced = false;
  Land land = Land::time;
  double A_fix = 0, B_fix = 0, A0 = 0, B0 = 0;
  double diag_old = 0, br_old = 0, bl_old = 0;
  std::size_t jr_new = 0, jl_new = 0;
  double u0n = 0, vn = 0, wn = 0, U = 0, V = 0, W = 0, A = 0, B = 0, uE = 0, uW = 0;
  double u_str = 0, t_next = 0, force = 0;
  // A compliant step: the string at the new node (Zs), the mid-step compression and its rate.
  double Zs = 0, d_mid = 0, dd_mid = 0;
  // The last point map's mean slope ū_x (a moving load's guide work).
  double ms_last = 0, imp_last = 0;
  // A massless load: u0' at the nodes is the extrapolant of the mid-step differences
  // (U_{n+1} − U_n)/Δt (symmetric, O(Δt²) in even powers), with u0'(0+) = −P/(2ρa).
  std::vector<double> mid_t, mid_d;
};

MocGrid::MocGrid(const Scene& scene_, const StepMap& map_, const RunPlan& plan_)
    : scene(scene_),
      plan(plan_),
      map(map_),
      dt(map_.dt),
      rho(scene.string.density),
      a(scene.string.wave_speed()),
      T(scene.string.tension),
      m(scene.impactor.mass),
      h(scene.string.support_frequency()),
      kappa(0.25 * h * h),
      compliant(scene.contact.compliant()),
      Kc(scene.contact.stiffness),
      pc(scene.contact.exponent),
      alc(scene.contact.damping),
      guided(scene.impactor.prescribed()),
      g(2 * rho * a / m),
      t_max(scene.run.t_max),
      x0(scene.impactor.position),
      V0(scene.impactor.speed()),
      moving(scene.moving_load()),
      massless(scene.impactor.massless()),
      hold(scene.contact.hold || scene.impactor.massless()),
      Pf(scene.impactor.force),
      vscale(scene.speed_scale()),
      has_R(scene.string.right_end.has_value()),
      has_L(scene.string.left_end.has_value()),
      bounded(has_R || has_L),
      cR(has_R ? 2 * (*scene.string.right_end - x0) / a : inf),
      cL(has_L ? 2 * (x0 - *scene.string.left_end) / a : inf),
      eps(1e-7 * dt),
      snapshots(!plan.snapshot_times.empty()),
      go_on(snapshots || (bounded && !plan.first_contact_only)),
      // t_max/dt can exceed any integer (t_max = 1e18): clamp in floating point first.
      planned(static_cast<long long>(
                  std::min(std::ceil(map.index(t_max)), static_cast<double>(kMaxSteps))) +
              kInterp),
      check_every(std::max<long long>(1, planned / 16)) {
  // Room for 256 nodes in the lines and the point's history, growing by doubling past that:
  // reserving the nodes up to t_max (far more than a short contact takes) spreads each line
  // over its own pages, and a fresh process pays for the first touch of every page.
  const std::size_t reserve = static_cast<std::size_t>(std::min<long long>(planned, 256));
  for (auto* v : {&alpha, &beta, &row, &col, &width_a, &width_b}) v->reserve(reserve);
  for (auto* v : {&hist.t, &hist.u0, &hist.v, &hist.l, &hist.w, &hist.us, &hist.tf, &hist.f})
    v->reserve(reserve);

  s = initial_state(scene);
  s.l = 0;  // internal coordinate
  if (guided && moving) {
    const double v = scene.impactor.tangential_speed;
    if (v > 0 && has_R) t_reach = (*scene.string.right_end - x0) / v;
    if (v < 0 && has_L) t_reach = (x0 - *scene.string.left_end) / -v;
  }
  if (massless) {
    s.v = -Pf / (2 * rho * a);  // u(l(t), t)' at 0+: the string's impedance takes P at once
    mid_t.push_back(0);
    mid_d.push_back(s.v);
  }
  hist.push(0, s.u0, s.v, s.l, s.w, s.u0);

  E0 = initial_energy(scene);
  P0 = m * s.w;
  Pscale = momentum_scale(scene);
  f_noise = 1e-12 * m * V0 * g;  // the initial force is m V0/μ
  if (moving) f_noise = 1e-12 * 2 * rho * a * vscale;  // m g = 2ρa (m = 0: no μ)
  // A compliant head: the end indicator δ(1 + αδ′) is a length (scale V0 μ).
  if (compliant) {
    f_noise = 1e-12 * V0 / g;
    hist.d.push_back(0);
    hist.lost.push_back(0);
  }

  add_out_a(0, 1);  // the fronts x = x0 ∓ a t
  add_out_b(0, 1);
  if (plan.record_trace) {
    out.trace.push(0, s.u0, s.v, x0, s.w,
                   compliant ? 0.0 : massless ? Pf : moving ? -2 * rho * a * s.v : -g * m * s.v, 0,
                   0.5 * m * (s.v * s.v + s.w * s.w));
    if (compliant) out.trace.compression.push_back(0);
  }

  // Snapshots: each slice is sampled as rows (right of the point) and columns (left of it)
  // sweep past its samples; bilinear in (α, β) in regular cells, linear next to the point
  // and next to an end.
  snaps.resize(plan.snapshot_times.size());
  for (std::size_t k = 0; k < plan.snapshot_times.size(); ++k) {
    snaps[k].t = plan.snapshot_times[k];
    snaps[k].x.assign(plan.snapshot_points, 0.0);
    snaps[k].u.assign(plan.snapshot_points, 0.0);
  }
  order.resize(plan.snapshot_times.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    return plan.snapshot_times[p] < plan.snapshot_times[q];
  });
  ring.resize(go_on ? kRing : 0);
}

MocRun MocGrid::run() {
  for (long long steps = 0;; ++steps) {
    try {
      if (step(steps)) break;
    } catch (const SolverError& e) {
      // A later contact (after the first has ended: the run's result) cannot be followed,
      // e.g. the point slides onto a fixed end: the first contact stands, the list of
      // contacts stops here and says why.
      if (!first_done || !bounded) throw;
      out.later_failure = e.what();
      complete = false;
      break;
    }
  }
  return finish();
}

bool MocGrid::step(long long steps) {
  check_limits(steps);
  N = row.size() - 1;
  n = static_cast<int>(N);
  if (go_on) save(ring[N % kRing]);
  t_n = hist.t.back();
  choose_step();
  advance_lines();
  step_point();
  commit();
  arrive_kinks();
  if ((static_cast<long long>(node) % check_every) == 0 || plan.record_trace) {
    auto [es, ep] = check_balance(s);
    if (plan.record_trace) {
      out.trace.push(t_next, U, V, s.l + x0, W, force, es, ep);
      if (compliant) out.trace.compression.push_back(head_delta);
    }
  }
  if (snapshots) take_snapshots();
  if (hits_forced) land_forced();

  bool finished = false;
  // A compliant head's end comes at once (contact_events): the balance at the (at most three)
  // nodes before it, where the indicator falls towards its zero within ~4 steps, and the node's
  // δ is still positive (a node past δ = 0 after a step with force has its potential cut to 0).
  if (compliant && contact && !first_done && hist.f.size() >= 2 && head_delta > 0) {
    const double g1 = hist.f[hist.f.size() - 2], g2 = hist.f.back();
    if (g2 > 0 && g2 < g1 && g2 <= 4 * (g1 - g2)) {
      if (end_balance.size() == 3) end_balance.erase(end_balance.begin());
      end_balance.push_back(balance(s));
    }
  }
  if (contact && pending == Pending::none && !closed) finished = contact_events();
  else if (!contact && pending == Pending::none && !complete) flight_events();
  if (!compliant && end_mid >= 0 && !first_done && end_balance.size() < 3)
    end_balance.push_back(balance(s));
  // Done once nothing more is looked for (no further contact, or t_max) and every snapshot
  // slice has been swept.
  if (((complete && !contact) || closed) && (!snapshots || snapshots_done())) finished = true;
  return finished;
}

// Backstops only: MocSolver::solve predicts the work and refuses before it starts
// (refuse_over_work, probe_first_level, the --resolution check at N/2; moc.cpp).
void MocGrid::check_limits(long long steps) const {
  if (static_cast<double>(cells) > plan.max_cells)
    throw SolverError("moc: stopped at t = " + detail::sci(hist.t.back()) + " mu after " +
                      detail::sci(static_cast<double>(cells)) +
                      " grid-cell updates, its budget (the limit is " +
                      detail::sci(cell_limit(scene)) +
                      " a solve): the contact lasts longer than predicted; lower "
                      "run.t_max, or --resolution");
  if (steps >= kMaxSteps)
    throw SolverError("moc: more than " + std::to_string(kMaxSteps) +
                      " time steps needed; raise --tol/lower --resolution or t_max");
}

// The step: to the next regular node, to an event time, or onto an incoming kink.
void MocGrid::choose_step() {
  dt_s = map.time(lattice) - t_n;
  to_lattice = true;
  if (forced_t >= 0) {
    dt_s = forced_t - t_n;
    to_lattice = std::abs(forced_t - map.time(lattice)) <= eps;
  }
  if (dt_s <= eps && forced_t < 0) { ++lattice; dt_s = map.time(lattice) - t_n; }
  if (!contact) w_dot_prev = 0;
  double dl_pred = dt_s * s.w + 0.5 * dt_s * dt_s * w_dot_prev;
  // |l'| < a: the prediction stays inside the light cone. After a very short step (landing
  // just past a kink) w_dot_prev is a difference over that step, noise that can put the
  // prediction past the wave speed: a kink far ahead then looked reachable and the step
  // landed on it, ~17 steps at once (off-centre central impact x0 = 0.3, m = 1.585, at 20
  // steps per mu: the contact's end was stepped over).
  const double dl_max = (1 - 1e-9) * a * dt_s;
  dl_pred = std::clamp(dl_pred, -dl_max, dl_max);
  A0 = dt_s + dl_pred / a;
  B0 = dt_s - dl_pred / a;
  land = Land::time;
  A_fix = 0;
  B_fix = 0;
  {
    const double ta = in_a.empty() ? inf : (in_a.front().value - alpha[N]) / A0;
    const double tb = in_b.empty() ? inf : (in_b.front().value - beta[N]) / B0;
    const double th = std::min(ta, tb);
    if (th <= 1 + 1e-7) {
      to_lattice = th > 1 - 1e-7 && forced_t < 0;  // the kink arrives on the regular node
      // The other cell of the shortened step is predicted for the step's own length
      // (th dt): left at the full step's, the line's linearisation across B0 − B (or
      // A0 − A) spanned the whole step and, after a very short landing, put the slope
      // behind the point off by O(1) (x0 = 0.6, m = 10 at 100 steps per mu: "the point
      // reached the wave speed").
      if (ta <= tb) {
        land = Land::alpha; A_fix = in_a.front().value - alpha[N]; A0 = A_fix; B0 *= ta;
      } else {
        land = Land::beta; B_fix = in_b.front().value - beta[N]; B0 = B_fix; A0 *= tb;
      }
    }
  }
  hits_forced = forced_t >= 0 && land == Land::time;
}

// The new row and column for the predicted cell sizes (A0, B0), with their derivatives.
void MocGrid::advance_lines() {
  diag_old = hist.us.back();
  if (snapshots && !snapshots_done()) { row_old = row; col_old = col; }
  br_old = bound_r(alpha[N]);
  bl_old = bound_l(beta[N]);
  // With ends, the boundary cells may need the lines redone: keep the old ones (step() has
  // just saved them in ring[N % kRing] when go_on).
  if (bounded) {
    if (go_on) {
      row_prev = &ring[N % kRing].lines.row;
      col_prev = &ring[N % kRing].lines.col;
    } else {
      copy_live(row_save, row, jr);
      copy_live(col_save, col, jl);
      row_prev = &row_save;
      col_prev = &col_save;
    }
  }
  jr_new = jr;
  jl_new = jl;
  if (!bounded) advance_fused();
  else advance_both(A0, B0, false);
}

// No ends: no copies. The row and the column in one loop, in place, so that their two
// recurrences' latencies overlap (≈ 1.7× faster than one after the other); for h = 0 the
// diamond rule leaves both unchanged.
void MocGrid::advance_fused() {
  jr_new = jl_new = 0;
  if (drow.size() < N + 1) { drow.resize(2 * N + 2); dcol.resize(2 * N + 2); }
  drow[0] = dcol[0] = 0;
  // h = 0: the lines stay as they are and their d/dA zero (drow and dcol are never written
  // on an infinite string without a support: zero since they were sized), and commit has
  // nothing to correct.
  if (kappa != 0) {
    double Sr = row[0], Er = 0, dEr = 0, Sc = col[0], Ec = 0, dEc = 0;
    const double kA = 0.5 * kappa * A0, kB = 0.5 * kappa * B0;
    for (std::size_t j = 1; j <= N; ++j) {
      const double cr = width_b[j], cc = width_a[j];
      const double Wr = row[j], sr = Er + Wr;
      const double Nr = sr - Sr - kA * cr * sr;
      const double dNr = dEr * (1 - kA * cr) - 0.5 * kappa * cr * sr;
      const double Wc = col[j], sc = Ec + Wc;
      const double Nc = sc - Sc - kB * cc * sc;
      const double dNc = dEc * (1 - kB * cc) - 0.5 * kappa * cc * sc;
      row[j] = Nr; drow[j] = dNr; Sr = Wr; Er = Nr; dEr = dNr;
      col[j] = Nc; dcol[j] = dNc; Sc = Wc; Ec = Nc; dEc = dNc;
    }
  }
}

// With ends: the row and the column from the saved ones, for the cell sizes (Ap, Bp); redo:
// the lines hold a first pass with other sizes, so they are restored first (on the first pass
// they still equal the saved ones).
// The two recurrences run in one loop over their common stretch, so that their latencies
// overlap (as in advance_fused); each node's arithmetic is the same as one line alone.
void MocGrid::advance_both(double Ap, double Bp, bool redo) {
  if (redo) { copy_live(row, *row_prev, jr); copy_live(col, *col_prev, jl); }
  LineMarch r = start_line(row, drow, *row_prev, beta, jr, br_old, bound_r(alpha[N] + Ap),
                           out_b, Ap, shift_r);
  LineMarch c = start_line(col, dcol, *col_prev, alpha, jl, bl_old, bound_l(beta[N] + Bp),
                           out_a, Bp, shift_l);
  jr_new = r.first;
  jl_new = c.first;
  if (!r.done && !c.done) {
    const std::size_t NR = row.size() - 1, NC = col.size() - 1;
    const double kAr = r.kA, kAc = c.kA;
    double Sr = r.S, Er = r.E, dEr = r.dE, Sc = c.S, Ec = c.E, dEc = c.dE;
    std::size_t jr_ = r.j, jc_ = c.j;
    for (; jr_ <= NR && jc_ <= NC; ++jr_, ++jc_) {
      const double cr = width_b[jr_], Wr = row[jr_], sr = Er + Wr;
      const double Nr = sr - Sr - kAr * cr * sr;
      const double dNr = dEr * (1 - kAr * cr) - 0.5 * kappa * cr * sr;
      const double cc = width_a[jc_], Wc = col[jc_], sc = Ec + Wc;
      const double Nc = sc - Sc - kAc * cc * sc;
      const double dNc = dEc * (1 - kAc * cc) - 0.5 * kappa * cc * sc;
      row[jr_] = Nr; drow[jr_] = dNr; Sr = Wr; Er = Nr; dEr = dNr;
      col[jc_] = Nc; dcol[jc_] = dNc; Sc = Wc; Ec = Nc; dEc = dNc;
    }
    r.j = jr_; r.S = Sr; r.E = Er; r.dE = dEr;
    c.j = jc_; c.S = Sc; c.E = Ec; c.dE = dEc;
  }
  if (!r.done) march_line(row, drow, width_b, r);
  if (!c.done) march_line(col, dcol, width_a, c);
}

constexpr double kEndGap = 0.2;

// One-sided interpolation of a line (values at coord[j], j ≥ j0, plus the boundary point
// (b, 0) when b ≥ the piece's start) at x, within the smooth piece between kinks.
std::pair<double, double> MocGrid::line_at(const std::vector<double>& line,
                                           const std::vector<double>& coord, std::size_t j0,
                                           double b, const std::vector<Kink>& kinks,
                                           double x) const {
  double lo = -inf, hi = inf;
  for (const Kink& k : kinks) {
    if (k.value <= x + eps) lo = std::max(lo, k.value);
    else hi = std::min(hi, k.value);
  }
  // Six abscissae from the end (or the piece's start) on, sliding towards x while fewer than
  // two of them lie beyond it: the end moves by a cell of the other family per step, which
  // can be several cells of this one (a point 0.07 aμ from an end at l' = −0.55a: seven), and
  // an interpolant of the six next to the end, extrapolated that far, was off by 0.006.
  std::array<double, 6> xs{}, ys{};
  int np = 0, beyond = 0;
  const auto add = [&](double c, double v) {
    if (np == 6) {
      std::copy(xs.begin() + 1, xs.end(), xs.begin());
      std::copy(ys.begin() + 1, ys.end(), ys.begin());
      np = 5;
    }
    xs[np] = c; ys[np] = v; ++np;
    if (c > x) ++beyond;
  };
  const bool have_end = b >= lo - eps && b > -inf;
  if (have_end) add(b, 0);
  for (std::size_t j = j0; j < line.size() && !(np == 6 && beyond >= 2); ++j) {
    if (coord[j] < lo - eps) continue;
    if (coord[j] > hi + eps) break;
    if (np > 0 && coord[j] <= xs[np - 1] + eps) continue;
    // A node much closer to the end than to the next node would make the interpolant's
    // slope there O(1/gap) times its values' error: the end's value stands for it.
    if (np == 1 && have_end && j + 1 < line.size() && coord[j + 1] <= hi + eps &&
        coord[j] - xs[0] < kEndGap * (coord[j + 1] - coord[j]))
      continue;
    add(coord[j], line[j]);
  }
  if (np == 0) throw SolverError("moc: no grid values next to an end (resolution too coarse)");
  return lagrange_d(xs.data(), ys.data(), np, x);
}

// The new row α_N + A0_ (right of the point) in place, with d/dA, up to the recurrence: the
// boundary cell at the end (first: the first node inside the string; 0 without an end). For
// h = 0 with an end the rest of the line is a shift, left in `sh` for commit (done: nothing to
// march). `old` is the row at α_N. march_line then runs the recurrence.
MocGrid::LineMarch MocGrid::start_line(std::vector<double>& line, std::vector<double>& dline,
                                       const std::vector<double>& old,
                                       const std::vector<double>& coord, std::size_t j_old,
                                       double b_old, double b_new,
                                       const std::vector<Kink>& kinks, double A0_,
                                       LineShift& sh) const {
  const std::size_t NL = line.size() - 1;
  if (dline.size() < NL + 1) dline.resize(2 * NL + 2);
  const bool active = b_new > eps;
  LineMarch m;
  sh = LineShift{};
  if (!active && kappa == 0) {
    std::fill(dline.begin(), dline.begin() + NL + 1, 0.0);
    m.done = true;
    return m;
  }
  m.kA = 0.5 * kappa * A0_;
  m.S = old[0];
  if (active) {
    std::size_t j0 = j_old;
    while (j0 <= NL && coord[j0] <= b_new + eps) ++j0;
    if (j0 + 2 > NL)
      throw EndGapError("moc: the point came within two grid cells of an end at t = " +
                            std::to_string(hist.t.back()) +
                            ": the gap where it turns (or meets the end, possible only with "
                            "u0 -> 0) is narrower than the steps resolve",
                        hist.t.back(), cells);
    // Below j_old the derivatives are never read (commit corrects from the first inside node
    // on); only the nodes that leave the string now are cleared.
    for (std::size_t q = j_old; q < j0; ++q) dline[q] = 0;
    const double bb = std::abs(coord[j0 - 1] - b_new) <= eps ? coord[j0 - 1] : b_new;
    const auto [p, dp] = line_at(old, coord, j_old, b_old, kinks, bb);
    const double cr = coord[j0] - bb, Wr = old[j0];
    const double Nr = Wr - p - m.kA * cr * Wr;
    const double dNr = -dp - 0.5 * kappa * (cr - A0_) * Wr;
    line[j0] = Nr; dline[j0] = dNr;
    m.S = Wr; m.E = Nr; m.dE = dNr;
    m.j = j0 + 1;
    m.first = j0;
    for (std::size_t q = j_old; q < j0; ++q) line[q] = 0;  // now beyond the end
    if (kappa == 0) {
      // h = 0: the diamond rule N_j = N_{j−1} + W_j − W_{j−1} adds the first node's
      // N − W to every node after it, and d/dA is the first node's throughout. No
      // recurrence: commit adds the shift and the correction in one pass (it vectorises, and
      // no rounding is carried along the line); until then only the last node's d/dA is set
      // (the point step reads it) and the nodes past j0 hold the old line (start_point adds
      // the shift to the last one).
      sh.shifted = true;
      sh.shift = Nr - Wr;
      sh.d = dNr;
      dline[NL] = dNr;
      m.done = true;
    }
    return m;
  }
  dline[0] = 0;
  return m;
}

// The diamond recurrence of a line from m.j to its last node.
void MocGrid::march_line(std::vector<double>& line, std::vector<double>& dline,
                         const std::vector<double>& width, LineMarch& m) const {
  const std::size_t NL = line.size() - 1;
  const double kA = m.kA;
  double Sr = m.S, Er = m.E, dEr = m.dE;
  std::size_t j = m.j;
  for (; j <= NL; ++j) {
    const double c = width[j], Wj = line[j], sr = Er + Wj;
    const double Nn = sr - Sr - kA * c * sr;
    const double dNn = dEr * (1 - kA * c) - 0.5 * kappa * c * sr;
    line[j] = Nn; dline[j] = dNn; Sr = Wj; Er = Nn; dEr = dNn;
  }
  m.j = j; m.S = Sr; m.E = Er; m.dE = dEr;
}

// The cell sizes for the point's velocity Wc at the end of the step.
void MocGrid::sizes(double Wc) {
  const double hw = 0.5 * (wn + Wc) / a;  // dl/(a dt)
  if (land == Land::alpha) { A = A_fix; dt_s = A / (1 + hw); B = dt_s * (1 - hw); }
  else if (land == Land::beta) { B = B_fix; dt_s = B / (1 - hw); A = dt_s * (1 + hw); }
  else { A = dt_s * (1 + hw); B = dt_s * (1 - hw); }
}

// The implicit point step; with ends, redone (at most twice) if its cell sizes move an end
// across a node.
void MocGrid::step_point() {
  u0n = s.u0;
  vn = s.v;
  wn = s.w;
  U = u0n; V = vn; W = wn; A = A0; B = B0; uE = 0; uW = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!iterate_point()) throw SolverError("moc: the implicit point step did not converge");
    sizes(W);
    // The ends' boundary cells depend on the cell sizes through the first inside node:
    // if the final sizes move an end across a node, redo the lines with them.
    if (!bounded) break;
    if (ends_unmoved()) break;
    A0 = A; B0 = B;
    advance_both(A0, B0, true);
  }
  if (land == Land::alpha) A = A_fix;
  if (land == Land::beta) B = B_fix;
}

// The point cell's two triangles, with a support (κ > 0): their corrections (corr_p, corr_m)
// at the string's value u_mid on the path's midpoint, and the sliver between the fitted and
// the true path (`sliver`, per unit u). Zero without a support.
// The two triangles of D_n carry the regular cells' error density, not the exact
// integral: the diamond rule's (E + W)/2 errs by A B (−A² u_αα/12 + A B u_αβ/4
// − B² u_ββ/12) a cell, the triangles' vertex rule by −(A B/24)(A² u_αα + A B u_αβ
// + B² u_ββ); the triangles summed along the point's path are a strip of width O(Δt)
// that the cells' Δt² error density does not cover, so an exact triangle leaves a Δt³
// term in the global error. With the cells' density on the triangles the correction is
// −(A² B²/6) u_αβ = (κ A² B²/6) u, from the first step on, and on an infinite string the
// error expands in Δt², Δt⁴, … (MocOrder.NoThirdOrderTermOnAnInfiniteString checks that
// the Δt³ coefficient vanishes; docs/notes/moc.md has the fits).
inline void triangle_corrections(double kappa, double A, double B, double sliver, double u_mid,
                                 double& corr_p, double& corr_m) {
  if (!(kappa > 0)) return;
  corr_p = corr_m = kappa * A * A * B * B * (1.0 / 6) * u_mid;
  corr_p -= sliver * u_mid;
  corr_m += sliver * u_mid;
}

// The fixed-point iteration of the point step in (U, V, W) and the cell sizes (A, B);
// false if it did not converge. In flight the point moves freely.
// The point step's map W ↦ W' at the trial l'(t_{n+1}) = Wc: the cell sizes for Wc, the
// diamond values uE, uW on the point's characteristics, u0' and u0 from the impulse balance
// (Un, Vn), and l' from l'' = −u0''⟨u_x⟩ with the one-sided slopes from the incoming
// values. Its fixed point is the step.
double MocGrid::point_map(double Wc, const PointInputs& in, double& Un, double& Vn) {
  if (compliant) return point_map_compliant(Wc, in, Un, Vn);
  sizes(Wc);
  if (!(A > 0) || !(B > 0))
    throw SolverError("moc: the point reached the wave speed (|l'| ≥ a)");
  // Reciprocals once: 9 divisions an evaluation instead of 27 (the map is the point step's
  // inner loop).
  const double iA = 1 / A, iB = 1 / B, inv_a = 1 / a;
  uE = in.rowN + in.drowN * (A - A0);
  uW = in.colN + in.dcolN * (B - B0);
  const double kAB = kappa * A * B;
  double corr_p = 0, corr_m = 0;
  triangle_corrections(kappa, A, B, -(Wc - wn) * dt_s * dt_s * (1.0 / 6) * inv_a,
                       0.5 * (u0n + U), corr_p, corr_m);
  const double k6 = kAB * (1.0 / 6);
  const double X = uE + uW - u0n - k6 * (2 * u0n + uE + uW) - kappa * (corr_p + corr_m);
  const double cc = 1 + 2 * k6;
  if (massless) {
    // The string carries F = P at the point: 2ρa (X − cc U) = P Δt (the rigid identity with
    // the point's impulse fixed); V only carries the iteration (commit sets u0').
    Un = (X - Pf * dt_s / (2 * rho * a)) / cc;
    Vn = 2 * (Un - u0n) / dt_s - vn;
  } else if (Pf != 0) {
    // m Δu0' = 2ρa (X − cc U) − P Δt.
    Vn = (vn + g * X - g * cc * (u0n + 0.5 * dt_s * vn) - Pf * dt_s / m) /
         (1 + 0.5 * g * cc * dt_s);
    Un = u0n + 0.5 * dt_s * (vn + Vn);
  } else {
    Vn = (vn + g * X - g * cc * (u0n + 0.5 * dt_s * vn)) / (1 + 0.5 * g * cc * dt_s);
    Un = u0n + 0.5 * dt_s * (vn + Vn);
  }
  const double p_in = (uE - u0n - k6 * (u0n + uE + Un) - kappa * corr_p) * iA;
  const double q_in = (uW - u0n - k6 * (u0n + uW + Un) - kappa * corr_m) * iB;
  const double vh = 0.5 * (vn + Vn), wh = 0.5 * (wn + Wc);
  const double cp = 1 + wh * inv_a, cm = 1 - wh * inv_a;
  // ((2p − v)/cm + (v − 2q)/cp)/2a over one division
  const double mean_slope =
      0.5 * ((2 * p_in - vh) * cp + (vh - 2 * q_in) * cm) / (cm * cp) * inv_a;
  ms_last = mean_slope;
  if (guided) return wn;
  // m l'' = −F ū_x with F the string's force, m u0'' + P.
  return Pf != 0 ? wn - (Vn - vn + Pf * dt_s / m) * mean_slope : wn - (Vn - vn) * mean_slope;
}

// ---- the compliant head (moc.hpp, COMPLIANT HEAD) --------------------------------------

// F = K δ₊^p (1 + α δ′)₊.
double MocGrid::head_force(double d, double dd) const {
  if (hold) return Kc * d;  // a held linear spring (p = 1, α = 0: core validates)
  if (!(d > 0)) return 0;
  const double damp = 1 + alc * dd;
  return damp > 0 ? Kc * std::pow(d, pc) * damp : 0.0;
}

// The step's impulse I = Δt F(δ, δ′) at the mid-step, δ = dA − dB I, δ′ = dC − dD I
// (dB, dD > 0): G(I) = I − Δt F(…) rises from G(0) ≤ 0 to G(I_hi) = I_hi > 0 at the first I
// where F vanishes; bracketed Newton (bisection where a Newton step leaves the bracket).
double MocGrid::head_impulse(double dA, double dB, double dC, double dD) const {
  // A held linear spring: I = Δt K (dA − dB I), linear.
  if (hold) return dt_s * Kc * dA / (1 + dt_s * Kc * dB);
  const double F0 = head_force(dA, dC);
  if (!(F0 > 0)) return 0;
  double lo = 0, hi = dA / dB;
  if (alc > 0) hi = std::min(hi, (1 + alc * dC) / (alc * dD));
  double I = std::min(dt_s * F0, 0.5 * hi);
  for (int it = 0; it < 200; ++it) {
    const double d = dA - dB * I, dd = dC - dD * I;
    const double G = I - dt_s * head_force(d, dd);
    if (G == 0) return I;
    (G < 0 ? lo : hi) = I;
    double dG = 1;
    if (d > 0 && 1 + alc * dd > 0)
      dG += dt_s * Kc *
            (pc * std::pow(d, pc - 1) * dB * (1 + alc * dd) + std::pow(d, pc) * alc * dD);
    double next = I - G / dG;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - I) <= 1e-16 * std::abs(I) || hi - lo <= 4e-16 * hi) return next;
    I = next;
  }
  return I;
}

// The point step's map for a compliant head. The string's value at the new node, Zs, and
// the head's u0 are separate unknowns: the diamond defect of D_n is the impulse on the
// string, 2ρa [u_E + u_W − W_n − Zs − (h²/4)∫∫u] = I, and the head takes it,
// m (u0'_{n+1} − u0'_n) = I, with I = Δt F at the mid-step (δ = (W_n + Zs)/2 − (u0_n +
// u0_{n+1})/2, δ′ = (Zs − W_n)/Δt − (u0'_n + u0'_{n+1})/2: implicit midpoint, symmetric in
// time). All linear in I but the force law: a scalar root (head_impulse). l'' = −F ū_x/m as
// in the rigid step, the point's velocity along its path being the string's (Zs − W_n)/Δt.
double MocGrid::point_map_compliant(double Wc, const PointInputs& in, double& Un, double& Vn) {
  sizes(Wc);
  if (!(A > 0) || !(B > 0))
    throw SolverError("moc: the point reached the wave speed (|l'| ≥ a)");
  const double iA = 1 / A, iB = 1 / B, inv_a = 1 / a;
  uE = in.rowN + in.drowN * (A - A0);
  uW = in.colN + in.dcolN * (B - B0);
  const double Wn0 = diag_old;  // the string at P_n
  const double kAB = kappa * A * B;
  double corr_p = 0, corr_m = 0;  // as in point_map, on the string's values at the point
  triangle_corrections(kappa, A, B, -(Wc - wn) * dt_s * dt_s * (1.0 / 6) * inv_a,
                       0.5 * (Wn0 + Zs), corr_p, corr_m);
  const double k6 = kAB * (1.0 / 6);
  const double X = uE + uW - Wn0 - k6 * (2 * Wn0 + uE + uW) - kappa * (corr_p + corr_m);
  const double cc = 1 + 2 * k6;
  // Zs = (X − I/(2ρa))/cc.
  const double z0 = X / cc, zI = 1 / (2 * rho * a * cc);
  double dA = 0.5 * (Wn0 + z0) - u0n - 0.5 * dt_s * vn, dB = 0.5 * zI + 0.25 * dt_s / m;
  double dC = (z0 - Wn0) / dt_s - vn, dD = zI / dt_s + 0.5 / m;
  if (Pf != 0) {  // m Δu0' = I − P Δt: the head's mid-step position and speed shift
    dA += 0.25 * dt_s * dt_s * Pf / m;
    dC += 0.5 * dt_s * Pf / m;
  }
  const double I = head_impulse(dA, dB, dC, dD);
  Zs = z0 - zI * I;
  d_mid = dA - dB * I;
  dd_mid = dC - dD * I;
  Vn = Pf != 0 ? vn + (I - Pf * dt_s) / m : vn + I / m;
  Un = u0n + 0.5 * dt_s * (vn + Vn);
  const double p_in = (uE - Wn0 - k6 * (Wn0 + uE + Zs) - kappa * corr_p) * iA;
  const double q_in = (uW - Wn0 - k6 * (Wn0 + uW + Zs) - kappa * corr_m) * iB;
  const double vh = (Zs - Wn0) / dt_s, wh = 0.5 * (wn + Wc);
  const double cp = 1 + wh * inv_a, cm = 1 - wh * inv_a;
  const double mean_slope =
      0.5 * ((2 * p_in - vh) * cp + (vh - 2 * q_in) * cm) / (cm * cp) * inv_a;
  ms_last = mean_slope;
  imp_last = I;
  return guided ? wn : wn - (I / m) * mean_slope;
}

// The end of a compliant contact: the zero of the indicator δ(1 + αδ′) between mid-steps
// k − 1 (> 0) and k (≤ 0), on the degree ≤ 7 extrapolant of the samples up to k − 1 (sample
// k comes from a step past the zero, taken without force: not the smooth solution's).
// A front reaching the head at node k, between the two samples (a string with an end): the
// extrapolant of the piece before it holds up to t_k; a zero past t_k is the linear one
// between the indicator at t_k (δ_k for α = 0; with damping the piece before's value) and
// sample k.
double MocGrid::compliant_zero(int k) const {
  const double lo_t = hist.tf[k - 1], hi_t = hist.tf[k];
  const int first = std::max(contact_first_step, hist.piece(k - 1).first);
  const int w0 = std::min(kInterp, k - first);
  const double f_lo = hist.f[k - 1], f_hi = hist.f[k];
  const auto linear = [&] { return lo_t + (hi_t - lo_t) * f_lo / (f_lo - f_hi); };
  const bool front = hist.piece(k - 1) != hist.piece(k);
  const double tb = hist.t[k];
  const auto past_front = [&](double g_b) {
    if (!(g_b > 0)) return tb;
    return tb + (hi_t - tb) * g_b / (g_b - f_hi);
  };
  if (w0 < 2) {
    if (front && f_lo > 0) return past_front(alc > 0 ? f_lo : hist.d[k]);
    return linear();
  }
  const int s0 = k - w0;
  auto F = [&](double x) { return lagrange(&hist.tf[s0], &hist.f[s0], w0, x); };
  if (front) {
    const double Fb = F(tb);
    if (Fb <= 0) return falling_root(F, lo_t, tb, f_lo, Fb);
    return past_front(alc > 0 ? Fb : hist.d[k]);
  }
  const double Fhi = F(hi_t);
  if (!(Fhi <= 0)) return linear();
  return falling_root(F, lo_t, hi_t, f_lo, Fhi);
}

// The largest force and compression over the first contact (samples up to mid-step
// last_mid, node last_node), refined on the degree ≤ 7 interpolant around the largest sample
// (golden section over its neighbours), and the damping's loss at t_end (one-sided).
void MocGrid::head_extremes(int last_mid, int last_node, double t_end) {
  const auto peak = [&](const std::vector<double>& x, const std::vector<double>& y, int last) {
    if (last < 0) return 0.0;
    int i = 0;
    for (int j = 1; j <= last; ++j)
      if (y[j] > y[i]) i = j;
    double best = y[i];
    if (i > 0 && i < last) {
      const int w0 = std::min(kInterp, last + 1);
      const int s0 = window_start(i, w0, last + 1);
      const auto Y = [&](double t) { return lagrange(&x[s0], &y[s0], w0, t); };
      double lo = x[i - 1], hi = x[i + 1];
      const double gr = 0.5 * (std::sqrt(5.0) - 1);
      for (int it = 0; it < 100 && hi - lo > 1e-15 * std::abs(hi); ++it) {
        const double c = hi - gr * (hi - lo), d = lo + gr * (hi - lo);
        if (Y(c) > Y(d)) hi = d; else lo = c;
      }
      best = std::max(best, Y(0.5 * (lo + hi)));
    }
    return best;
  };
  out.max_force = peak(hist.tf, hist.fc, std::min(last_mid, static_cast<int>(hist.fc.size()) - 1));
  out.max_compression = peak(hist.t, hist.d, last_node);
  const int w0 = std::min(kInterp, last_node + 1);
  out.energy_lost = alc > 0 ? lagrange(&hist.t[last_node + 1 - w0], &hist.lost[last_node + 1 - w0],
                                       w0, t_end)
                            : 0.0;
}

// A moving load's extremes over the first contact, up to t_end (moc.hpp, MOVING LOADS): the
// force samples at the mid-steps (a lift-off: those before the zero, and the zero itself) and
// the string under the load at the nodes and at the end (u_end). The largest force of a
// compliant head is head_extremes' (refined on the interpolant).
// The point's state at t (in contact to t_max): the nodes' interpolant (History::at). A
// massless load's u0' there is the derivative of u0's degree ≤ 7 interpolant, centred on t
// where the nodes allow (the run goes kInterp/2 steps past t_max): its error, O(Δt⁷) with a
// tiny constant, stays below the levels' (the nodes' u0', extrapolated from the mid-step
// differences, carries a one-sided O(Δt⁴), Δt⁵, … that the even Richardson exponents
// do not model: measured 7× above the estimate at h t = 100).
PointState MocGrid::state_at(double t) const {
  PointState e = hist.at(t);
  if (!massless) return e;
  const auto it = std::upper_bound(hist.t.begin(), hist.t.end(), t);
  const int c = std::max(0, static_cast<int>(it - hist.t.begin()) - 1);
  const auto [lo, hi] = hist.piece(c);
  const int n_ = hi - lo, w0 = std::min(kInterp, n_);
  if (w0 < 2) return e;
  const int s0 = lo + window_start(c - lo, w0, n_);
  e.v = lagrange_d(&hist.t[s0], &hist.u0[s0], w0, t).second;
  return e;
}

// The string under the point at time t: the nodes' values, interpolated within their piece.
double MocGrid::string_at(double t) const {
  const auto it = std::upper_bound(hist.t.begin(), hist.t.end(), t);
  const int c = std::max(0, static_cast<int>(it - hist.t.begin()) - 1);
  const auto [lo, hi] = hist.piece(c);
  const int n_ = hi - lo, w0 = std::min(kInterp, n_);
  return lagrange(&hist.t[lo + window_start(c - lo, w0, n_)],
                  &hist.us[lo + window_start(c - lo, w0, n_)], w0, t);
}

void MocGrid::load_extremes(double t_end, double u_end, bool ended) {
  // The extreme of sg·y over samples [0, n) (sg = ±1, or 0: of |y|), refined on the degree ≤ 7
  // interpolant around the extreme sample (golden section over its neighbours), as
  // head_extremes does, so that it is smooth in Δt like the answer (a --tol solve
  // extrapolates it over the levels, MocState::finish).
  const auto extreme = [](const std::vector<double>& x, const std::vector<double>& y, int n,
                          int sg, bool refine = true) {
    const auto key = [sg](double v) { return sg == 0 ? std::abs(v) : sg * v; };
    int i = 0;
    for (int j = 1; j < n; ++j)
      if (key(y[j]) > key(y[i])) i = j;
    double best = n > 0 ? y[i] : 0.0;
    if (refine && i > 0 && i + 1 < n) {
      const int w0 = std::min(kInterp, n), s0 = window_start(i, w0, n);
      const auto Y = [&](double t) { return lagrange(&x[s0], &y[s0], w0, t); };
      double l0 = x[i - 1], h0 = x[i + 1];
      const double gr = 0.5 * (std::sqrt(5.0) - 1);
      for (int it = 0; it < 100 && h0 - l0 > 1e-15 * std::abs(h0); ++it) {
        const double c = h0 - gr * (h0 - l0), d = l0 + gr * (h0 - l0);
        if (key(Y(c)) > key(Y(d))) h0 = d; else l0 = c;
      }
      const double yy = Y(0.5 * (l0 + h0));
      if (key(yy) > key(best)) best = yy;
    }
    return best;
  };
  // The force at 0+: P on a massless load, 2ρa v1 on the rigid point (the string's impedance
  // against u0'(0) = −v1), 0 on a compliant head.
  const double f0 = massless ? Pf : compliant ? 0.0 : 2 * rho * a * scene.impactor.normal_speed;
  const std::vector<double>& f = compliant ? hist.fc : hist.f;
  int nf = static_cast<int>(f.size());
  if (ended && end_mid >= 0) nf = std::min(nf, end_mid);  // a lift-off: the samples before
  while (nf > 0 && hist.tf[nf - 1] > t_end) --nf;
  // A rigid mass with an end: its force jumps where a reflection arrives (the mass reflects
  // the front), and an interpolant across the jump overshoots (measured: max_force 532 and
  // 125 at n = 64, 128 where the sup is 11.19): the samples themselves, not refined.
  const bool smooth = scene.string.infinite() || compliant || massless;
  double fmin = std::min(f0, extreme(hist.tf, f, nf, -1, smooth));
  double fmax = std::max(f0, extreme(hist.tf, f, nf, 1, smooth));
  if (nf == 0) fmin = fmax = f0;
  if (ended) {
    fmin = std::min(fmin, 0.0);
    fmax = std::max(fmax, 0.0);
  } else if (nf >= 2 && smooth) {  // the force at t_end itself, from the samples before it
    const int w0 = std::min(kInterp, nf);
    const double fe = lagrange(&hist.tf[nf - w0], &f[nf - w0], w0, t_end);
    fmin = std::min(fmin, fe);
    fmax = std::max(fmax, fe);
  }
  if (massless) fmin = fmax = Pf;  // the string carries P itself
  out.min_force = fmin;
  if (!compliant) out.max_force = fmax;
  int nodes = 0;
  while (nodes < static_cast<int>(hist.t.size()) && hist.t[nodes] <= t_end) ++nodes;
  double dmax = extreme(hist.t, hist.us, nodes, 0);
  if (std::abs(u_end) > std::abs(dmax)) dmax = u_end;
  out.max_deflection = dmax;
}

// The point step: its start, the fixed-point iteration, and where that does not converge
// the bracketed root. True once solved.
bool MocGrid::iterate_point() {
  PointInputs in;
  start_point(in);
  std::string overshoot;  // an iterate past the wave speed: the fixed point overshot
  bool converged = !contact || point_fixed_point(in, overshoot);
  if (contact && !converged) {
    converged = solve_point_bracketed(in);
    if (!converged && !overshoot.empty()) throw SolverError(overshoot);
  }
  return converged;
}

// The point step's start: the lines' values at the point (fixed during the step), and W, U,
// V from the last node (in contact: from the quadratic through the last three where it
// applies); out of contact the lines' values at the point are the step's.
void MocGrid::start_point(PointInputs& in) {
  in.rowN = shift_r.shifted ? row[N] + shift_r.shift : row[N];
  in.colN = shift_l.shifted ? col[N] + shift_l.shift : col[N];
  in.drowN = drow[N];
  in.dcolN = dcol[N];
  W = contact ? wn + dt_s * w_dot_prev : wn;
  double Vq = inf;  // V's start from the same quadratic
  // Within a smooth piece of the contact, the quadratic through the last three nodes: its
  // O(Δt³) start saves an iteration of the O(Δt²) linear one (the map contracts by ~Δt²:
  // 1e-3 at 48 steps per μ on the default scene, about 5 iterations a step before).
  if (const int c = static_cast<int>(hist.t.size()) - 1;
      contact && c >= 2 && c - 2 >= contact_first_step &&
      (hist.breaks.empty() || static_cast<int>(hist.breaks.back()) + 2 <= c)) {
    const double Wq = lagrange(&hist.t[c - 2], &hist.w[c - 2], 3, t_n + dt_s);
    if (std::abs(Wq) < (1 - 1e-9) * a) W = Wq;
    Vq = lagrange(&hist.t[c - 2], &hist.v[c - 2], 3, t_n + dt_s);
  }
  U = u0n + dt_s * vn; V = vn;
  if (std::isfinite(Vq)) { V = Vq; U = u0n + 0.5 * dt_s * (vn + Vq); }
  Zs = diag_old;
  if (!contact) {
    sizes(wn);
    uE = in.rowN + in.drowN * (A - A0);
    uW = in.colN + in.dcolN * (B - B0);
    U = u0n + dt_s * vn;
    // A weight on the point (a string with an end follows the flight): m u0'' = −P, exact.
    if (Pf != 0 && m > 0) {
      V = vn - Pf * dt_s / m;
      U = u0n + 0.5 * dt_s * (vn + V);
    }
  }
}

// The fixed-point iteration of the point step in contact (point_map), with Aitken jumps;
// true once converged. An iterate past the wave speed stops it with the reason in overshoot.
bool MocGrid::point_fixed_point(const PointInputs& in, std::string& overshoot) {
  bool converged = false;
  double last_change = inf;
  try {
    // plain: iterations since the start or the last jump; dW: the last one's change in W;
    // rho_abs: the contraction |ρ| measured by the last two plain iterations in a row.
    int plain = 0;
    double dW = 0, rho_abs = inf;
    for (int it = 0; it < 100; ++it) {
      double Un, Vn;
      const double Wn = point_map(W, in, Un, Vn);
      const double change = std::abs(Wn - W) + std::abs(Vn - V);
      const double eV = Vn - V, eW = Wn - W;
      U = Un; V = Vn; W = Wn;
      if (!std::isfinite(change)) break;
      // Converged: the change at rounding level, or stalled near it, or the rest of a
      // geometric tail, change·r/(1 − r), below an ulp of V0, with r the ratio of the
      // changes (from the third plain iterate on: V lags W by one) or, right after a jump,
      // the contraction measured before it.
      const double r = plain > 0 ? change / last_change : rho_abs;
      if (it > 0 && (change <= 1e-15 * vscale ||
                     (change >= last_change && change < 1e-11 * vscale) ||
                     ((plain > 1 || rho_abs < 0.1) && r < 0.1 &&
                      change * r / (1 - r) <= 1e-16 * vscale))) {
        converged = true;
        break;
      }
      last_change = change;
      ++plain;
      // Two plain iterations in a row: near its fixed point the map is close to linear,
      // the changes in W shrink by ρ = eW/dW each, and W jumps to the limit of that
      // geometric series (Aitken's Δ²; V along with it). With the start from the quadratic
      // (V's too) this takes the default scene's steps from 5.0 map evaluations on average
      // to 3.5 (624 steps over the six levels at --tol 1e-9).
      if (plain >= 2 && dW != 0) {
        const double rho = eW / dW;
        rho_abs = std::abs(rho);
        const double Wj = W + eW * rho / (1 - rho);
        if (std::abs(rho) > 1e-6 && std::abs(rho) < 0.9 && std::abs(Wj) < (1 - 1e-9) * a) {
          const double f = rho / (1 - rho);
          V += eV * f; W = Wj;
          plain = 0;
          last_change = inf;
          continue;
        }
      }
      dW = eW;
    }
  } catch (const SolverError& e) {
    overshoot = e.what();
  }
  return converged;
}

// Where the fixed-point iteration of the point step does not contract (a grazing point,
// l' → a: the slope ahead grows like 1/(a − l') and the map's derivative with it), the
// step is the root of W ↦ point_map(W) − W, bracketed inside |W| < a (eq. 2 keeps l' there)
// and found by Illinois regula falsi; U, V and the cell sizes are then the root's.
bool MocGrid::solve_point_bracketed(const PointInputs& in) {
  const double w_max = a * (1 - 1e-13);
  // For a trial W, U settled first (the curved corrections read the trial U; they are
  // O(A³), two passes settle it), so that the map is a function of W alone.
  const auto f = [&](double Wc) {
    double Un, Vn;
    U = u0n;
    if (compliant) Zs = diag_old;
    point_map(Wc, in, Un, Vn);
    U = Un;
    const double Wn = point_map(Wc, in, Un, Vn);
    U = Un;
    return Wn - Wc;
  };
  const auto safe = [&](double Wc, double& out) {
    try {
      out = f(Wc);
      return std::isfinite(out);
    } catch (const SolverError&) {
      return false;
    }
  };
  double lo = std::clamp(wn, -w_max, w_max), flo;
  if (!safe(lo, flo)) return false;
  double root = lo;  // flo = 0: the start is the root
  if (flo != 0) {
    // An evaluation that fails ends the bracketing, and inside the bracket reads as a root:
    // the check at the root below then refuses it.
    const double edge = flo > 0 ? w_max : -w_max;
    const auto found = root_towards(
        [&](double w) {
          double r;
          return safe(w, r) ? r : std::numeric_limits<double>::quiet_NaN();
        },
        lo, flo, edge, 1e-6 * a + 1e-3 * std::abs(edge - lo));
    if (!found) return false;
    root = *found;
  }
  double r;
  if (!safe(root, r)) return false;
  // The map once more at the root (U settled by the last evaluation): W, U, V and the
  // members it sets are the root's.
  double Un, Vn;
  W = point_map(root, in, Un, Vn);
  U = Un; V = Vn;
  return std::abs(W - root) <= 1e-9 * vscale;
}

// Whether the final cell sizes leave the first inside node on each side where the
// predicted ones put it.
bool MocGrid::ends_unmoved() const {
  std::size_t jr_chk = jr, jl_chk = jl;
  const double bn = bound_r(alpha[N] + A);
  if (bn > eps) { jr_chk = jr; while (jr_chk <= N && beta[jr_chk] <= bn + eps) ++jr_chk; }
  const double bm = bound_l(beta[N] + B);
  if (bm > eps) { jl_chk = jl; while (jl_chk <= N && alpha[jl_chk] <= bm + eps) ++jl_chk; }
  const bool act_r = bound_r(alpha[N] + A0) > eps, act_l = bound_l(beta[N] + B0) > eps;
  const bool same_r = (bn > eps) == act_r && (!act_r || jr_chk == jr_new);
  const bool same_l = (bm > eps) == act_l && (!act_l || jl_chk == jl_new);
  return same_r && same_l;
}

// A line corrected to the final cell size (dA: its change from the predicted one) from node
// j0 on, with the h = 0 shift past j0 where one is due (start_line): the same two roundings
// a node as the shift added first and the correction after it.
void MocGrid::commit_line(std::vector<double>& line, const std::vector<double>& dline,
                          std::size_t j0, const LineShift& sh, double dA) {
  if (!sh.shifted) {
    if (dA != 0) for (std::size_t j = j0; j <= N; ++j) line[j] += dline[j] * dA;
    return;
  }
  if (dA != 0) {
    line[j0] += dline[j0] * dA;
    const double c = sh.d * dA;
    for (std::size_t j = j0 + 1; j <= N; ++j) line[j] = (line[j] + sh.shift) + c;
  } else {
    for (std::size_t j = j0 + 1; j <= N; ++j) line[j] += sh.shift;
  }
}

// The lines corrected to the final cell sizes, the new node P_{N+1} and the point's state.
void MocGrid::commit() {
  // (On an infinite string without a support the lines do not depend on the cell sizes:
  // nothing to correct, advance_fused.)
  if (bounded || kappa != 0) {
    const double dA = A - A0, dB = B - B0;
    if (jr_new == 0 && jl_new == 0 && dA != 0 && dB != 0) {
      for (std::size_t j = 1; j <= N; ++j) {  // one loop for both (as the update above)
        row[j] += drow[j] * dA;
        col[j] += dcol[j] * dB;
      }
    } else {
      commit_line(row, drow, jr_new, shift_r, dA);
      commit_line(col, dcol, jl_new, shift_l, dB);
    }
  }
  shift_r = shift_l = LineShift{};
  jr = jr_new; jl = jl_new;
  u_str = contact ? (compliant ? Zs : U) : uE + uW - diag_old - 0.5 * kappa * A * B * (uE + uW);
  row.push_back(u_str);
  col.push_back(u_str);
  alpha.push_back(land == Land::alpha ? in_a.front().value : alpha.back() + A);
  beta.push_back(land == Land::beta ? in_b.front().value : beta.back() + B);
  width_a.push_back(A);
  width_b.push_back(B);
  if (to_lattice) ++lattice;
  t_next = t_n + dt_s;
  const double dl = 0.5 * dt_s * (wn + W);
  if (contact) w_dot_prev = (W - wn) / dt_s;
  force = contact ? m * (V - vn) / dt_s : 0.0;
  if (moving && contact) {
    // The string's force F on the point: m u0'' + P (a mass), P itself (massless), the
    // head's (compliant: I/Δt); the guide takes F ū_x along the path and works at F ū_x v2.
    double Is;
    if (massless) {
      Is = Pf * dt_s;
      // u0' at the new node (massless: no dynamics to give it): the mid-step differences,
      // extrapolated (at most cubic) to t_{n+1}.
      mid_t.push_back(t_n + 0.5 * dt_s);
      mid_d.push_back((U - u0n) / dt_s);
      const int nm = static_cast<int>(mid_t.size()), w0 = std::min(4, nm);
      V = lagrange(&mid_t[nm - w0], &mid_d[nm - w0], w0, t_n + dt_s);
    } else if (compliant) {
      Is = imp_last;
    } else {
      Is = m * (V - vn) + Pf * dt_s;
    }
    force = Is / dt_s;
    if (guided) {
      guide_impulse += Is * ms_last;
      guide_work += Is * ms_last * W;
    }
  }
  s = PointState{t_next, U, V, s.l + dl, W};
  hist.push(t_next, U, V, s.l, W, u_str);
  hist.tf.push_back(t_n + 0.5 * dt_s);
  if (compliant) {
    // The end indicator δ(1 + αδ′) at the mid-step: smooth, its first zero the force's.
    const bool in_c = contact && force > 0;
    hist.f.push_back(contact ? d_mid * (1 + alc * dd_mid) : 0.0);
    hist.fc.push_back(force);
    head_delta = contact ? Zs - U : 0.0;
    if (in_c) head_lost += dt_s * Kc * std::pow(d_mid, pc) * alc * dd_mid * dd_mid;
    hist.d.push_back(head_delta);
    hist.lost.push_back(head_lost);
  } else {
    hist.f.push_back(force);
  }
  cells += static_cast<long long>(2 * N + 1 - jr - jl);
  node = N + 1;
}

// Kinks that reached the point: in contact the rigid point reflects them (same order) and
// passes them on one order smoother; in flight they pass unchanged. A compliant head in
// contact: the string is continuous through the point and the force F(δ, δ′) continuous in
// time (α = 0), so a jump in ∂ⁿu passes through unchanged (same family, same order) and the
// force, whose (n−1)-th derivative jumps with δ⁽ⁿ⁾, emits one order smoother into both
// families; with damping (α > 0) F jumps with δ′, so the emitted lines keep the order.
void MocGrid::arrive_kinks() {
  bool broke = false;
  // `in`: the incoming family (α-lines from the right, β-lines from the left), `here` its
  // coordinate at the node; `same`/`other` emit a line of the same/other family.
  auto arrive = [&](std::vector<Kink>& in, double here, auto&& same, auto&& other) {
    while (!in.empty() && in.front().value <= here + eps) {
      const Kink k = in.front();
      in.erase(in.begin());
      if (contact && massless) {
        same(k.order);  // a massless force is transparent: F = P whatever the wave
      } else if (contact && compliant) {
        same(k.order);                        // through the head's point
        other(k.order + (alc > 0 ? 0 : 1));   // emitted by the force's kink
      } else if (contact) {
        other(k.order);      // reflected by the point
        same(k.order + 1);   // passed on, one order smoother
      } else {
        same(k.order);       // in flight the point does not feel it...
      }
      broke = broke || k.order <= 2;  // ...but the gap to the string has a kink here
    }
  };
  arrive(in_a, alpha[node], [&](int o) { add_out_a(alpha[node], o); },
         [&](int o) { add_out_b(beta[node], o); });
  arrive(in_b, beta[node], [&](int o) { add_out_b(beta[node], o); },
         [&](int o) { add_out_a(alpha[node], o); });
  if (broke && (hist.breaks.empty() || hist.breaks.back() != node)) {
    hist.breaks.push_back(node);
    // A massless load: u0' at the nodes is extrapolated from the mid-step differences of the
    // piece after the kink only.
    if (massless) { mid_t.clear(); mid_d.clear(); }
    front_reaches_point();
  }
}

// A front reached the point in contact. The force may have reached zero in the half step
// before it arrived, where no mid-step sample sees it: extrapolate the piece that ends
// here; the plan may impose the decision instead (ToleranceSolve::redecide, moc.cpp).
void MocGrid::front_reaches_point() {
  // A compliant head: no jump in the force to decide from (the indicator δ(1 + αδ′) only
  // kinks, or jumps with damping; compliant_zero finds a zero next to the front).
  if (compliant) return;
  const int kb = static_cast<int>(node);
  if (contact && end_mid < 0 && kb - 1 > contact_first_step && hist.f[kb - 1] > 0) {
    const auto [lo, hi] = hist.piece(kb - 1);
    const int ns = std::max(1, hi - 1 - lo);
    const int w0 = std::min(kInterp, ns);
    const int s0 = lo + window_start(kb - 1 - lo, w0, ns);
    const double f_left = lagrange(&hist.tf[s0], &hist.f[s0], w0, hist.t[node]);
    // A force at rounding level before the front (a light point at rest on an unsupported
    // string) has no sign to trust; the exact one is positive.
    bool ends = !hold && f_left <= -f_noise;
    if (!first_done) {
      const std::size_t ord = out.fronts.size();
      if (ord < plan.decide.size() && plan.decide[ord] >= 0) ends = plan.decide[ord] == 1;
      out.fronts.push_back({hist.t[node], f_left, ends});
    }
    if (ends) {
      end_mid = kb;
      end_at_front = kb;
    } else {
      out.arrivals.push_back(hist.t[node]);
    }
  }
}

void MocGrid::take_snapshots() {
  schedule_snapshots();
  sweep(right_pending, &Sample::alpha, &Sample::beta, alpha[N], A, beta, B, row_old, row, jr,
        bound_r(alpha[node]));
  sweep(left_pending, &Sample::beta, &Sample::alpha, beta[N], B, alpha, A, col_old, col, jl,
        bound_l(beta[node]));
}

// The slices whose time has been reached: their samples, right or left of the point.
void MocGrid::schedule_snapshots() {
  while (scheduled < order.size() && plan.snapshot_times[order[scheduled]] <= t_next) {
    const std::size_t k = order[scheduled++];
    const double ts = plan.snapshot_times[k];
    const double ls = hist.at(ts).l;
    Snapshot& snap = snaps[k];
    const double xa = std::max(-a * ts, has_L ? *scene.string.left_end - x0 : -inf);
    const double xb = std::min(a * ts, has_R ? *scene.string.right_end - x0 : inf);
    for (int q = 0; q < plan.snapshot_points; ++q) {
      // The last point is the front (or the end) itself: xa + (xb - xa) q/(n - 1) can round
      // past it, and a sample beyond the light cone read the grid's outside (u = -0.64 for 0
      // on the default scene at t = 2.8333333333333335).
      const double x = std::min(xb, xa + (xb - xa) * q / (plan.snapshot_points - 1));
      snap.x[q] = x + x0;
      const Sample smp{ts + x / a, ts - x / a, k, static_cast<std::size_t>(q)};
      (x >= ls ? right_pending : left_pending).push_back(smp);
    }
    std::sort(right_pending.begin(), right_pending.end(),
              [](const Sample& p, const Sample& q) { return p.alpha > q.alpha; });
    std::sort(left_pending.begin(), left_pending.end(),
              [](const Sample& p, const Sample& q) { return p.beta > q.beta; });
  }
}

// The samples the new line has swept past, from the old and the new line.
void MocGrid::sweep(std::vector<Sample>& pending_, double Sample::*sweep_c,
                    double Sample::*pos_c, double lo, double width,
                    const std::vector<double>& grid, double pos_width,
                    const std::vector<double>& old_line, const std::vector<double>& new_line,
                    std::size_t j_in, double b_new) {
  while (!pending_.empty() && pending_.back().*sweep_c <= lo + width) {
    const Sample smp = pending_.back();
    pending_.pop_back();
    const double sw = std::clamp((smp.*sweep_c - lo) / width, 0.0, 1.0);
    const double pos = smp.*pos_c;
    const std::size_t j = std::min<std::size_t>(
        N, std::upper_bound(grid.begin(), grid.begin() + N + 1, pos) - grid.begin() - 1);
    double u;
    if (b_new > eps && pos < grid[j_in]) {  // next to an end: linear from the end
      u = pos <= b_new ? 0.0 : new_line[j_in] * (pos - b_new) / (grid[j_in] - b_new);
    } else if (j >= N) {
      const double ps = (pos - grid[N]) / pos_width;
      u = old_line[N] + sw * (new_line[N] - old_line[N]) + ps * (new_line[N + 1] - new_line[N]);
    } else {
      const double ps = std::clamp((pos - grid[j]) / (grid[j + 1] - grid[j]), 0.0, 1.0);
      u = (1 - sw) * (1 - ps) * old_line[j] + sw * (1 - ps) * new_line[j] +
          (1 - sw) * ps * old_line[j + 1] + sw * ps * new_line[j + 1];
    }
    snaps[smp.snap].u[smp.index] = u;
  }
}

// The step landed on the time of an event found after the fact.
void MocGrid::land_forced() {
  forced_t = -1;
  if (pending == Pending::separation) separate(node);
  else if (pending == Pending::recontact) recontact();
  pending = Pending::none;
}

// The point leaves the string at node nd: it emits u_xxx kinks.
void MocGrid::separate(std::size_t nd) {
  contact = false;
  armed = false;
  add_out_a(alpha[nd], 3);
  add_out_b(beta[nd], 3);
  if (hist.breaks.empty() || hist.breaks.back() != nd) hist.breaks.push_back(nd);
}

// The string catches the point at the new node: a new contact starts, emitting fronts.
void MocGrid::recontact() {
  contact = true;
  // The point meets the string; a compliant head keeps its own u0 (δ = 0 there, to the
  // crossing's interpolation).
  if (!compliant) {
    s.u0 = u_str;
    hist.u0.back() = u_str;
  }
  end_mid = -1;
  end_at_front = -1;
  contact_first_step = static_cast<int>(node);
  w_dot_prev = 0;
  add_out_a(alpha[node], 1);
  add_out_b(beta[node], 1);
  if (hist.breaks.empty() || hist.breaks.back() != node) hist.breaks.push_back(node);
  current = ContactRecord{t_next, 0, false, 0, 0, 0, 0, ""};
}

// In contact: has the force crossed zero (then, a few steps on, end the contact there), or
// has t_max been reached? True if the run is finished.
bool MocGrid::contact_events() {
  bool finished = false;
  const int k = static_cast<int>(hist.f.size()) - 1;
  // A sign change of a force at rounding level (a light point that has come to rest on
  // an unsupported string: the force decays like e^{−t/μ}) is not an end. The force is
  // judged over the last few steps, not the two around the change: at the end of a long
  // contact on a soft support it crosses zero so slowly that one step moves it by less
  // than the rounding level (β = 5e-4 at 16 steps per μ: 3e-12 of the initial force).
  // On graded steps the rounding level is the force's own (end_rounding): a defect of
  // values of size |u0| over the step, which falls as the step grows (β = 1e-5: the force
  // crosses zero at 6e-11 of the initial force, below 1e-12 for ten steps at 128 steps per
  // μ), and with the normal speed (grazing: φ0 = 89.99°, v1 = 1.7e-4 V0).
  const auto noise = [&](int j) {
    if (!map.graded()) return f_noise;
    return 100 * std::numeric_limits<double>::epsilon() * 2 * rho * a * std::abs(hist.u0[j]) /
           (hist.t[j + 1] - hist.t[j]);
  };
  const auto above_noise = [&] {
    for (int j = std::max(contact_first_step, k - kInterp); j <= k; ++j)
      if (std::abs(hist.f[j]) > noise(j)) return true;
    return false;
  };
  // A held contact (or a massless load) never ends: it runs to t_max.
  if (!hold && end_mid < 0 && k > contact_first_step && hist.f[k] <= 0 && hist.f[k - 1] > 0 &&
      above_noise())
    end_mid = k;
  // A compliant head's end comes from the samples before it (compliant_zero): at once.
  if (end_mid >= 0 && k >= end_mid + (compliant ? 0 : kInterp / 2)) finished = end_contact();
  if (!finished && pending == Pending::none && contact && near_reached_end()) {
    cut_at_end();
    return true;
  }
  // A rigid mass in contact near the end it moves to: the singular case (moc.hpp, MOVING
  // LOADS): its deflection does not follow u = 0 at the end, the string's slope between them
  // and its force on the mass grow like 1/(d − l). Stop with the reason, not a number.
  if (!finished && contact && !massless && !compliant && t_next < t_max && reaching_end())
    throw SolverError(
        "moc: the guided rigid mass came within " + detail::sci(kReachCells) +
        " grid cells of the fixed end it moves to at t = " + detail::sci(t_next) +
        " (it reaches it at " + detail::sci(t_reach) + "), in contact with u0 = " +
        detail::sci(U) + ": u = 0 at the end, so the string's slope between them and its " +
        "force on the mass grow like 1/(distance to the end) (the singular case, moc.hpp " +
        "MOVING LOADS); lower run.t_max further below that time");
  // The load reaches the end just after t_max: the nodes cannot go past t_max as far as the
  // interpolation at t_max likes; it takes those there are (extrapolating if need be).
  if (!finished && pending == Pending::none && contact && !first_done && reaching_end()) {
    cut_at_t_max();
    return true;
  }
  if (!finished && pending == Pending::none && contact &&
      t_next >= t_max + (kInterp / 2) * map.step_at(t_max))
    cut_at_t_max();
  return finished;
}

// A guided load reaching a fixed end before t_max: whether the next regular node would leave
// fewer than kReachCells cells between the load and the end on the row (or column) towards it
// (grid.hpp). The boundary cells there need two nodes inside (start_line), and the gap,
// 2(d − l)/a in β, falls by 2v/(a − v) cells a step.
bool MocGrid::near_reached_end() const {
  return !first_done && t_reach <= t_max && reaching_end();
}
bool MocGrid::reaching_end() const {
  if (!std::isfinite(t_reach)) return false;
  const double v = std::abs(scene.impactor.tangential_speed);
  const double step = map.step_at(t_next), t1 = t_next + step;
  const double gap = 2 * v * (t_reach - t1) / a, cell = step * (1 - v / a);
  return gap < kReachCells * cell;
}

// The load reached the end at t_reach: the state there from the nodes of the last smooth
// piece (degree ≤ 7). The string under the load is 0 at the end, so a massless load's u0 is
// interpolated through (t_reach, 0) and u0' is that interpolant's derivative; a compliant
// head's own u0, u0' (the spring's force stays finite) are extrapolated over the few steps
// left. l and l' are the guide's. The run ends here (end_reason "left_span").
void MocGrid::cut_at_end() {
  const double te = t_reach;
  const int nn = static_cast<int>(hist.t.size());
  const int lo = hist.piece(nn - 1).first;
  // The nodes of the fit: every k-th back from the last, k such that their spacing is about
  // half the distance left to the end (at least one step): the end lies within the window's
  // reach, not many spacings beyond it.
  const double gap_t = te - hist.t.back();
  const double h_last = hist.t.back() - hist.t[nn - 2];
  const int stride = std::max(1, static_cast<int>(std::lround(0.5 * gap_t / h_last)));
  std::array<double, kInterp + 1> xs{}, ys{}, vs{};
  int w0 = 0;
  for (int i = nn - 1; i >= lo && w0 < (massless ? kInterp - 1 : kInterp); i -= stride, ++w0) {
    xs[w0] = hist.t[i];
    ys[w0] = hist.u0[i];
    vs[w0] = hist.v[i];
  }
  PointState e;
  if (massless) {
    xs[w0] = te;
    ys[w0] = 0;
    e.u0 = 0;
    e.v = lagrange_d(xs.data(), ys.data(), w0 + 1, te).second;
  } else {
    e.u0 = lagrange(xs.data(), ys.data(), w0, te);
    e.v = lagrange(xs.data(), vs.data(), w0, te);
  }
  e.t = te;
  e.l = scene.impactor.tangential_speed * te;
  e.w = scene.impactor.tangential_speed;
  close_contact(e, te, true);
  load_extremes(te, 0.0, false);
  first_done = true;
  out.ended = true;
  out.left_span = true;
  out.end = e;
  first_class = static_cast<int>(hist.breaks.size());
  complete = true;
  closed = true;
}

// The contact ends at the zero of the force near mid-step end_mid: record it, then rewind
// to the node before it and land on it (if the run goes on). True if the run is finished.
bool MocGrid::end_contact() {
  const double t_star = compliant                  ? compliant_zero(end_mid)
                        : end_at_front == end_mid ? front_zero(hist, end_mid)
                                                  : force_zero(hist, end_mid);
  if (!(t_star <= t_max)) {
    end_mid = -1;  // the zero lies past t_max
    end_balance.clear();
    return false;
  }
  // Interpolate within the piece the end lies in (left of a break at the end).
  const auto it = std::upper_bound(hist.t.begin(), hist.t.end(), t_star - eps);
  int c = std::max(0, static_cast<int>(it - hist.t.begin()) - 1);
  if (end_at_front == end_mid) c = std::min(c, end_mid - 1);  // the piece before the front
  // A compliant head: the nodes up to end_mid, of the piece before a front arriving at node
  // end_mid (u0″ = F/m is continuous there for α = 0: the extrapolant past it errs by O(Δt³)).
  if (compliant) c = std::min(c, end_mid - 1);
  const auto [lo, hi] = hist.piece(c);
  PointState e;
  if (compliant) {
    // One-sided: the nodes up to end_mid (the steps after it had no force).
    const int last = end_mid, w0 = std::min(kInterp, last + 1 - lo);
    e = interpolate_state(hist.t, hist.u0, hist.v, hist.l, hist.w, last + 1 - w0, w0, t_star);
  } else {
    e = hist.at(t_star, lo, std::min<int>(hi, static_cast<int>(hist.t.size())));
  }
  close_contact(e, t_star, true);
  if (!first_done) {
    if (compliant) head_extremes(end_mid - 1, end_mid, t_star);
    if (moving) load_extremes(t_star, compliant ? string_at(t_star) : e.u0, true);
    record_first_end(e, t_star);
    out.end_rounding = end_rounding(t_star);
    residual_at_end(t_star);
  }
  if (!go_on) return true;
  if (!rewind_to(t_star)) throw SolverError("moc: cannot rewind to the end of contact");
  if (std::abs(hist.t.back() - t_star) <= eps) {
    separate(alpha.size() - 1);  // the end falls on a node
  } else {
    forced_t = t_star;
    pending = Pending::separation;
  }
  // Only the snapshots keep the run going: no second contact is looked for.
  if (!bounded || plan.first_contact_only) complete = true;
  return false;
}

// The rounding floor of the end time, relative: the zero of the force moves by δf/|f'|, δf
// the force's noise. The force is a defect of field values over the step, and the field
// carries rounding accumulated along its lines, so δf is measured, not modelled: the sixth
// differences of the force samples around the zero (white noise of deviation σ has sixth
// differences of deviation √924 σ; the smooth part's, ~f⁽⁶⁾Δt⁶, only adds to it; fourth
// differences let the smooth part raise the floor of seed 001's bounded scene at --tol 1e-10
// to 1e-10, where the error is 1e-13), taken at 3σ. Negligible where the force falls steeply; at the end of a long contact on a
// soft support it crosses zero so slowly that this is the floor (central β = 1e-3 at 2048
// steps per μ: σ = 1e-12 of m V0/μ, f' = 8e-10, so the zero moves by ~1e-3 μ in 1843 μ).
// Only samples of the smooth piece the zero lies in are used (a front arriving makes the
// force kink); an end decided at a front's arrival is that arrival, no zero to move.
double MocGrid::end_rounding(double t_star) const {
  if (end_at_front == end_mid) return 0;
  // A compliant head: the indicator's samples end at the zero, where δ″ is singular (u0″ ~
  // (t* − t)^p): their sixth differences measure that, not rounding.
  if (compliant) return 0;
  const int k = end_mid, nf = static_cast<int>(hist.f.size());
  const auto [plo, phi] = hist.piece(k);  // nodes [plo, phi): mid-steps plo … phi − 2
  const int lo = std::max({contact_first_step, k - 8, plo}),
            hi = std::min({nf - 1, k + 4, phi - 2});
  if (hi - lo < 8) return 0;
  double s2 = 0;
  int cnt = 0;
  for (int j = lo; j + 6 <= hi; ++j) {
    const double* f = &hist.f[j];
    double d6 = f[0] - 6 * f[1] + 15 * f[2] - 20 * f[3] + 15 * f[4] - 6 * f[5] + f[6];
    if (map.refined()) {
      // Unequal steps (a refined stretch): the sixth divided difference times 6! h̄⁶, which
      // is the same for equal steps; the plain sum would measure the steps' change instead.
      const double* x = &hist.tf[j];
      std::array<double, 7> dd{};
      std::copy(f, f + 7, dd.begin());
      for (int o = 1; o <= 6; ++o)
        for (int q = 6; q >= o; --q) dd[q] = (dd[q] - dd[q - 1]) / (x[q] - x[q - o]);
      const double hbar = (x[6] - x[0]) / 6;
      d6 = 720 * std::pow(hbar, 6) * dd[6];
    }
    s2 += d6 * d6;
    ++cnt;
  }
  const double sigma = std::sqrt(s2 / (924.0 * cnt));
  const double slope = (hist.f[hi] - hist.f[lo]) / (hist.tf[hi] - hist.tf[lo]);
  if (!(std::abs(slope) > 0)) return 0;
  return 3 * sigma / std::abs(slope) / std::max(t_star, 1e-3 / g);
}

// The first contact's end: the run's result, and its event class (the breaks before it).
void MocGrid::record_first_end(const PointState& e, double t_star) {
  first_done = true;
  out.ended = true;
  out.end = e;
  first_class = 0;
  for (std::size_t b : hist.breaks) {
    const bool before = end_at_front == end_mid ? static_cast<int>(b) < end_mid
                                                : hist.t[b] < t_star - eps;
    if (before) ++first_class;
  }
}

// Still in contact at t_max.
void MocGrid::cut_at_t_max() {
  const PointState e = state_at(t_max);
  close_contact(e, t_max, false);
  if (!first_done && compliant)
    head_extremes(static_cast<int>(hist.f.size()) - 1, static_cast<int>(hist.t.size()) - 1,
                  t_max);
  if (!first_done && moving) load_extremes(t_max, string_at(t_max), false);
  if (!first_done) { first_done = true; out.ended = false; out.end = e; }
  complete = true;
  closed = true;  // go on (in contact) only for the snapshots
}

// Free flight: does the string catch the point again, or can it no longer?
void MocGrid::flight_events() {
  // A guided load in flight that reaches the end it moves to has left the span.
  if (bounded && reaching_end()) {
    complete = true;
    return;
  }
  const double gap = u_str - U;  // > 0: the string is above the point
  if (gap < 0) armed = true;
  if (armed && gap > 0 && bounded && cross_node < 0) cross_node = static_cast<int>(node);
  const int nn = static_cast<int>(hist.t.size());
  // Decide a few steps past the crossing (the string passes through the point meanwhile,
  // which the passive flight does not feel), or at once if a front comes in between.
  const bool decide_now = cross_node >= 0 &&
      (nn - 1 >= cross_node + kInterp / 2 - 1 ||
       (!hist.breaks.empty() && static_cast<int>(hist.breaks.back()) > cross_node));
  if (decide_now) find_recontact(nn);
  else if (bounded && no_further_contact()) complete = true;
  if (t_next >= t_max) complete = true;
}

// The crossing time from the gap within its smooth piece, by a degree ≤ 7 fit centred on
// the crossing; rewind to the node before it and land on it.
void MocGrid::find_recontact(int nn) {
  const auto [lo, hi0] = hist.piece(cross_node - 1);
  const int hi = std::min(hi0, nn);
  const int np = hi - lo;
  const int w0 = std::min(kInterp, np);
  const int st = lo + window_start(cross_node - lo, w0, np);
  std::array<double, kInterp> ts{}, gs{};
  for (int i = 0; i < w0; ++i) {
    ts[i] = hist.t[st + i];
    gs[i] = hist.u0[st + i] - hist.us[st + i];  // > 0 while the point is above
  }
  auto G = [&](double x) { return lagrange(ts.data(), gs.data(), w0, x); };
  const double tlo = hist.t[cross_node - 1], thi = hist.t[cross_node];
  double t_r;
  const double glo = G(tlo), ghi = G(thi);
  if (glo > 0 && ghi <= 0) t_r = falling_root(G, tlo, thi, glo, ghi);
  else t_r = tlo + (thi - tlo) * glo / (glo - ghi);
  cross_node = -1;
  if (!rewind_to(tlo)) throw SolverError("moc: cannot rewind to the new contact");
  forced_t = std::max(t_r, tlo + 1e-6 * dt);
  pending = Pending::recontact;
}

// No further contact is possible once the point moves away above the highest the string
// can reach there, or leaves the string.
bool MocGrid::no_further_contact() const {
  const double xa = s.l + x0;
  const double Lft = has_L ? *scene.string.left_end : -inf;
  const double Rgt = has_R ? *scene.string.right_end : inf;
  if (xa <= Lft || xa >= Rgt) return true;
  // A weight pulls the point back down: no bound from the string's energy.
  if (s.v >= 0 && s.u0 > 0 && Pf == 0) {
    const double Es = std::max(0.0, E0 - 0.5 * m * (s.v * s.v + s.w * s.w));
    double bound2 = inf;
    if (has_L && has_R) bound2 = 2 * Es / T * (xa - Lft) * (Rgt - xa) / (Rgt - Lft);
    else if (has_L) bound2 = 2 * Es / T * (xa - Lft);
    else if (has_R) bound2 = 2 * Es / T * (Rgt - xa);
    if (h > 0) bound2 = std::min(bound2, Es / std::sqrt(T * scene.string.support_stiffness));
    if (s.u0 * s.u0 > bound2 * (1 + 1e-9)) return true;
  }
  return false;
}

// The current contact ends (or is cut at t_max) in state e.
void MocGrid::close_contact(const PointState& e, double t_end, bool ended) {
  current.end = t_end;
  current.ended = ended;
  current.normal_velocity = e.v;
  current.tangential_velocity = e.w;
  current.restitution = moving && !(V0 > 0) ? 0.0 : (e.v * e.v + e.w * e.w) / (V0 * V0);
  out.contacts.push_back(current);
}

void MocGrid::add_out_b(double b, int order_) {  // a right-moving line leaves the point
  if (order_ > kMaxOrder) return;
  out_b.push_back({b, order_});
  if (has_R) insert_kink(in_a, b + cR, order_, eps);
}

void MocGrid::add_out_a(double al, int order_) {
  if (order_ > kMaxOrder) return;
  out_a.push_back({al, order_});
  if (has_L) insert_kink(in_b, al + cL, order_, eps);
}

// String energy and wave momentum on the null staircase through P_n, cut at the ends.
void MocGrid::staircase(const std::vector<double>& line, const std::vector<double>& coord,
                        std::size_t j0, double b, double& e, double& p) const {
  const std::size_t nl = line.size() - 1;
  double prev_c = coord[j0], prev_u = line[j0];
  std::size_t start = j0 + 1;
  if (b > 0) { prev_c = b; prev_u = 0; start = j0; }
  for (std::size_t j = start; j <= nl; ++j) {
    const double Bj = coord[j] - prev_c, du = line[j] - prev_u;
    if (Bj > 0) {
      const double uu = 0.5 * Bj * (line[j] * line[j] + prev_u * prev_u);
      e += du * du / Bj + kappa * uu;
      p += du * du / Bj - kappa * uu;
    }
    prev_c = coord[j];
    prev_u = line[j];
  }
}

// The balance at the current node (Balance).
Balance MocGrid::balance(const PointState& p) const {
  double eR = 0, pR = 0, eL = 0, pL = 0;
  staircase(row, beta, jr, bound_r(alpha.back()), eR, pR);
  staircase(col, alpha, jl, bound_l(beta.back()), eL, pL);
  const double es = a * rho * (eR + eL), gs = rho * (pR - pL);
  const double ep = 0.5 * m * (p.v * p.v + p.w * p.w);
  if (moving) {
    // A moving load: the energy balance adds the work of P on the point, −P (u0 − u0(0))
    // (u0 the point's; massless: the string's under the load, which makes it −P ∫ ū_t dt with
    // the guide's part), and the guide's, v2 Σ I_s ū_x; the wave momentum the guide's
    // impulse Σ I_s ū_x. Relative to the largest of E0 and the terms of the balance.
    double head = 0;
    if (compliant && hold) head = 0.5 * Kc * head_delta * head_delta;
    else if (compliant)
      head = Kc * std::pow(std::max(head_delta, 0.0), pc + 1) / (pc + 1) + head_lost;
    const double work = -Pf * p.u0 + guide_work;
    escale_seen = std::max(escale_seen, std::abs(es) + std::abs(ep) + head + std::abs(work));
    const double escale = std::max({E0, escale_seen, std::numeric_limits<double>::min()});
    const double pm = m * p.w + gs - P0 - guide_impulse;
    const double pscale = std::max({Pscale, std::abs(m * p.w) + std::abs(gs) +
                                                std::abs(guide_impulse),
                                    std::numeric_limits<double>::min()});
    return {hist.t.back(), es, ep, (es + ep + head - E0 - work) / escale, pm / pscale};
  }
  if (compliant) {
    // The head's potential K δ^(p+1)/(p+1) and what the damping took.
    const double d = std::max(head_delta, 0.0);
    const double head = Kc * std::pow(d, pc + 1) / (pc + 1) + head_lost;
    return {hist.t.back(), es, ep, (es + ep + head - E0) / E0, (m * p.w + gs - P0) / Pscale};
  }
  return {hist.t.back(), es, ep, (es + ep - E0) / E0, (m * p.w + gs - P0) / Pscale};
}

// The residuals at the first contact's end t*: the (up to) three nodes after the force's
// zero, extrapolated back to t* (a quadratic through nodes within ~3 Δt of it: its error,
// O(Δt² r''), is O(Δt⁴) for a residual r = O(Δt²) smooth in t). NaN if fewer than two.
void MocGrid::residual_at_end(double t_star) {
  const int np = static_cast<int>(end_balance.size());
  if (np < 2) return;
  double xs[3], ye[3], yp[3];
  for (int k = 0; k < np; ++k) {
    xs[k] = end_balance[k].t;
    ye[k] = end_balance[k].energy;
    yp[k] = end_balance[k].momentum;
  }
  out.end_energy_residual = lagrange(xs, ye, np, t_star);
  out.end_momentum_residual = lagrange(xs, yp, np, t_star);
}

std::pair<double, double> MocGrid::check_balance(const PointState& p) {
  const Balance b = balance(p);
  out.energy_drift = std::max(out.energy_drift, std::abs(b.energy));
  // The ends break translation invariance: wave momentum is conserved only until a
  // reflection reaches the staircase.
  if (!(bound_r(alpha.back()) > 0) && !(bound_l(beta.back()) > 0))
    out.wave_momentum_drift = std::max(out.wave_momentum_drift, std::abs(b.momentum));
  return std::pair{b.es, b.ep};
}

MocRun MocGrid::finish() {
  // A compliant head that left: the last node lies past δ = 0, where the potential was cut to
  // 0 after a step with force (an O(Δt²) step in the balance, not a drift): the balance at the
  // nodes before the end stands for it.
  if (compliant && out.ended) {
    for (const Balance& b : end_balance)
      out.energy_drift = std::max(out.energy_drift, std::abs(b.energy));
  } else if (out.later_failure.empty()) {
    check_balance(s);  // else the lines are mid-step
  }
  out.cells = cells;
  out.snapshots = std::move(snaps);
  out.event_class = first_class;
  out.contacts_complete = bounded && complete && !plan.first_contact_only;
  if (!first_done) {
    out.ended = false;
    out.end = state_at(t_max);
    if (compliant)
      head_extremes(static_cast<int>(hist.f.size()) - 1, static_cast<int>(hist.t.size()) - 1,
                    t_max);
    if (moving) load_extremes(t_max, string_at(t_max), false);
  }
  out.end.l += x0;
  if (plan.record_trace) {
    if (bounded && go_on && !out.left_span) {
      // Every contact was followed: keep the whole run up to t_max.
      Trace& tr = out.trace;
      std::size_t keep = 0;
      while (keep < tr.t.size() && tr.t[keep] <= t_max) ++keep;
      for (auto* v : {&tr.t, &tr.u0, &tr.u0_dot, &tr.l, &tr.l_dot, &tr.contact_force,
                      &tr.string_energy, &tr.point_energy})
        v->resize(keep);
      if (!tr.compression.empty()) tr.compression.resize(keep);
    } else {
      finish_trace(out.trace, scene, out.end, out.ended && !out.left_span);
    }
  }
  require_finite(out.end, "moc");
  return std::move(out);
}

void MocGrid::save(Checkpoint& c) const {
  c.nodes = alpha.size();
  c.trace_n = out.trace.t.size();
  c.state = static_cast<const GridState&>(*this);
  copy_live(c.lines.row, row, jr);
  copy_live(c.lines.col, col, jl);
}

void MocGrid::restore(const Checkpoint& c) {
  for (auto* v : {&alpha, &beta, &width_a, &width_b}) v->resize(c.nodes);
  hist.truncate(c.nodes);
  if (plan.record_trace) {
    Trace& tr = out.trace;
    for (auto* v : {&tr.t, &tr.u0, &tr.u0_dot, &tr.l, &tr.l_dot, &tr.contact_force,
                    &tr.string_energy, &tr.point_energy})
      v->resize(c.trace_n);
    if (!tr.compression.empty()) tr.compression.resize(c.trace_n);
  }
  // The checkpoint's jr, jl are at most the current ones: below them the current lines are
  // zero, as they were then.
  static_cast<GridState&>(*this) = c.state;
  copy_live(row, c.lines.row, jr);
  copy_live(col, c.lines.col, jl);
}

// Rewind to the last node at or before time tt; returns false if the ring is too short.
bool MocGrid::rewind_to(double tt) {
  const std::size_t nodes_now = alpha.size();
  for (int back = 0; back < kRing; ++back) {
    if (static_cast<long long>(nodes_now) - 1 - back < 0) break;
    const std::size_t nd = nodes_now - 1 - back;
    if (hist.t[nd] <= tt + eps) {
      const Checkpoint& c = ring[nd % kRing];
      if (c.nodes != nd + 1) return false;
      restore(c);
      return true;
    }
  }
  return false;
}

}  // namespace

MocRun grid_run(const Scene& scene, const StepMap& steps, const RunPlan& plan) {
  if (!(steps.dt > 0) || !std::isfinite(steps.dt))
    throw SolverError("moc: time step must be positive");
  if (supersonic_load(scene)) return supersonic_run(scene, steps, plan);
  return MocGrid(scene, steps, plan).run();
}

}  // namespace stringimpact::characteristics
