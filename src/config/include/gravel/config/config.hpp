// config: the typed, validated configuration of one run — plain data, one struct per module.
// Everything here is in SI. Readers live in src/config; modules only ever see these structs.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace gravel::config {

/// [run]: how long and with which step. Exactly one of t_end / n_steps.
struct Run {
  std::string name = "run";
  std::optional<double> t_end;          // s, simulated time at which the run stops
  std::optional<std::int64_t> n_steps;  // or: number of steps to take
  double dt = 0.0;                      // s, fixed step (with dt_auto: chosen at the start)
  bool dt_auto = false;    // dt = "auto": the contact duration / contacts.ssdem.steps_per_contact
  std::uint64_t seed = 1;  // for every random choice of the run (initial conditions too)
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
  double total_mass = 0.0;       // kg
  double scale_radius = 0.0;     // m
  double particle_radius = 0.0;  // m (default: 1e-3 scale radii)
  double cutoff = 10.0;          // in scale radii
};

/// Two bodies on a Kepler orbit, centre of mass at rest at the origin, orbit in the x-y plane.
struct Kepler {
  double primary_mass = 0.0;     // kg
  double secondary_mass = 0.0;   // kg
  double semi_major_axis = 0.0;  // m
  double eccentricity = 0.0;
  bool start_at_apocentre = false;  // default: pericentre
  double particle_radius = 0.0;     // m (0: point masses, pure Newtonian gravity)
};

/// Equal spheres that do not overlap, at random in a ball (a loose cloud for settling and collision scenes):
/// a random packing at `packing_fraction`, the n spheres nearest to its centre. Isotropic Gaussian
/// velocities of `velocity_dispersion` per axis, plus rigid rotation about z if `spin_period` is set.
struct SphereCloud {
  std::int64_t n = 0;
  double radius = 0.0;                // m, of each sphere
  double density = 0.0;               // kg/m^3, of the spheres' material
  double packing_fraction = 0.2;      // of the cloud
  double velocity_dispersion = 0.0;   // m/s, per axis
  std::optional<double> spin_period;  // s
};

/// A gravel HDF5 snapshot (or checkpoint) used as initial conditions.
struct SnapshotFile {
  std::string path;
};

/// A pkdgrav .ss file (converted from AU / M_sun / G = 1 units).
struct SsFile {
  std::string path;
};

/// The particles come from the handoff stage: the [handoff] section's SPH end state, turned into initial
/// conditions before step 0 (gravel handoff alone writes them to a file instead).
struct FromHandoff {};

using Initial = std::variant<UniformSphere, Plummer, Kepler, SphereCloud, SnapshotFile, SsFile, FromHandoff>;

// ---- [gravity] -------------------------------------------------------------------------------------------

/// Softening of the pair force (PHYSICS.md §2.10). Spline: 2h = R_i + R_j, exactly Newtonian once the
/// spheres no longer overlap (pkdgrav with collisions). Plummer: constant length epsilon.
struct Softening {
  enum class Kernel { spline, plummer };
  Kernel kernel = Kernel::spline;
  double plummer_length = 0.0;  // m, only for Kernel::plummer
};

struct GravityNone {};
/// Exact O(N^2) direct summation, parallel by ring exchange: the reference solver.
struct GravityDirect {
  double G = 6.674e-11;  // m^3 kg^-1 s^-2
  Softening softening;
};
/// Barnes-Hut tree with multipoles about each cell's centre of mass (PHYSICS.md §4): the default.
struct GravityTree {
  double G = 6.674e-11;  // m^3 kg^-1 s^-2
  Softening softening;   // spline only (the tree's cells are exactly Newtonian)
  double theta = 0.7;    // opening angle: r_open = max(b_max, 2 b_max / (sqrt(3) theta))
  int order = 4;         // multipole order 1..4 (4: hexadecapole)
  int bucket_size = 16;  // most particles in a leaf
};
using Gravity = std::variant<GravityNone, GravityDirect, GravityTree>;

// ---- [output], [checkpoint], [diagnostics] ---------------------------------------------------------------

struct Output {
  std::string dir;                          // default: out/<run.name>
  std::int64_t snapshot_every = 0;          // steps between snapshots (0: off)
  std::optional<double> snapshot_interval;  // s of simulated time between snapshots
  bool initial_snapshot = true;             // write step 0
  bool final_snapshot = true;               // write the last step
  bool ss_copy = false;                     // also write each snapshot as a pkdgrav .ss file
};

struct Checkpoint {
  std::int64_t every = 0;         // steps between checkpoints (0: off)
  double wall_interval = 3600.0;  // s of wall-clock time between checkpoints (0: off)
  int keep = 3;                   // how many of the newest checkpoints to keep
  bool at_end = true;             // write one when the run ends (also on SIGTERM / SIGINT)
};

struct Diagnostics {
  std::int64_t every = 10;  // steps between energy/momentum reports
  enum class Progress { automatic, on, off };
  Progress progress = Progress::automatic;  // progress bar on a terminal
};

// ---- [contacts] -----------------------------------------------------------------------------------------

/// An infinite plane wall (validation scenes): particles live on the side `normal` points to.
struct Wall {
  double point[3] = {0, 0, 0};   // m
  double normal[3] = {0, 0, 1};  // unit after reading
};

