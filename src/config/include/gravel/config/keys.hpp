// config: every key of the config, declared once — one table per section (KeySpec, key_spec.hpp). The
// typed structs of config.hpp take their defaults from here, the readers their types, ranges and errors,
// `gravel check` its keys and `gravel check --reference` writes docs/config.md from them. Rules that
// involve several keys (one of t_end / n_steps; plummer_length only with softening = "plummer") are code
// beside the readers in src/config.
#pragma once

#include <span>

#include "gravel/config/key_spec.hpp"
#include "gravel/core/constants.hpp"
#include "gravel/core/units.hpp"

namespace gravel::config::keys {

// One key per entry, in the order of the docs (clang-format would put every field on a line of its own).
// clang-format off
namespace detail {
using T = Type;
using N = Need;
namespace u = units;

// ---- [run] ----------------------------------------------------------------------------------------------
inline constexpr KeySpec run[] = {
    {.name = "name", .type = T::text, .text = "run",
     .doc = "name of the run: the default output directory is out/<name>; no '/' or control characters"},
    {.name = "t_end", .type = T::quantity, .dimension = u::time, .need = N::optional, .range = at_least(0),
     .doc = "simulated time at which the run stops (give t_end or n_steps)"},
    {.name = "n_steps", .type = T::integer, .need = N::optional, .range = at_least(0),
     .doc = "or: the number of steps to take"},
    {.name = "dt", .type = T::quantity, .dimension = u::time, .need = N::required, .range = above(0),
     .doc = "fixed step; \"auto\": the contact duration / contacts.ssdem.steps_per_contact", .word = "auto"},
    {.name = "seed", .type = T::integer, .integer = 1, .range = at_least(0),
     .doc = "seed of every random choice of the run (initial conditions too)"},
    {.name = "stop_when", .type = T::choice, .text = "end", .options = "end largest_remnant_steady",
     .doc = "end: at t_end / n_steps; largest_remnant_steady: also once the largest remnant's mass has "
            "changed by less than steady_tolerance over steady_window (needs [analysis] every)"},
    {.name = "steady_tolerance", .number = 1e-3, .range = above(0),
     .doc = "largest_remnant_steady: the relative change of M_lr / M_tot allowed over the window"},
    {.name = "steady_window", .type = T::quantity, .dimension = u::time, .need = N::optional,
     .range = above(0), .doc = "largest_remnant_steady: the simulated time over which it must hold "
     "(then required)"},
    {.name = "escape_radius", .need = N::optional, .range = above(1),
     .doc = "retire escapers: a particle beyond this many initial system radii from the centre of mass "
            "(the farthest sphere surface at step 0), moving outward, unbound and touching nothing, leaves "
            "the run for escapers.h5 at a diagnostics step; absent: none leave"},
};

// ---- [initial] ------------------------------------------------------------------------------------------
inline constexpr KeySpec initial[] = {
    {.name = "kind", .type = T::choice, .need = N::required,
     .options = "uniform_sphere plummer kepler sphere_cloud snapshot ss handoff impact",
     .doc = "where the particles come from; the keys of each kind follow"},
};
inline constexpr KeySpec uniform_sphere[] = {
    {.name = "n", .type = T::integer, .need = N::required, .range = at_least(1),
     .doc = "number of particles"},
    {.name = "total_mass", .type = T::quantity, .dimension = u::mass, .need = N::required, .range = above(0),
     .doc = "mass of the sphere"},
    {.name = "radius", .type = T::quantity, .dimension = u::length, .need = N::required, .range = above(0),
     .doc = "radius of the sphere"},
    {.name = "particle_radius", .type = T::quantity, .dimension = u::length, .need = N::derived,
     .range = above(0), .rule = "radius (0.01 / n)^(1/3): the particles fill 1 % of the volume",
     .doc = "radius of each particle (a small softening for a cold collapse)"},
    {.name = "spin_period", .type = T::quantity, .dimension = u::time, .need = N::optional, .range = above(0),
     .doc = "rigid rotation about z with this period (absent: at rest)"},
};
inline constexpr KeySpec plummer[] = {
    {.name = "n", .type = T::integer, .need = N::required, .range = at_least(1),
     .doc = "number of particles"},
    {.name = "total_mass", .type = T::quantity, .dimension = u::mass, .need = N::required, .range = above(0),
     .doc = "mass of the cluster"},
    {.name = "scale_radius", .type = T::quantity, .dimension = u::length, .need = N::required,
     .range = above(0), .doc = "Plummer scale radius"},
    {.name = "particle_radius", .type = T::quantity, .dimension = u::length, .need = N::derived,
     .range = above(0), .rule = "1e-3 scale_radius", .doc = "radius of each particle"},
    {.name = "cutoff", .number = 10.0, .range = above(1), .doc = "truncation radius, in scale radii",
     .hint = "scale radii"},
};
inline constexpr KeySpec kepler[] = {
    {.name = "primary_mass", .type = T::quantity, .dimension = u::mass, .need = N::required,
     .range = above(0), .doc = "mass of the heavier body"},
    {.name = "secondary_mass", .type = T::quantity, .dimension = u::mass, .need = N::required,
     .range = above(0), .doc = "mass of the other body"},
    {.name = "semi_major_axis", .type = T::quantity, .dimension = u::length, .need = N::required,
     .range = above(0), .doc = "semi-major axis of the relative orbit"},
    {.name = "eccentricity", .range = closed_open(0, 1), .doc = "eccentricity of the orbit",
     .hint = "a bound orbit"},
    {.name = "start", .type = T::choice, .text = "pericentre", .options = "pericentre apocentre",
     .doc = "where on the orbit the bodies start"},
    {.name = "particle_radius", .type = T::quantity, .dimension = u::length, .range = at_least(0),
     .doc = "radius of both bodies (0: point masses, pure Newtonian gravity)", .hint = "0: point masses"},
};
inline constexpr KeySpec sphere_cloud[] = {
    {.name = "n", .type = T::integer, .need = N::required, .range = at_least(1), .doc = "number of spheres"},
    {.name = "radius", .type = T::quantity, .dimension = u::length, .need = N::required, .range = above(0),
     .doc = "radius of each sphere"},
    {.name = "density", .type = T::quantity, .dimension = u::density, .need = N::required, .range = above(0),
     .doc = "density of the spheres' material"},
    {.name = "packing_fraction", .number = 0.2, .range = open_closed(0, 0.6),
     .doc = "packing fraction of the cloud (a random packing, the n spheres nearest its centre)",
     .hint = "a random packing jams near 0.64"},
    {.name = "velocity_dispersion", .type = T::quantity, .dimension = u::speed, .range = at_least(0),
     .doc = "isotropic Gaussian velocities, per axis"},
    {.name = "spin_period", .type = T::quantity, .dimension = u::time, .need = N::optional, .range = above(0),
     .doc = "rigid rotation about z with this period (absent: no rotation)"},
};
inline constexpr KeySpec snapshot[] = {
    {.name = "file", .type = T::text, .need = N::required, .doc = "a gravel HDF5 snapshot or checkpoint"},
};
inline constexpr KeySpec ss[] = {
    {.name = "file", .type = T::text, .need = N::required,
     .doc = "a pkdgrav .ss file (converted from AU, solar masses, G = 1)"},
};

inline constexpr KeySpec impact[] = {
    {.name = "speed", .type = T::quantity, .dimension = u::speed, .need = N::required, .range = above(0),
     .doc = "relative speed of the bodies' centres of mass at first contact"},
    {.name = "angle", .need = N::optional, .range = closed_open(0, 90),
     .doc = "impact angle at first contact, degrees between the relative velocity and the line of "
            "centres (0: head-on); or impact_parameter", .hint = "degrees; 0 is head-on"},
    {.name = "impact_parameter", .need = N::optional, .range = closed_open(0, 1),
     .doc = "or: sin(angle), the impact parameter in units of the sum of the bodies' radii"},
    {.name = "separation", .number = 2.0, .range = above(1),
     .doc = "distance of the centres at the start, in units of the sum of the bodies' radii",
     .hint = "in sums of the radii; > 1 starts them apart"},
    {.name = "frame", .type = T::choice, .text = "barycentric", .options = "barycentric target",
     .doc = "barycentric: centre of mass at rest at the origin; target: the target at rest at the origin "
            "at the start"},
};
inline constexpr KeySpec impact_body[] = {
    {.name = "kind", .type = T::choice, .need = N::required, .options = "hcp random settled snapshot ss",
     .doc = "a rubble pile of equal spheres (hcp lattice, random packing or settled under its own "
            "gravity), or a gravel snapshot (a handoff output too) or pkdgrav .ss file"},
    {.name = "n", .type = T::integer, .need = N::required, .range = at_least(1),
     .doc = "rubble piles: the number of spheres (hcp: about, within a few per cent)"},
    {.name = "radius", .type = T::quantity, .dimension = u::length, .need = N::required, .range = above(0),
     .doc = "rubble piles: the body's radius"},
    {.name = "bulk_density", .type = T::quantity, .dimension = u::density, .need = N::required,
     .range = above(0), .doc = "rubble piles: the body's mass / (4/3 pi radius^3)"},
    {.name = "packing_fraction", .number = 0.55, .range = open_closed(0, 0.6),
     .doc = "random: the packing fraction of the random packing", .hint = "a random packing jams near 0.64"},
    {.name = "spin_period", .type = T::quantity, .dimension = u::time, .need = N::optional, .range = above(0),
     .doc = "rubble piles: rigid rotation with this period about spin_axis (absent: no rotation)"},
    {.name = "spin_axis", .type = T::vector3, .vector = {0, 0, 1},
     .doc = "rubble piles: the direction of the spin (normalised)"},
    {.name = "file", .type = T::text, .need = N::required,
     .doc = "snapshot, ss: the file; its particles keep their velocities about their centre of mass"},
};

// ---- [gravity] ------------------------------------------------------------------------------------------
inline constexpr KeySpec gravity[] = {
    {.name = "solver", .type = T::choice, .text = "tree", .options = "tree direct none",
     .doc = "Barnes-Hut tree with multipoles; exact O(N^2) direct summation (the reference); or none"},
    {.name = "G", .type = T::quantity, .dimension = u::gravitational_constant, .number = constants::G,
     .range = above(0), .doc = "gravitational constant (tree and direct)"},
    {.name = "softening", .type = T::choice, .text = "spline", .options = "spline plummer",
     .doc = "spline: 2h = R_i + R_j, Newtonian once the spheres no longer overlap; plummer: direct only"},
    {.name = "plummer_length", .type = T::quantity, .dimension = u::length, .need = N::required,
     .range = above(0), .doc = "Plummer softening length (softening = \"plummer\" only, then required)"},
    {.name = "theta", .number = 0.7, .range = open_closed(0, 1),
     .doc = "opening angle (tree): r_open = max(b_max, 2 b_max / (sqrt(3) theta))",
     .hint = "opening angle; 0.5-0.8 is usual"},
    {.name = "order", .type = T::integer, .integer = 4, .range = closed(1, 4),
     .doc = "multipole order (tree): 1 monopole ... 4 hexadecapole", .hint = "monopole to hexadecapole"},
    {.name = "bucket_size", .type = T::integer, .integer = 16, .range = closed(1, 256),
     .doc = "most particles in a leaf of the tree (tree)"},
    {.name = "uniform", .type = T::vector3, .dimension = u::acceleration,
     .doc = "a uniform gravitational field added to every particle (validation scenes)"},
    {.name = "max_substeps", .type = T::integer, .integer = 1, .range = closed(1, 1000),
     .doc = "multi-rate stepping: gravity is evaluated every k contact steps (k <= max_substeps) and kicks "
            "k dt / 2 at both ends of them (impulse splitting); 1 evaluates it every step",
     .hint = "1 (every step), or 10-50 for a reaccumulation"},
    {.name = "substep_eta", .number = 0.03, .range = open_closed(0, 1),
     .doc = "multi-rate stepping: k dt <= substep_eta x min over particles of sqrt(R / |a_gravity|), the "
            "time to fall one radius from rest"},
};

// ---- [contacts] -----------------------------------------------------------------------------------------
inline constexpr KeySpec contacts[] = {
    {.name = "model", .type = T::choice, .text = "none", .options = "none ssdem hard_sphere",
     .doc = "none builds no contact module at all; ssdem: pkdgrav's soft-sphere DEM ([contacts.ssdem]); "
            "hard_sphere: collisions found within the drift, merged or bounced ([contacts.hard_sphere])"},
};
inline constexpr KeySpec hard_sphere[] = {
    {.name = "outcomes", .type = T::choice, .text = "merge_or_bounce", .options = "merge bounce merge_or_bounce",
     .doc = "merge: every collision merges; bounce: every one bounces; merge_or_bounce: merge when slow "
            "enough (and, with spin_check, not spinning beyond breakup), else bounce (pkdgrav iOutcomes)"},
    {.name = "merge_limit", .number = 1.0,
     .doc = "merge at a relative speed <= merge_limit x the mutual escape speed; a negative value is an "
            "absolute speed in m/s (pkdgrav dMergeLimit)"},
    {.name = "eps_n", .number = 0.8, .range = closed(0, 1), .doc = "normal coefficient of restitution of a "
     "bounce (pkdgrav dEpsN)", .hint = "normal restitution"},
    {.name = "eps_t", .number = 1.0, .range = closed(-1, 1),
     .doc = "tangential coefficient of restitution of a bounce: 1 smooth, -1 perfectly rough (pkdgrav "
            "dEpsT)",
     .hint = "tangential restitution"},
    {.name = "elastic_below", .number = 1.0, .range = at_least(0),
     .doc = "a bounce slower along the line of centres than elastic_below x the mutual escape speed is "
            "elastic (eps_n = 1): spheres coming to rest in a pile then hop instead of collapsing "
            "inelastically, bouncing ever more often within one step (pkdgrav's minimum bounce speed)",
     .hint = "resting contact"},
    {.name = "spin_check", .type = T::boolean, .flag = true,
     .doc = "with merge_or_bounce: a merge whose product would spin faster than breakup (w^2 > G M / R^3) "
            "bounces instead"},
    {.name = "merge_density", .type = T::quantity, .dimension = u::density, .need = N::optional,
     .range = above(0),
     .doc = "bulk density of a merged body (pkdgrav dDensity); absent: the volume is kept"},
    {.name = "max_bounces_per_step", .type = T::integer, .integer = 10000, .range = at_least(1),
     .doc = "a body bouncing more often in one step stops the run (an inelastic collapse: with "
            "elastic_below = 0, spheres at rest on each other bounce without end); a sphere rattling in "
            "the cage of a settled pile bounces tens of times a step"},
    {.name = "overlap", .type = T::choice, .text = "error", .options = "error merge push_apart",
     .doc = "spheres that overlap at the start of a step: error stops the run naming them; merge merges "
            "them; push_apart moves each pair apart to touching along its line of centres, the centre of "
            "mass kept (pkdgrav iOverlapOption)"},
};
inline constexpr KeySpec ssdem[] = {
    {.name = "k_n", .type = T::quantity, .dimension = u::stiffness, .need = N::derived, .range = above(0),
     .rule = "m_max (max_speed / (max_overlap R_min))^2 over the particles, when max_speed is given",
     .doc = "normal spring constant (give k_n, or max_speed and max_overlap)"},
    {.name = "max_overlap", .number = 0.01, .range = closed(1e-6, 0.5),
     .doc = "largest overlap allowed for the derived k_n, in smallest radii",
     .hint = "of the smallest radius"},
    {.name = "max_speed", .type = T::quantity, .dimension = u::speed, .need = N::optional, .range = above(0),
     .doc = "largest impact speed for the derived k_n"},
    {.name = "k_t", .type = T::quantity, .dimension = u::stiffness, .need = N::derived, .range = at_least(0),
     .rule = "2/7 k_n", .doc = "tangential spring constant"},
    {.name = "eps_n", .number = 0.5, .range = closed(1e-6, 1), .doc = "normal coefficient of restitution",
     .hint = "normal restitution"},
    {.name = "eps_t", .number = 1.0, .range = closed(1e-6, 1),
     .doc = "tangential coefficient of restitution of the dashpot (1: no tangential damping)",
     .hint = "tangential restitution of the dashpot"},
    {.name = "mu_s", .range = closed(0, 10), .doc = "static friction (0: no tangential force or twisting)",
     .hint = "static friction"},
    {.name = "mu_r", .range = closed(0, 10), .doc = "rolling friction (0: no rolling resistance)",
     .hint = "rolling friction"},
    {.name = "mu_t", .range = closed(0, 10), .doc = "twisting friction (0: no twisting resistance)",
     .hint = "twisting friction"},
    {.name = "beta", .number = 0.5, .range = closed(1e-3, 1),
     .doc = "shape parameter of rolling, twisting and cohesion (Zhang et al. 2017)",
     .hint = "shape parameter"},
    {.name = "cohesion", .type = T::quantity, .dimension = u::pressure, .range = at_least(0),
     .doc = "interparticle cohesive strength (Zhang et al. 2018; 0: none)"},
    {.name = "slip", .type = T::choice, .text = "pkdgrav", .options = "pkdgrav cundall_strack",
     .doc = "pkdgrav: a slipping spring lets go; cundall_strack: it is rescaled to the Coulomb limit"},
    {.name = "steps_per_contact", .number = 30.0, .range = at_least(5),
     .doc = "the timestep guard: dt <= contact duration / steps_per_contact",
     .hint = "pkdgrav: 10-20 minimum, ~50 preferred"},
    {.name = "skin", .number = 0.1, .range = closed(1e-3, 10), .doc = "Verlet-list margin, in smallest radii",
     .hint = "Verlet-list margin in smallest radii"},
};
inline constexpr KeySpec walls[] = {
    {.name = "point", .type = T::vector3, .dimension = u::length, .doc = "a point of the plane"},
    {.name = "normal", .type = T::vector3, .need = N::required,
     .doc = "normal of the plane, towards the particles' side (normalised on reading)"},
};
inline constexpr KeySpec fixed[] = {
    {.name = "position", .type = T::vector3, .dimension = u::length, .need = N::required,
     .doc = "centre of the sphere"},
    {.name = "radius", .type = T::quantity, .dimension = u::length, .need = N::required, .range = above(0),
     .doc = "radius of the sphere"},
};

// ---- [output], [checkpoint], [diagnostics], [domain] ----------------------------------------------------
inline constexpr KeySpec output[] = {
    {.name = "dir", .type = T::text, .need = N::derived, .rule = "out/<run.name>",
     .doc = "directory of the snapshots, checkpoints and log"},
    {.name = "snapshot_every", .type = T::integer, .range = at_least(0),
     .doc = "steps between snapshots (0: off)", .hint = "0: off"},
    {.name = "snapshot_interval", .type = T::quantity, .dimension = u::time, .need = N::optional,
     .range = above(0), .doc = "simulated time between snapshots"},
    {.name = "initial_snapshot", .type = T::boolean, .flag = true, .doc = "write a snapshot of step 0"},
    {.name = "final_snapshot", .type = T::boolean, .flag = true, .doc = "write a snapshot of the last step"},
    {.name = "ss_copy", .type = T::boolean, .doc = "also write each snapshot as a pkdgrav .ss file"},
};
inline constexpr KeySpec checkpoint[] = {
    {.name = "every", .type = T::integer, .range = at_least(0), .doc = "steps between checkpoints (0: off)",
     .hint = "steps between checkpoints; 0: off"},
    {.name = "wall_interval", .type = T::quantity, .dimension = u::time, .number = 3600.0,
     .range = at_least(0), .doc = "wall-clock time between checkpoints (0: off)", .hint = "0: off"},
    {.name = "keep", .type = T::integer, .integer = 3, .range = closed(1, 1000),
     .doc = "how many of the newest checkpoints to keep"},
    {.name = "at_end", .type = T::boolean, .flag = true,
     .doc = "write one when the run ends (also on SIGTERM or SIGINT)"},
};
inline constexpr KeySpec diagnostics[] = {
    {.name = "every", .type = T::integer, .integer = 10, .range = at_least(1),
     .doc = "steps between energy and momentum reports", .hint = "steps between reports"},
    {.name = "progress", .type = T::choice, .text = "auto", .options = "auto on off",
     .doc = "progress bar (auto: on a terminal)"},
};
inline constexpr KeySpec domain[] = {
    {.name = "rebalance_threshold", .number = 0.1, .range = at_least(0),
     .doc = "recompute the ORB domains when (max rank work / mean) - 1 exceeds this",
     .hint = "e.g. 0.1: rebalance when a rank has 10 % more work than the mean"},
    {.name = "rebalance_every", .type = T::integer, .range = at_least(0),
     .doc = "or every this many steps (0: only by the threshold)", .hint = "steps; 0: only by the threshold"},
    {.name = "reproducible", .type = T::boolean,
     .doc = "the same bits on any rank count (O(N) memory and traffic per rank: validation, N up to ~1e5)"},
};

inline constexpr KeySpec analysis[] = {
    {.name = "every", .type = T::integer, .range = at_least(0),
     .doc = "steps between rows of analysis.csv: the largest remnant's mass, spin and the number of "
            "aggregates (0: off)", .hint = "steps; 0: off"},
    {.name = "gap", .number = 0.1, .range = at_least(0),
     .doc = "spheres closer than R_i + R_j + gap min(R_i, R_j) belong to one aggregate"},
    {.name = "join", .type = T::choice, .text = "bound", .options = "bound none",
     .doc = "bound: aggregates bound to each other on colliding orbits count as one (gravel analyse)"},
};

// ---- [handoff] ------------------------------------------------------------------------------------------
inline constexpr KeySpec handoff[] = {
    {.name = "input", .type = T::text, .need = N::required, .doc = "the SPH end state"},
    {.name = "format", .type = T::choice, .text = "auto", .options = "auto miluphcuda swift gadget text",
     .doc = "format of the input (auto: from its contents)"},
    {.name = "seed", .type = T::integer, .integer = 1, .range = at_least(0),
     .doc = "seed of the packing's placement"},
    {.name = "plot_dir", .type = T::text,
     .doc = "directory for the handoff's plots (\"\": none; gravel handoff --plot DIR overrides it)"},
};
inline constexpr KeySpec handoff_units[] = {
    {.name = "length", .type = T::quantity, .dimension = u::length, .number = 1.0, .range = above(0),
     .doc = "SI value of the file's unit of length"},
    {.name = "mass", .type = T::quantity, .dimension = u::mass, .number = 1.0, .range = above(0),
     .doc = "SI value of the file's unit of mass"},
    {.name = "time", .type = T::quantity, .dimension = u::time, .number = 1.0, .range = above(0),
     .doc = "SI value of the file's unit of time"},
};
/// A column of a text table: 0-based, `index` by default.
constexpr KeySpec column(std::string_view key, std::int64_t index, std::string_view doc) {
  return {.name = key,
          .type = T::integer,
          .integer = index,
          .range = at_least(0),
          .doc = doc,
          .hint = "a column number; the first column is 0"};
}
inline constexpr KeySpec handoff_columns[] = {
    column("x", 0, "column of x"),
    column("y", 1, "column of y"),
    column("z", 2, "column of z"),
    column("vx", 3, "column of v_x"),
    column("vy", 4, "column of v_y"),
    column("vz", 5, "column of v_z"),
    column("mass", 6, "column of the mass"),
    column("density", 7, "column of the density"),
    column("smoothing_length", 8, "column of the smoothing length"),
    {.name = "material", .type = T::integer, .need = N::optional, .range = at_least(0),
     .doc = "column of the material id (absent: one material)",
     .hint = "a column number; the first column is 0"},
    {.name = "damage", .type = T::integer, .need = N::optional, .range = at_least(0),
     .doc = "column of the damage (absent: none)", .hint = "a column number; the first column is 0"},
};
inline constexpr KeySpec handoff_split[] = {
    {.name = "scale", .type = T::choice, .text = "spacing", .options = "spacing smoothing_length",
     .doc = "length scale of the friends-of-friends linking"},
    {.name = "linking_factor", .number = 1.5, .range = above(0),
     .doc = "linking length in units of the scale"},
    {.name = "rule", .type = T::choice, .text = "add_remove", .options = "add_remove add_only",
     .doc = "how particles join or leave the core"},
    {.name = "connected_only", .type = T::boolean, .flag = true,
     .doc = "keep only the core's connected part"},
    {.name = "density_fraction", .range = closed_open(0, 1),
     .doc = "core particles need this fraction of the reference density (0: no threshold)",
     .hint = "0 = no density threshold"},
    {.name = "reference_density", .type = T::quantity, .dimension = u::density, .range = at_least(0),
     .doc = "reference density of the threshold (0: the median SPH density)",
     .hint = "0 = the median SPH density"},
    {.name = "max_damage", .number = 1.0, .range = above(0),
     .doc = "core particles have at most this damage (>= 1: no threshold)",
     .hint = ">= 1 = no damage threshold"},
    {.name = "min_fragment_sph", .type = T::integer, .integer = 10, .range = at_least(4),
     .doc = "groups of the rest this large are resampled like the core",
     .hint = "a shape needs four points not in a plane"},
};
inline constexpr KeySpec handoff_shape[] = {
    {.name = "alpha_multiple", .number = 2.0, .range = above(0), .doc = "alpha radius in SPH spacings",
     .hint = "alpha radius in SPH spacings, 1.5-3 usual"},
    {.name = "out", .type = T::text,
     .doc = "write the core's shape to this .off or .ply file (\"\": not written)"},
};
inline constexpr KeySpec handoff_aggregate[] = {
    {.name = "kind", .type = T::choice, .text = "hcp", .options = "hcp random settled",
     .doc = "HCP lattice, random close packing, or spheres settled under their own gravity"},
    {.name = "n_core", .type = T::integer, .need = N::optional, .range = at_least(1),
     .doc = "spheres in the core (give n_core or n_out)"},
    {.name = "n_out", .type = T::integer, .need = N::optional, .range = at_least(1),
     .doc = "spheres in all: n_core = n_out - the ejecta's"},
    {.name = "packing_fraction", .number = 0.6, .range = open(0, 0.7),
     .doc = "packing fraction of the random packing (kind = \"random\" only)",
     .hint = "equal spheres jam near 0.64"},
    {.name = "mu_s", .number = 0.5, .range = at_least(0),
     .doc = "static friction of the settling (kind = \"settled\" only)",
     .hint = "static friction of the settling"},
    {.name = "mu_r", .number = 0.5, .range = at_least(0),
     .doc = "rolling friction of the settling (kind = \"settled\" only)",
     .hint = "rolling friction of the settling"},
    {.name = "eps_n", .number = 0.3, .range = open_closed(0, 1),
     .doc = "normal restitution of the settling (kind = \"settled\" only)",
     .hint = "normal restitution of the settling"},
    {.name = "settle_max_n", .type = T::integer, .integer = 250000, .range = at_least(100),
     .doc = "most spheres it may settle, a bound on the time (kind = \"settled\" only)"},
    {.name = "settle_max_steps", .type = T::integer, .integer = 100000, .range = at_least(1),
     .doc = "most steps of the settling (kind = \"settled\" only)"},
    {.name = "density_rule", .type = T::choice, .text = "mass_consistent",
     .options = "mass_consistent grain_density",
     .doc = "sphere masses from the SPH mass they replace, or from grain_density"},
    {.name = "grain_density", .type = T::quantity, .dimension = u::density, .need = N::required,
     .range = above(0),
     .doc = "density of the spheres (density_rule = \"grain_density\" only, then required)"},
};
inline constexpr KeySpec handoff_remap[] = {
    {.name = "interpolation", .type = T::choice, .text = "nearest", .options = "nearest shepard linear",
     .doc = "how the SPH velocity field is carried to the spheres"},
    {.name = "neighbours", .type = T::integer, .integer = 32, .range = at_least(4),
     .doc = "SPH neighbours of each sphere (shepard, linear)"},
    {.name = "kernel_support", .number = 2.0, .range = above(0), .doc = "kernel support in smoothing lengths",
     .hint = "smoothing lengths; 2 for Monaghan's h"},
    {.name = "spins", .type = T::choice, .text = "none", .options = "none curl",
     .doc = "spins of the spheres: none, or half the curl of the velocity field"},
};
inline constexpr KeySpec handoff_spray[] = {
    {.name = "density", .type = T::quantity, .dimension = u::density, .need = N::optional, .range = above(0),
     .doc = "density of every spray sphere (absent: each material's)",
     .hint = "or absent: each material's density"},
    {.name = "thin", .type = T::choice, .text = "auto", .options = "auto always never",
     .doc = "merge spray within groups to the resampled spheres' mass (auto: when n_out needs it)"},
};

}  // namespace detail
// clang-format on

// The tables, in the order of docs/config.md.
inline constexpr Table run{"run", detail::run, "How long to run and with which step."};
inline constexpr Table initial{"initial", detail::initial, "Where the particles come from."};
inline constexpr Table uniform_sphere{"initial", detail::uniform_sphere,
                                      "A uniform-density sphere, at rest unless spin_period is set.",
                                      "kind = \"uniform_sphere\""};
inline constexpr Table plummer{"initial", detail::plummer,
                               "A Plummer sphere in virial equilibrium (Aarseth, Henon & Wielen 1974).",
                               "kind = \"plummer\""};
inline constexpr Table kepler{
    "initial", detail::kepler,
    "Two bodies on a Kepler orbit in the x-y plane, centre of mass at rest at the origin.",
    "kind = \"kepler\""};
inline constexpr Table sphere_cloud{"initial", detail::sphere_cloud,
                                    "Equal spheres that do not overlap, at random in a ball.",
                                    "kind = \"sphere_cloud\""};
inline constexpr Table snapshot{"initial", detail::snapshot, "A gravel snapshot as initial conditions.",
                                "kind = \"snapshot\""};
inline constexpr Table ss{"initial", detail::ss, "A pkdgrav .ss file as initial conditions.",
                          "kind = \"ss\""};
inline constexpr Table impact{"initial", detail::impact,
                              "Two bodies, a target and an impactor, set on the two-body orbit that makes "
                              "them meet at the given speed and angle; [initial.target] and "
                              "[initial.impactor] describe them.",
                              "kind = \"impact\""};
inline constexpr Table impact_target{"initial.target", detail::impact_body,
                                     "The target of kind = \"impact\" (keys by its own kind)."};
inline constexpr Table impact_impactor{"initial.impactor", detail::impact_body,
                                       "The impactor of kind = \"impact\" (keys as for the target)."};
inline constexpr Table from_handoff{"initial",
                                    {},
                                    "The particles come from the [handoff] section's SPH end state, turned "
                                    "into initial conditions before step 0. No keys of its own.",
                                    "kind = \"handoff\""};
/// The kinds of [initial], in the order of its `kind` options.
inline constexpr Table initial_kinds[] = {uniform_sphere, plummer, kepler,       sphere_cloud,
                                          snapshot,       ss,      from_handoff, impact};

inline constexpr Table gravity{"gravity", detail::gravity, "Self-gravity of the particles."};
inline constexpr Table contacts{"contacts", detail::contacts, "Collisions between the particles."};
inline constexpr Table ssdem{"contacts.ssdem", detail::ssdem,
                             "pkdgrav's soft-sphere DEM (PHYSICS.md section 2), with model = \"ssdem\"."};
inline constexpr Table hard_sphere{
    "contacts.hard_sphere", detail::hard_sphere,
    "Hard spheres with perfect merging and bouncing (PHYSICS.md section 3), with model = \"hard_sphere\"."};
inline constexpr Table walls{"contacts.ssdem.walls", detail::walls,
                             "Infinite plane walls (validation scenes), one table each.", "", true};
inline constexpr Table fixed{"contacts.ssdem.fixed", detail::fixed,
                             "Immovable spheres of infinite mass (validation scenes), one table each.", "",
                             true};
inline constexpr Table output{"output", detail::output, "Snapshots (parallel HDF5 + XDMF)."};
inline constexpr Table checkpoint{"checkpoint", detail::checkpoint,
                                  "Checkpoints (atomic; a run restarts from one on any rank count)."};
inline constexpr Table diagnostics{"diagnostics", detail::diagnostics,
                                   "The log's energy budget and progress."};
inline constexpr Table domain{
    "domain", detail::domain,
    "How the particles are shared out over MPI ranks (orthogonal recursive bisection)."};
inline constexpr Table analysis{"analysis", detail::analysis,
                                "The outcome's time series during the run (analysis.csv)."};
inline constexpr Table handoff{"handoff", detail::handoff,
                               "SPH end state -> initial conditions (docs/handoff.md); with initial.kind = "
                               "\"handoff\" or for gravel handoff."};
inline constexpr Table handoff_units{"handoff.units", detail::handoff_units, "Units of the SPH file."};
inline constexpr Table handoff_columns{
    "handoff.columns", detail::handoff_columns,
    "Text tables only: 0-based column numbers instead of the header names."};
inline constexpr Table handoff_split{"handoff.split", detail::handoff_split,
                                     "Splitting the SPH particles into the core and the ejecta."};
inline constexpr Table handoff_shape{"handoff.shape", detail::handoff_shape, "The alpha shape of the core."};
inline constexpr Table handoff_aggregate{
    "handoff.aggregate", detail::handoff_aggregate,
    "The aggregate of spheres that replaces the core (and each fragment)."};
inline constexpr Table handoff_remap{"handoff.remap", detail::handoff_remap,
                                     "Velocities and spins from the SPH field."};
inline constexpr Table handoff_spray{
    "handoff.spray", detail::handoff_spray,
    "The spray: one sphere per SPH particle of the ejecta outside fragments."};

/// Every table, in the order of docs/config.md.
inline constexpr Table all[] = {run,
                                initial,
                                uniform_sphere,
                                plummer,
                                kepler,
                                sphere_cloud,
                                snapshot,
                                ss,
                                from_handoff,
                                impact,
                                impact_target,
                                impact_impactor,
                                gravity,
                                contacts,
                                ssdem,
                                walls,
                                fixed,
                                hard_sphere,
                                output,
                                checkpoint,
                                diagnostics,
                                domain,
                                analysis,
                                handoff,
                                handoff_units,
                                handoff_columns,
                                handoff_split,
                                handoff_shape,
                                handoff_aggregate,
                                handoff_remap,
                                handoff_spray};

}  // namespace gravel::config::keys
