// core/scene.hpp — the scene: plain physical data, shared by every solver.
//
// A scene says *what* is simulated (string, impactor, how long), never *how*:
// discretisation settings live in SolverOptions (core/solver.hpp), so one scene
// feeds every solver.
//
// Units are whatever the user chooses, consistently. The canonical units of
// physics.md (density 1, tension 1, mass 2) make t = τ and l = z.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace stringimpact {

// A string under tension T with density ρ, optionally on a Winkler support k.
struct StringParams {
  double density = 1.0;            // ρ, mass per length
  double tension = 1.0;            // T
  double support_stiffness = 0.0;  // k, per length; h = sqrt(k/ρ)
  std::optional<double> left_end;  // fixed end x = left_end; none: infinite
  std::optional<double> right_end;

  double wave_speed() const;       // a = sqrt(T/ρ)
  double support_frequency() const;  // h = sqrt(k/ρ)
  bool infinite() const { return !left_end && !right_end; }
  // No support on an infinite string (h = 0): the contact force decays like e^(−t/μ) and
  // never reaches zero, so the first contact never ends, however long the run.
  bool contact_never_ends() const { return support_stiffness == 0 && infinite(); }
};

// How the impact velocity was given in the scene file (echoed back as given).
enum class VelocityForm { SpeedAngle, Components };

// How the point moves along the string while it touches (impactor.path). "free" (the
// default): l″ follows from the jump condition (the point slides without friction).
// "prescribed": a guide holds it on l(t) = position + tangential_speed · t and takes the
// tangential force (a hammer on its shank, a carriage); with tangential_speed = 0 the point
// stays at x0.
enum class PathKind { Free, Prescribed };

struct ImpactorParams {
  double mass = 2.0;              // m > 0; 0 only for a massless moving force (see below)
  double normal_speed = 0.0;      // v1 > 0: moving into the string (0 allowed with a force
                                  // or a held contact)
  double tangential_speed = 0.0;  // v2, |v2| < a (a prescribed path may run above a)
  double position = 0.0;          // x where contact starts
  VelocityForm form = VelocityForm::SpeedAngle;
  PathKind path = PathKind::Free;
  bool prescribed() const { return path == PathKind::Prescribed; }
  // P ≥ 0, a constant force on the point towards the string (towards −u, like a weight m g
  // or a pantograph's uplift): m u0″ = F − P. With mass = 0 (a prescribed path only) the
  // point is a moving force: the string carries P at l(t) (physics.md, "Moving loads").
  double force = 0.0;
  bool massless() const { return mass == 0; }

  double speed() const;           // V0 = sqrt(v1² + v2²)
  double angle_deg() const;       // φ0 = atan(v2/v1), from the normal
};

// How the point meets the string ([contact]). "rigid" (the default): the point is attached
// while it touches (u0 = u(l(t), t)) and the contact ends when its force reaches zero.
// "hertz": a compliant head (a spring, a Hertzian sphere, a piano hammer's felt) between the
// point and the string, with the compression δ = u(l(t), t) − u0 and the force
// F = K δ₊^p (1 + α δ′) ≥ 0 (physics.md, "Compliant contact"): m u0″ = F, the string carries
// the point force F at l(t), and the contact ends where F returns to zero.
enum class ContactLaw { Rigid, Hertz };
struct ContactParams {
  ContactLaw law = ContactLaw::Rigid;
  double stiffness = 0;   // K > 0, force/length^p (hertz)
  double exponent = 1.5;  // p ≥ 1 (1: a linear spring; 3/2: Hertz; 2–3.5: piano felt)
  double damping = 0;     // α ≥ 0, Hunt–Crossley, time/length
  // false (the default): the contact ends where its force reaches zero (lift-off); true: it is
  // bilateral and lasts to t_max (the force may pull; with law = "hertz" only the linear spring,
  // p = 1 and α = 0, can: a moving oscillator).
  bool hold = false;
  bool compliant() const { return law == ContactLaw::Hertz; }
  static constexpr double max_exponent = 10;  // the documented range of p: [1, 10]
};
std::string_view law_name(ContactLaw law);  // "rigid", "hertz"

struct RunParams {
  double t_max = 100.0;           // the run stops here if contact has not ended
};

// What the scene asks to be written besides the time series (with --output).
struct OutputParams {
  std::vector<double> snapshot_times;  // u(x, t) written at these times
  int snapshot_points = 201;           // points per snapshot across the light cone
  // Documented limits (docs/scenes.md): a snapshot is a CSV of ~40 bytes a point, so
  // the largest set is ~40 MB, and solvers size their buffers from these before running.
  static constexpr int max_snapshot_points = 100000;
  static constexpr int max_snapshot_times = 100;
  static constexpr long long max_snapshot_values = 1000000;  // points × times
};

struct Scene {
  StringParams string;
  ImpactorParams impactor;
  ContactParams contact;
  RunParams run;
  OutputParams output;

