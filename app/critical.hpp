// app/critical.hpp — where does the contact duration jump as one scene key varies?
//
// `stringimpact critical` and `stringimpact sweep` vary one numeric scene key (KEY, e.g.
// impactor.mass) over [A, B] and look at the duration of the first contact,
// d(x) = Outcome::contact.duration. On a bounded string d jumps where the contact force
// reaches zero exactly when a reflection arrives (seed 001's critical mass ratios β_n).
//
// The algorithm (find_jumps / locate_jumps):
//  1. Coarse scan: d at `samples` equally spaced values x_0 < … < x_{N−1} of [A, B].
//     An end where the scene is invalid (impactor.mass = 0) is open: that sample moves half a
//     coarse step inside (ScanStats::open_from / open_to).
//  2. Screen: interval i = [x_i, x_{i+1}] is a candidate when its step Δ_i = d_{i+1} − d_i
//     departs from the smooth prediction w_i (σ_{i−1} + σ_{i+1})/2 (σ the neighbouring
//     slopes) by more than the local change of slope w_i |σ_{i+1} − σ_{i−1}|/2 and by more
//     than the floor (below). For a smooth d the departure is third order in the step, the
//     slope change second order; for a jump of size J it is ≈ J.
//  3. Refine each candidate by bisection on the two branches: the left branch is modelled by
//     the line through the two nearest points known to lie left of the jump, the right branch
//     likewise; the midpoint's value is assigned to the branch it is closer to, and that side
//     of the bracket moves. The gap between the two branch models at the bracket centre is
//     the jump estimate. For a jump it converges to J; for a smooth d it shrinks like w²
//     (a kink: like w). A candidate is rejected ("smooth") as soon as the gap falls below the
//     floor, or falls by more than 2 over 4 bisections (checked from the 8th on, when the
//     coarse model error has been refined away). It is confirmed when the bracket is narrower
//     than xtol·max(|lo|, |hi|) (or the doubles run out) with the gap still above the floor.
//     So a jump is a step that does not shrink as the bracket is refined down to the
//     tolerance: a smooth part steeper than that on the scale of the tolerance counts as a
//     jump, at that resolution.
//  The floor is min_jump if given, else 10·noise·max|d| (noise: the solver's relative
//  accuracy of d).
//
// Assumptions (what the coarse scan must resolve): at most one jump per coarse interval,
// jumps at least two coarse intervals apart, and each jump larger than the floor and than
// the change of the smooth slope over one coarse step times that step (J ≫ |d''| h²).
// More --samples relaxes all three.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scene.hpp"

namespace stringimpact {

// The numeric scene keys that can be varied ("impactor.mass", …).
const std::vector<std::string>& variable_keys();

// `base` with `key` set to `value`, validated. Throws SceneError: key "--vary" for an
// unknown or non-numeric key, or the key of a velocity form the scene does not use
// (impactor.speed on a scene given by components, as `--set` would); the scene key itself
// when the value makes the scene invalid (impactor.mass = 0).
Scene with_value(const Scene& base, const std::string& key, double value);

// The value of `key` in `scene` (NaN for an absent end); same keys as with_value.
double value_of(const Scene& scene, const std::string& key);

struct CriticalOptions {
  int samples = 401;        // coarse scan points over [from, to], >= 5
  double xtol = 1e-6;       // bracket width <= xtol · max(|lo|, |hi|)
  double noise = 1e-6;      // relative accuracy of the durations (the solver's tolerance)
  double min_jump = 0;      // smallest jump reported, in duration units; 0: 10·noise·max|d|
  std::function<void(const std::string&)> progress;  // optional, one line per call
};

struct Jump {
  double value = 0;             // centre of the final bracket
  double value_below = 0;       // the bracket [value_below, value_above]
  double value_above = 0;
  double duration_below = 0;    // d(value_below)
  double duration_above = 0;    // d(value_above)
  int bisections = 0;
  double size() const { return duration_above - duration_below; }
  double bracket() const { return value_above - value_below; }
};

struct ScanStats {
  std::size_t evaluations = 0;  // calls of the duration function
  std::size_t candidates = 0;   // coarse intervals refined
  std::size_t rejected = 0;     // candidates found smooth
  double floor = 0;             // the smallest jump that counts
  bool open_from = false, open_to = false;  // an end moved inside (invalid scene there)
  double first = 0, last = 0;   // the first and last values scanned
};

// The coarse scan values: `n` >= 2 equally spaced values of [from, to], every one a valid
// scene (with_value); an invalid end is moved half a step inside. Throws SceneError
// (key "--from"/"--to" for from >= to or non-finite ends; the scene key for an invalid
// scene inside).
std::vector<double> scan_values(const Scene& base, const std::string& key, double from,
                                double to, int n, ScanStats* stats = nullptr);

// Steps 2–3 on given samples (x ascending, d = f(x) there). `f` is called for the
// bisection points only. Exceptions from `f` propagate.
std::vector<Jump> locate_jumps(const std::vector<double>& x, const std::vector<double>& d,
                               const std::function<double(double)>& f,
                               const CriticalOptions& opt, ScanStats* stats = nullptr);

// Steps 1–3: every jump of duration(with_value(base, key, x)) for x in [from, to].
std::vector<Jump> find_jumps(const Scene& base, const std::string& key, double from, double to,
                             const std::function<double(const Scene&)>& duration,
                             const CriticalOptions& opt, ScanStats* stats = nullptr);

// The `critical --json` list: [{"value", "duration_below", "duration_above", "jump",
// "value_below", "value_above", "bracket", "key", "solver", "solver_choice"}, …];
// "solver_choice" ("auto" or "user") only when `solver_choice` is not empty.
nlohmann::ordered_json jumps_to_json(const std::vector<Jump>& jumps, const std::string& key,
                                     const std::string& solver,
                                     const std::string& solver_choice = "");
// The readable table.
std::string jumps_table(const std::vector<Jump>& jumps, const std::string& key);

}  // namespace stringimpact
