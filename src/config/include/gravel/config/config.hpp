// config: the typed, validated configuration of one run — plain data, one struct per module.
// Everything here is in SI. Readers live in src/config; modules only ever see these structs. Every default
// comes from the key tables (keys.hpp), where each key is declared once; members without one are
// required, optional or derived keys (their tables say which), or placeholders the reader fills in.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "gravel/config/keys.hpp"
#include "gravel/core/constants.hpp"

namespace gravel::config {

/// [run]: how long and with which step. Exactly one of t_end / n_steps.
struct Run {
  std::string name{keys::run["name"].text};
  std::optional<double> t_end;          // s, simulated time at which the run stops
  std::optional<std::int64_t> n_steps;  // or: number of steps to take
  double dt = 0.0;                      // s, fixed step (with dt_auto: chosen at the start)
  bool dt_auto = false;  // dt = "auto": the contact duration / contacts.ssdem.steps_per_contact
  std::uint64_t seed =
      keys::run["seed"].integer;  // for every random choice of the run (initial conditions too)
  // stop_when = "largest_remnant_steady": also stop once M_lr / M_tot has changed by less than
  // steady_tolerance (relative) over steady_window of simulated time ([analysis] every gives the samples).
  bool stop_when_steady = false;
  double steady_tolerance = keys::run["steady_tolerance"].number;
  double steady_window = 0.0;  // s
  // Retire escapers beyond escape_radius x the initial system radius (absent: none are retired).
  std::optional<double> escape_radius;
};

// ---- [initial]: where the particles come from --------------------------------------------------------

/// Uniform-density sphere, at rest unless `spin_period` is set (then rigid rotation about z).
struct UniformSphere {
  std::int64_t n = 0;
  double total_mass = 0.0;            // kg
  double radius = 0.0;                // m
  double particle_radius = 0.0;       // m (default: fills 1 % of the sphere's volume)
  std::optional<double> spin_period;  // s
};

/// Plummer sphere in virial equilibrium (Aarseth, Hénon & Wielen 1974), truncated at `cutoff` scale radii.
struct Plummer {
  std::int64_t n = 0;
  double total_mass = 0.0;                         // kg
  double scale_radius = 0.0;                       // m
  double particle_radius = 0.0;                    // m (default: 1e-3 scale radii)
  double cutoff = keys::plummer["cutoff"].number;  // in scale radii
};

/// Two bodies on a Kepler orbit, centre of mass at rest at the origin, orbit in the x-y plane.
struct Kepler {
  double primary_mass = 0.0;     // kg
  double secondary_mass = 0.0;   // kg
  double semi_major_axis = 0.0;  // m
  double eccentricity = keys::kepler["eccentricity"].number;
  bool start_at_apocentre = keys::kepler["start"].text == "apocentre";  // else at pericentre
  double particle_radius = keys::kepler["particle_radius"].number;      // m (0: point masses)
};

/// Equal spheres that do not overlap, at random in a ball (a loose cloud for settling and collision scenes):
/// a random packing at `packing_fraction`, the n spheres nearest to its centre. Isotropic Gaussian
/// velocities of `velocity_dispersion` per axis, plus rigid rotation about z if `spin_period` is set.
struct SphereCloud {
  std::int64_t n = 0;
  double radius = 0.0;   // m, of each sphere
  double density = 0.0;  // kg/m^3, of the spheres' material
  double packing_fraction = keys::sphere_cloud["packing_fraction"].number;        // of the cloud
  double velocity_dispersion = keys::sphere_cloud["velocity_dispersion"].number;  // m/s, per axis
  std::optional<double> spin_period;                                              // s
};

/// A gravel HDF5 snapshot (or checkpoint) used as initial conditions.
struct SnapshotFile {
  std::string path;
};

/// A pkdgrav .ss file (converted from AU / M_sun / G = 1 units).
struct SsFile {
  std::string path;
};

/// One body of an impact scene: a rubble pile of equal spheres from our generators, or particles from a file.
struct ImpactBody {
  enum class Kind : std::uint8_t { hcp, random, settled, snapshot, ss };
  Kind kind = Kind::hcp;
  std::int64_t n = 0;         // rubble piles: spheres (hcp: about)
  double radius = 0.0;        // m, rubble piles
  double bulk_density = 0.0;  // kg/m^3, rubble piles: mass / (4/3 pi radius^3)
  double packing_fraction = keys::impact_target["packing_fraction"].number;   // random only
  std::optional<double> spin_period;                                          // s, rubble piles
  std::array<double, 3> spin_axis = keys::impact_target["spin_axis"].vector;  // unit after reading
  std::string file;                                                           // snapshot, ss
};

/// A target and an impactor on the two-body orbit on which they meet at `speed` and `angle` (first contact
/// of their spheres, measured between the relative velocity and the line of centres).
struct Impact {
  ImpactBody target, impactor;
  double speed = 0.0;                                          // m/s
  double angle = 0.0;                                          // rad
  double separation = keys::impact["separation"].number;       // start distance / (R_target + R_impactor)
  bool target_frame = keys::impact["frame"].text == "target";  // else barycentric
};

/// The particles come from the handoff stage: the [handoff] section's SPH end state, turned into initial
/// conditions before step 0 (gravel handoff alone writes them to a file instead).
struct FromHandoff {};

using Initial =
    std::variant<UniformSphere, Plummer, Kepler, SphereCloud, SnapshotFile, SsFile, FromHandoff, Impact>;

// ---- [gravity] -------------------------------------------------------------------------------------------

/// Softening of the pair force (PHYSICS.md §2.10). Spline: 2h = R_i + R_j, exactly Newtonian once the
/// spheres no longer overlap (pkdgrav with collisions). Plummer: constant length epsilon.
struct Softening {
  enum class Kernel { spline, plummer };
  /// The kernel of a gravity.softening choice.
  [[nodiscard]] static constexpr Kernel kernel_of(std::string_view choice) {
    return choice == "plummer" ? Kernel::plummer : Kernel::spline;
  }
  Kernel kernel = kernel_of(keys::gravity["softening"].text);
  double plummer_length = 0.0;  // m, only for Kernel::plummer (then required)
};

struct GravityNone {};
/// Exact O(N^2) direct summation, parallel by ring exchange: the reference solver.
struct GravityDirect {
  double G = keys::gravity["G"].number;  // m^3 kg^-1 s^-2
  Softening softening;
};
/// Barnes-Hut tree with multipoles about each cell's centre of mass (PHYSICS.md §4): the default.
struct GravityTree {
  double G = keys::gravity["G"].number;  // m^3 kg^-1 s^-2
  Softening softening;                   // spline only (the tree's cells are exactly Newtonian)
  double theta =
      keys::gravity["theta"].number;  // opening angle: r_open = max(b_max, 2 b_max / (sqrt(3) theta))
  int order = static_cast<int>(keys::gravity["order"].integer);  // multipole order 1..4 (4: hexadecapole)
  int bucket_size = static_cast<int>(keys::gravity["bucket_size"].integer);  // most particles in a leaf
};
using Gravity = std::variant<GravityNone, GravityDirect, GravityTree>;

/// Multi-rate stepping ([gravity] max_substeps, substep_eta): gravity every k contact steps.
struct Substeps {
  std::int64_t max = keys::gravity["max_substeps"].integer;  // 1: gravity every step (single-rate)
  double eta = keys::gravity["substep_eta"].number;          // k dt <= eta min sqrt(R / |a_gravity|)
};

// ---- [output], [checkpoint], [diagnostics] ---------------------------------------------------------------

struct Output {
  std::string dir;                                                       // derived: out/<run.name>
  std::int64_t snapshot_every = keys::output["snapshot_every"].integer;  // steps between snapshots (0: off)
  std::optional<double> snapshot_interval;                        // s of simulated time between snapshots
  bool initial_snapshot = keys::output["initial_snapshot"].flag;  // write step 0
  bool final_snapshot = keys::output["final_snapshot"].flag;      // write the last step
  bool ss_copy = keys::output["ss_copy"].flag;  // also write each snapshot as a pkdgrav .ss file
};

struct Checkpoint {
  std::int64_t every = keys::checkpoint["every"].integer;  // steps between checkpoints (0: off)
  double wall_interval =
      keys::checkpoint["wall_interval"].number;  // s of wall-clock time between them (0: off)
  int keep = static_cast<int>(keys::checkpoint["keep"].integer);  // how many of the newest to keep
  bool at_end = keys::checkpoint["at_end"].flag;  // write one when the run ends (also on SIGTERM / SIGINT)
};

struct Diagnostics {
  std::int64_t every = keys::diagnostics["every"].integer;  // steps between energy/momentum reports
  enum class Progress { automatic, on, off };
  /// The Progress of a diagnostics.progress choice.
  [[nodiscard]] static constexpr Progress progress_of(std::string_view choice) {
    return choice == "on" ? Progress::on : choice == "off" ? Progress::off : Progress::automatic;
  }
  Progress progress = progress_of(keys::diagnostics["progress"].text);  // progress bar on a terminal
};

// ---- [contacts] -----------------------------------------------------------------------------------------

/// An infinite plane wall (validation scenes): particles live on the side `normal` points to.
struct Wall {
  double point[3] = {keys::walls["point"].vector[0], keys::walls["point"].vector[1],
                     keys::walls["point"].vector[2]};  // m
  double normal[3] = {0, 0, 1};                        // unit after reading; required in the config
};

/// An immovable sphere (infinite mass; validation scenes).
struct FixedSphere {
  double position[3] = {0, 0, 0};  // m
  double radius = 0.0;             // m
};

/// pkdgrav's soft-sphere DEM (PHYSICS.md §2): parameters in SI.
struct Ssdem {
  std::optional<double> k_n;  // N/m; or derived from max_overlap and max_speed (§2.8, contact::spring_scales)
  double max_overlap =
      keys::ssdem["max_overlap"].number;  // fraction of the smallest radius, for the derived k_n
  std::optional<double> max_speed;        // m/s, for the derived k_n
  std::optional<double> k_t;              // N/m; absent: derived (contact::spring_scales)
  double eps_n = keys::ssdem["eps_n"].number;
  double eps_t = keys::ssdem["eps_t"].number;
  double mu_s = keys::ssdem["mu_s"].number;
  double mu_r = keys::ssdem["mu_r"].number;
  double mu_t = keys::ssdem["mu_t"].number;
  double beta = keys::ssdem["beta"].number;
  double cohesion = keys::ssdem["cohesion"].number;                    // Pa (Zhang et al. 2018)
  bool cundall_strack = keys::ssdem["slip"].text == "cundall_strack";  // the slip rule (else pkdgrav's)
  double steps_per_contact = keys::ssdem["steps_per_contact"].number;  // dt <= contact duration / this
  double skin = keys::ssdem["skin"].number;  // Verlet-list margin, in units of the smallest radius
  std::vector<Wall> walls;
  std::vector<FixedSphere> fixed;
};

/// Hard spheres (PHYSICS.md §3): collisions found within each drift, merged or bounced.
struct HardSphere {
  bool merge = keys::hard_sphere["outcomes"].text != "bounce";   // outcomes allow merging
  bool bounce = keys::hard_sphere["outcomes"].text != "merge";   // outcomes allow bouncing
  double merge_limit = keys::hard_sphere["merge_limit"].number;  // x v_esc; < 0: an absolute speed [m/s]
  double eps_n = keys::hard_sphere["eps_n"].number;
  double eps_t = keys::hard_sphere["eps_t"].number;
  double elastic_below = keys::hard_sphere["elastic_below"].number;  // x v_esc; slower bounces: eps_n = 1
  bool spin_check = keys::hard_sphere["spin_check"].flag;
  std::optional<double> merge_density;  // kg/m^3; absent: the volume is kept
  std::int64_t max_bounces_per_step = keys::hard_sphere["max_bounces_per_step"].integer;
  /// Spheres that overlap at the start of a step (keys.hpp).
  enum class Overlap : std::uint8_t { error, merge, push_apart };
  Overlap overlap = Overlap::error;
};

struct ContactsNone {};
using Contacts = std::variant<ContactsNone, Ssdem, HardSphere>;

/// [domain]: how the particles are shared out over MPI ranks (orthogonal recursive bisection by work).
struct Domain {
  // Recompute the ORB when (max rank work / mean) - 1 exceeds this, or every rebalance_every steps (0:
  // only by the threshold).
  double rebalance_threshold = keys::domain["rebalance_threshold"].number;
  std::int64_t rebalance_every = keys::domain["rebalance_every"].integer;
  // The same bits on any rank count: tree gravity from a copy of every particle on every rank, each
  // body's contact forces summed in the order of its partners' ids. Costs O(N) memory and traffic per
  // rank and step: for validation and scenes up to ~1e5 particles (docs/parallel.md).
  bool reproducible = keys::domain["reproducible"].flag;
};

/// [analysis]: the outcome's time series during the run (gravel analyse's aggregates, every few steps).
struct Analysis {
  std::int64_t every = keys::analysis["every"].integer;  // steps between rows of analysis.csv (0: off)
  double gap = keys::analysis["gap"].number;             // linking gap, in units of the smaller radius
  bool join_bound = keys::analysis["join"].text == "bound";
};

// ---- [handoff]: SPH end state -> initial conditions (PHYSICS.md §5.3; docs/handoff.md) ---------------
// Plain choices only (strings for the module's enums): src/handoff maps them onto its parameter structs.

/// [handoff.columns]: text tables only, 0-based column numbers instead of the header names.
struct HandoffColumns {
  std::int64_t x = keys::handoff_columns["x"].integer, y = keys::handoff_columns["y"].integer,
               z = keys::handoff_columns["z"].integer, vx = keys::handoff_columns["vx"].integer,
               vy = keys::handoff_columns["vy"].integer, vz = keys::handoff_columns["vz"].integer,
               mass = keys::handoff_columns["mass"].integer,
               density = keys::handoff_columns["density"].integer,
               smoothing_length = keys::handoff_columns["smoothing_length"].integer;
  std::optional<std::int64_t> material, damage;
};

struct Handoff {
  std::string input;                                          // the SPH end state
  std::string format{keys::handoff["format"].text};           // auto | miluphcuda | swift | gadget | text
  double length_unit = keys::handoff_units["length"].number;  // m: SI value of one file unit of length
  double mass_unit = keys::handoff_units["mass"].number;      // kg
  double time_unit = keys::handoff_units["time"].number;      // s
  std::optional<HandoffColumns> columns;
  std::uint64_t seed = keys::handoff["seed"].integer;    // of the packing's placement
  std::string plot_dir{keys::handoff["plot_dir"].text};  // "" = no plots (io/handoff_plot_data.hpp)
  // [handoff.split]
  std::string split_scale{keys::handoff_split["scale"].text};  // spacing | smoothing_length
  double linking_factor = keys::handoff_split["linking_factor"].number;
  std::string split_rule{keys::handoff_split["rule"].text};  // add_remove | add_only
  bool connected_only = keys::handoff_split["connected_only"].flag;
  double density_fraction = keys::handoff_split["density_fraction"].number;    // 0 = off
  double reference_density = keys::handoff_split["reference_density"].number;  // kg/m^3, 0 = the median
  double max_damage = keys::handoff_split["max_damage"].number;                // >= 1 = off
  std::int64_t min_fragment_sph = keys::handoff_split["min_fragment_sph"].integer;
  // [handoff.shape]
  double alpha_multiple = keys::handoff_shape["alpha_multiple"].number;
  std::string shape_out{keys::handoff_shape["out"].text};  // "" = not written
  // [handoff.aggregate]: exactly one of n_core / n_out
  std::string aggregate_kind{keys::handoff_aggregate["kind"].text};  // hcp | random | settled
  std::optional<std::int64_t> n_core;
  std::optional<std::int64_t> n_out;  // n_core = n_out - (ejecta SPH particles)
  double packing_fraction = keys::handoff_aggregate["packing_fraction"].number;  // random only
  std::string density_rule{keys::handoff_aggregate["density_rule"].text};  // mass_consistent | grain_density
  double grain_density = 0.0;  // kg/m^3, grain_density rule only (then required)
  // settled only: the settling run (handoff::SettleParams)
  double settle_mu_s = keys::handoff_aggregate["mu_s"].number;
  double settle_mu_r = keys::handoff_aggregate["mu_r"].number;
  double settle_eps_n = keys::handoff_aggregate["eps_n"].number;
  std::int64_t settle_max_n = keys::handoff_aggregate["settle_max_n"].integer;
  std::int64_t settle_max_steps = keys::handoff_aggregate["settle_max_steps"].integer;
  // [handoff.remap]
  std::string interpolation{keys::handoff_remap["interpolation"].text};  // nearest | shepard | linear
  std::int64_t neighbours = keys::handoff_remap["neighbours"].integer;
  double kernel_support = keys::handoff_remap["kernel_support"].number;  // in smoothing lengths
  std::string spins{keys::handoff_remap["spins"].text};                  // none | curl
  // [handoff.spray]
  std::optional<double> spray_density;                       // kg/m^3, all materials; absent: each material's
  std::string spray_thin{keys::handoff_spray["thin"].text};  // auto | always | never
};

/// One key as it was resolved, for `gravel check` (value in TOML syntax, SI).
struct ResolvedKey {
  std::string section;
  std::string key;
  std::string value;
  std::string unit;  // SI unit of a quantity, "" otherwise
  bool from_default = false;
};

struct Config {
  std::string file;                    // the file it came from
  std::string text;                    // its text, stored in snapshots and checkpoints for provenance
  std::vector<std::string> overrides;  // the --set arguments, in order
  Run run;
  Initial initial;
  Gravity gravity;
  std::array<double, 3> uniform_gravity =
      keys::gravity["uniform"].vector;  // m/s^2, [gravity] uniform (validation scenes)
  Substeps substeps;
  Contacts contacts;
  Output output;
  Checkpoint checkpoint;
  Diagnostics diagnostics;
  Domain domain;
  Analysis analysis;
  std::optional<Handoff> handoff;  // [handoff], if the file has one
  std::vector<ResolvedKey> resolved;
};

/// The G of the configured gravity, or the physical one without gravity (collisions' escape speeds and
/// generators' orbits still need one).
[[nodiscard]] inline double gravitational_constant(const Config& config) {
  if (const auto* g = std::get_if<GravityDirect>(&config.gravity)) return g->G;
  if (const auto* g = std::get_if<GravityTree>(&config.gravity)) return g->G;
  return constants::G;
}

}  // namespace gravel::config