  // Derived groups of seed 000 / physics.md.
  double mass_ratio_time() const;  // μ = m/(2ρa): the natural time unit
  // The time unit the solvers scale by (core/units.hpp): μ when m > 0; for a massless moving
  // force (m = 0, where μ = 0) 1/h on a supported string, else the scene's own unit (1).
  double time_unit() const;
  // A moving-load scene (issue 28's keys): a force on the point, a held contact, a massless
  // point, or a prescribed path along the string (v2 ≠ 0: the guide does work). A solver must
  // declare SolverTraits::moving_load to be given one (app/registry).
  bool moving_load() const;
  // The speed scale of relative errors (the driver's levels): V0, or P/(2ρa) where that is
  // larger (a load set down on the string: the speed the force gives the string under it).
  double speed_scale() const;
  double beta() const;             // β = h m/(2ρa)
  // The first contact provably never ends, however long the run: on an infinite string without
  // a support (h = 0) a rigid contact's force decays like e^(−t/μ); a linear spring (p = 1,
  // α = 0) there is a damped oscillator whose damping ratio ζ = √(Km)/(4ρa) ≥ 1 never lets go.
  bool contact_never_ends() const;
  // l′ ≡ 0 whatever impactor.path says: a normal impact (v2 = 0) on a string symmetric about
  // the impact (infinite, or ends at equal distances), where the two sides' slopes stay equal
  // and opposite, so a free and a prescribed path give the same answer.
  bool path_fixed_by_symmetry() const;
  // ζ = √(Km)/(4ρa) of a compliant head on the infinite h = 0 string (0 for the rigid one).
  double damping_ratio() const;
};

// The scene file's schema: every section and every key it may hold, with what the key is.
// The parser refuses any other section or key (the messages list these names, in this order);
// `stringimpact keys` prints it, and the documentation's scene-key table is generated from
// that, so the table is the parser's own list (core/tests/scene_schema_test.cpp checks that
// every key is read and that the defaults are the parser's).
struct KeySchema {
  std::string name;           // "density"
  std::string type;           // "number" (a TOML float or integer), "integer", "array of numbers",
                              // "string"
  std::string default_value;  // "required"; "required (one form)" for the velocity keys (see
                              // [impactor]); "required (hertz)" and `X (hertz)` for the keys of
                              // a compliant contact (absent with law = "rigid"); "none"
                              // (absent); else the value the parser uses (JSON)
  std::string unit;           // the dimension in the scene's units ("mass/length"); "1": none
  std::string meaning;        // one line: the symbol, what it is, its allowed range
};
struct SectionSchema {
  std::string name;           // "string": the TOML table [string]
  std::string meaning;        // one line: the section, and its rules across keys
  std::vector<KeySchema> keys;
};
const std::vector<SectionSchema>& scene_schema();

// Bad input. `key` is the dotted scene key ("impactor.mass") or the CLI flag.
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string key, const std::string& reason)
      : std::runtime_error("scene key '" + key + "': " + reason), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// The built-in default scene: seed 000's case β = 1, φ0 = 45°, V0 = a.
const std::string& default_scene_toml();
Scene default_scene();

// Seed 000's canonical scene: ρ = T = 1, m = 2 (so a = 1, μ = 1, t = τ, l = z),
// k = β², impact speed V0 = speed·a at angle_deg from the normal.
Scene canonical_scene(double beta, double angle_deg, double t_max = 1000, double speed = 1);
// Seed 001's canonical bounded scene: ρ = T = 1 (c = 1), fixed ends at ±1 (L = 1), the point
// in the middle, central, V = 1, no support, mass 2β (β = m/(2ρL)); then t = τ, u0' = u0'/V.
Scene canonical_bounded_scene(double beta, double t_max = 100);

// Parse TOML text, apply `--set section.key=value` overrides, validate.
// Throws SceneError naming the key and the reason.
// `source` names the text in messages (a file path or "<default scene>").
Scene parse_scene(std::string_view toml_text, const std::vector<std::string>& overrides = {},
                  std::string_view source = "<scene>");

// Read a scene file and parse it as parse_scene does (source = the path).
// An unreadable file, a directory, or a file over max_scene_bytes is a SceneError with
// key = the path.
inline constexpr std::size_t max_scene_bytes = 1 << 20;
Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});

// The documented range of normal_speed/a and speed/a (docs/scenes.md).
inline constexpr double min_speed_ratio = 1e-100, max_speed_ratio = 1e100;
// How close a prescribed path may come to the wave speed: | |v2|/a − 1 | ≥ this (|v2| = a is
// resonant; a solver may ask for more in its supports()).
inline constexpr double min_resonance_gap = 1e-6;

// Validate physical sanity; throws SceneError. parse_scene calls it.
void validate(const Scene& scene);

}  // namespace stringimpact