/// An immovable sphere (infinite mass; validation scenes).
struct FixedSphere {
  double position[3] = {0, 0, 0};  // m
  double radius = 0.0;             // m
};

/// pkdgrav's soft-sphere DEM (PHYSICS.md §2): parameters in SI.
struct Ssdem {
  std::optional<double> k_n;        // N/m; or derived from max_overlap and max_speed (§2.8)
  double max_overlap = 0.01;        // fraction of the smallest radius, for the derived k_n
  std::optional<double> max_speed;  // m/s, for the derived k_n
  std::optional<double> k_t;        // N/m (default 2/7 k_n)
  double eps_n = 0.5;
  double eps_t = 1.0;
  double mu_s = 0.0;
  double mu_r = 0.0;
  double mu_t = 0.0;
  double beta = 0.5;
  double cohesion = 0.0;          // Pa (Zhang et al. 2018)
  bool cundall_strack = false;    // slip rule; default pkdgrav's
  double steps_per_contact = 30;  // the timestep guard: dt <= contact duration / this
  double skin = 0.1;              // Verlet-list margin, in units of the smallest radius
  std::vector<Wall> walls;
  std::vector<FixedSphere> fixed;
};

struct ContactsNone {};
using Contacts = std::variant<ContactsNone, Ssdem>;

/// [domain]: how the particles are shared out over MPI ranks (orthogonal recursive bisection by work).
struct Domain {
  double rebalance_threshold = 0.1;  // recompute the ORB when (max rank work / mean) - 1 exceeds this
  std::int64_t rebalance_every = 0;  // ... or every this many steps (0: only by the threshold)
  // The same bits on any rank count: tree gravity from a copy of every particle on every rank, each
  // body's contact forces summed in the order of its partners' ids. Costs O(N) memory and traffic per
  // rank and step: for validation and scenes up to ~1e5 particles (docs/parallel.md).
  bool reproducible = false;
};

// ---- [handoff]: SPH end state -> initial conditions (PHYSICS.md §5.3; docs/handoff.md) ---------------
// Plain choices only (strings for the module's enums): src/handoff maps them onto its parameter structs.

/// [handoff.columns]: text tables only, 0-based column numbers instead of the header names.
struct HandoffColumns {
  std::int64_t x = 0, y = 1, z = 2, vx = 3, vy = 4, vz = 5, mass = 6, density = 7, smoothing_length = 8;
  std::optional<std::int64_t> material, damage;
};

struct Handoff {
  std::string input;            // the SPH end state
  std::string format = "auto";  // auto | miluphcuda | swift | text
  double length_unit = 1.0;     // m: SI value of one file unit of length ([handoff.units] length)
  double mass_unit = 1.0;       // kg
  double time_unit = 1.0;       // s
  std::optional<HandoffColumns> columns;
  std::uint64_t seed = 1;  // of the packing's placement
  std::string plot_dir;    // "" = no plots; else the PNGs of the handoff go there (io/handoff_plot_data.hpp)
  // [handoff.split]
  std::string split_scale = "spacing";  // spacing | smoothing_length
  double linking_factor = 1.5;
  std::string split_rule = "add_remove";  // add_remove | add_only
  bool connected_only = true;
  double density_fraction = 0.0;       // 0 = off
  double reference_density = 0.0;      // kg/m^3, 0 = the median SPH density
  double max_damage = 1.0;             // >= 1 = off
  std::int64_t min_fragment_sph = 10;  // groups of the rest this large are resampled like the core
  // [handoff.shape]
  double alpha_multiple = 2.0;
  std::string shape_out;  // "" = not written
  // [handoff.aggregate]: exactly one of n_core / n_out
  std::string aggregate_kind = "hcp";  // hcp | random | settled
  std::optional<std::int64_t> n_core;
  std::optional<std::int64_t> n_out;             // n_core = n_out - (ejecta SPH particles)
  double packing_fraction = 0.6;                 // random only
  std::string density_rule = "mass_consistent";  // mass_consistent | grain_density
  double grain_density = 0.0;                    // kg/m^3, grain_density rule only
  double settle_mu_s = 0.5;  // settled only: friction of the settling run (handoff::SettleParams)
  double settle_mu_r = 0.5;
  double settle_eps_n = 0.3;
  std::int64_t settle_max_n = 250000;  // settled only: most spheres it may settle (a bound on the time)
  std::int64_t settle_max_steps = 100000;
  // [handoff.remap]
  std::string interpolation = "nearest";  // nearest | shepard | linear
  std::int64_t neighbours = 32;
  double kernel_support = 2.0;  // in smoothing lengths
  std::string spins = "none";   // none | curl
  // [handoff.spray]
  std::optional<double>
      spray_density;  // kg/m^3, all materials; absent: each material's (handoff::PipelineParams)
  std::string spray_thin = "auto";  // auto | always | never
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
  std::array<double, 3> uniform_gravity = {0, 0, 0};  // m/s^2, [gravity] uniform (validation scenes)
  Contacts contacts;
  Output output;
  Checkpoint checkpoint;
  Diagnostics diagnostics;
  Domain domain;
  std::optional<Handoff> handoff;  // [handoff], if the file has one
  std::vector<ResolvedKey> resolved;
};

}  // namespace gravel::config
