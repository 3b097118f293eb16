cmake_minimum_required(VERSION 3.25)
project(gravel VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

# Release by default: a Debug build is ~20x slower and useless for physics runs.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRAVEL_NATIVE "Tune for the build machine's CPU (-march=native); the binary may then not run on older CPUs" OFF)
option(GRAVEL_BUILD_TESTS "Build the GoogleTest suites" ON)

# ---- dependencies: all from Debian packages, nothing downloaded -----------------------------------------
set(HDF5_PREFER_PARALLEL TRUE)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "gravel needs parallel HDF5 (Debian: libhdf5-openmpi-dev); found a serial HDF5 at ${HDF5_INCLUDE_DIRS}")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(toml11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(CGAL REQUIRED)          # src/handoff/alpha_shape.cpp and src/analysis/convex_hull.cpp only (slow to compile)
find_package(ZLIB REQUIRED)          # gzip-compressed SPH tables (src/io/sph_text.cpp); comes with libhdf5-dev
find_package(nanoflann QUIET)        # header-only k-d trees of src/handoff; Debian ships its CMake config
if(NOT nanoflann_FOUND)
  message(FATAL_ERROR "gravel needs nanoflann (Debian: libnanoflann-dev; scripts/setup installs it)")
endif()
if(GRAVEL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

add_library(gravel_hdf5 INTERFACE)
target_include_directories(gravel_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(gravel_hdf5 INTERFACE ${HDF5_LIBRARIES})
target_compile_definitions(gravel_hdf5 INTERFACE ${HDF5_DEFINITIONS})

# ---- warnings and code generation ------------------------------------------------------------------------
add_library(gravel_flags INTERFACE)
# -Wno-restrict: GCC 12 false positive on std::string concatenation at -O3 (GCC bug 105329).
target_compile_options(gravel_flags INTERFACE -Wall -Wextra -Wpedantic -Wno-unknown-pragmas -Wno-restrict)
target_compile_features(gravel_flags INTERFACE cxx_std_20)
if(GRAVEL_NATIVE)
  target_compile_options(gravel_flags INTERFACE -march=native)
endif()

# ---- modules: one library per layer, each linked only to the layers below it ----------------------------
# Order (docs/architecture.md, "Module graph"): core, parallel, particles, config, ic, io, domain, tree,
# gravity, merge, integrate, dem, contact, handoff, analysis, sim, cli, bench, app. config holds the typed
# parameter structs of every module (plain data) so that it sits low; ic/ (generators) sits right above it.
# gravel_module(name [INTERFACE] [DIR dir] [DEPENDS ...] [EXTRA ...]) creates gravel_<name> from
# <dir>/*.cpp (dir: src/<name> unless given); INTERFACE makes a header-only module. The module's public
# headers are <dir>/include/gravel/<name>/*.hpp, included as "gravel/<name>/x.hpp"; its private ones sit
# beside its sources. Each module sees its own include/ and those of the modules it links (DEPENDS:
# public, EXTRA: private, e.g. CGAL), and no other: an include of an undeclared module fails to compile
# (tests/layering checks that it does). Declare every module whose headers a module includes, even one
# that arrives through another's public header: scripts/check_modules (run by scripts/test) checks the
# includes against these declarations, and the declarations against the graph in docs/architecture.md.
function(gravel_module name)
  cmake_parse_arguments(M "INTERFACE" "DIR" "DEPENDS;EXTRA" ${ARGN})
  if(NOT M_DIR)
    set(M_DIR src/${name})
  endif()
  if(M_INTERFACE)
    add_library(gravel_${name} INTERFACE)
    target_include_directories(gravel_${name} INTERFACE ${PROJECT_SOURCE_DIR}/${M_DIR}/include)
    target_link_libraries(gravel_${name} INTERFACE gravel_flags ${M_DEPENDS})
    return()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${M_DIR}/*.cpp)
  if(NOT sources)  # a module still being written
    return()
  endif()
  add_library(gravel_${name} STATIC ${sources})
  target_include_directories(gravel_${name} PUBLIC ${PROJECT_SOURCE_DIR}/${M_DIR}/include)
  target_link_libraries(gravel_${name} PUBLIC gravel_flags ${M_DEPENDS} PRIVATE ${M_EXTRA})
endfunction()

gravel_module(core      DEPENDS Eigen3::Eigen)
gravel_module(parallel  DEPENDS gravel_core MPI::MPI_CXX)
gravel_module(particles DEPENDS gravel_core OpenMP::OpenMP_CXX)
gravel_module(config    DEPENDS gravel_core toml11::toml11)
gravel_module(ic        DEPENDS gravel_particles gravel_parallel gravel_config gravel_core DIR ic)
gravel_module(io        DEPENDS gravel_particles gravel_parallel gravel_core EXTRA gravel_hdf5 ZLIB::ZLIB)
# `gravel handoff --plot`, handoff.plot_dir and `gravel analyse --plot` run their scripts/plot_*.py from
# here (GRAVEL_SCRIPTS_DIR in the environment overrides it at run time).
set_source_files_properties(src/io/plot_script.cpp PROPERTIES
  COMPILE_DEFINITIONS "GRAVEL_SCRIPTS_DIR=\"${PROJECT_SOURCE_DIR}/scripts\"")
gravel_module(domain    DEPENDS gravel_particles gravel_parallel gravel_config gravel_core)
gravel_module(tree      DEPENDS gravel_particles gravel_core OpenMP::OpenMP_CXX)
gravel_module(gravity   DEPENDS gravel_tree gravel_particles gravel_parallel gravel_config gravel_core)
# merge: hard-sphere collisions (bounce, merge-or-bounce, a drift with its collisions) and the removal
# of overlaps by merging (the handoff's spray); M, P and L are kept.
gravel_module(merge     DEPENDS gravel_particles gravel_core)
# The merge ledger's O(N) loop: selects and an OpenMP simd reduction (compile-time only, no runtime).
set_source_files_properties(src/merge/merge_ledger_kernel.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-fopenmp-simd")
# integrate: the kicks and drifts (the fused kick-drift with its per-block watch).
gravel_module(integrate DEPENDS gravel_particles OpenMP::OpenMP_CXX)
# errno from sqrt is never read; without this flag GCC will not vectorise loops that call sqrt.
target_compile_options(gravel_gravity PRIVATE -fno-math-errno)
# The direct-summation tile kernel: its test for softened (overlapping) pairs is a select, which GCC keeps as
# a branch under -ftrapping-math wherever there are no AVX-512 masks — the AVX2 and SSE2 clones stayed
# scalar, 4x slower. We never trap on FP exceptions; the flag changes no result (no reassociation).
set_source_files_properties(src/gravity/direct_kernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
# The tree kernels, once per instruction set; kernel_dispatch.cpp picks one at run time, so one binary
# runs on old cluster nodes and uses AVX-512 where it exists (GRAVEL_SIMD=sse2|avx2|avx512 overrides).
set_source_files_properties(src/gravity/tree_kernels_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mavx2;-mfma;-Wno-maybe-uninitialized")
# (GCC 12 warns inside its own AVX-512 headers about _mm512_undefined_ps: GCC bug 105593.)
set_source_files_properties(src/gravity/tree_kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
# dem: the SSDEM contact law, header-only (pure kernel functions that contact/'s loops inline).
gravel_module(dem       INTERFACE DEPENDS gravel_core)
# contact: the collision models of a run: SSDEM (broad phase, pair loop, histories; the law itself is
# header-only in dem/) and hard spheres (merge/'s colliding drift).
gravel_module(contact   DEPENDS gravel_dem gravel_merge gravel_tree gravel_domain gravel_integrate gravel_io
                                gravel_particles gravel_parallel gravel_config gravel_core OpenMP::OpenMP_CXX)
target_compile_options(gravel_contact PRIVATE -fno-math-errno)
# The pair kernel once per instruction set, chosen at run time like the gravity kernels. Its branches are
# selects: -fno-trapping-math lets the compiler evaluate both sides (we never trap on FP exceptions); it
# changes no result (no reassociation, unlike -ffast-math). GCC 12's generic tuning loads a gathered
# vector element by element; the AVX-512 kernel gathers the pairs' bodies, so it asks for the instructions.
# (GCC bug 105593 again, as -Wuninitialized once the blocks' lane count is a constant.)
set_source_files_properties(src/contact/pair_kernel_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx2;-mfma;-mprefer-vector-width=512;-fno-trapping-math;-Wno-maybe-uninitialized;-Wno-uninitialized;-mtune-ctrl=use_gather,use_gather_4parts,use_gather_2parts")
set_source_files_properties(src/contact/pair_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-fno-trapping-math")
set_source_files_properties(src/contact/pair_kernel_sse2.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
# handoff: SPH end state -> initial conditions, its CGAL in alpha_shape.cpp. The settled aggregate
# (settle.cpp) runs our own SSDEM and tree gravity; its k-d trees are nanoflann's (point_kdtree.hpp).
gravel_module(handoff   DEPENDS gravel_contact gravel_gravity gravel_integrate gravel_merge gravel_io
                                gravel_ic gravel_particles gravel_parallel gravel_config gravel_core
                        EXTRA CGAL::CGAL nanoflann::nanoflann)
# analysis: energy budget, the NaN guard, and the outcome of a run (aggregates, orbits, the largest
# remnant's convex hull: CGAL in analysis/convex_hull.cpp alone).
gravel_module(analysis  DEPENDS gravel_domain gravel_particles gravel_parallel gravel_core EXTRA CGAL::CGAL)
gravel_module(sim       DEPENDS gravel_gravity gravel_contact gravel_domain gravel_integrate gravel_analysis
                                gravel_io gravel_ic gravel_handoff gravel_particles gravel_parallel
                                gravel_config gravel_core)
# cli: what the subcommands of app and bench share — the option reader, configs read collectively.
gravel_module(cli       DEPENDS gravel_config gravel_parallel gravel_core)
# `gravel bench contacts --ranks R` and `gravel suite` start this binary again under this mpirun.
set_source_files_properties(src/cli/mpirun.cpp PROPERTIES
  COMPILE_DEFINITIONS "GRAVEL_MPIEXEC=\"${MPIEXEC_EXECUTABLE}\"")
# bench: the benchmark and accuracy commands and their scenes (kernel timings, the head-on collision),
# kept out of the physics libraries. The kernels' timings drive gravity's kernels through the public
# kernel interface gravel/gravity/interaction_list.hpp.
gravel_module(bench     DEPENDS gravel_cli gravel_sim gravel_analysis gravel_handoff gravel_gravity gravel_contact gravel_merge
                                gravel_dem gravel_domain gravel_integrate gravel_io gravel_ic
                                gravel_particles gravel_parallel gravel_config gravel_core)
# Only called by `gravel bench kernels` (after checking the CPU), to compare float with double.
set_source_files_properties(src/bench/p2p_double.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mfma;-fopenmp-simd")
# `gravel accuracy --plot` runs scripts/plot_accuracy.py from the source tree.
target_compile_definitions(gravel_bench PRIVATE GRAVEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# app: the `gravel` command; thin, it dispatches to the commands (its own, and bench's).
gravel_module(app       DEPENDS gravel_bench gravel_cli gravel_sim gravel_handoff gravel_analysis gravel_io gravel_ic
                                gravel_parallel gravel_config gravel_core)

# libgravel: everything but main()
add_library(libgravel INTERFACE)
target_link_libraries(libgravel INTERFACE gravel_app)

add_executable(gravel src/main.cpp)
target_link_libraries(gravel PRIVATE libgravel)

if(GRAVEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
