# Test suites, one binary per module and kind. Labels: unit, mpi, validation (physics against known
# answers), long (not in the default run: `ctest -L long`).

set(GRAVEL_MPIRUN ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root)

# The GoogleTest main of every suite, compiled once, and the precompiled header that every suite reuses:
# GoogleTest, MPI, Eigen and the standard library are two thirds of a test's compile time (5.7 of 8.5 s).
# (One per suite cost as much as it saved; in the libraries it saved little and brought GCC 12's false
# -Warray-bounds on std::string.) A suite must compile with the same flags to use it, hence OpenMP for all
# (no test has an OpenMP pragma); GCC warns (-Winvalid-pch) where it cannot use it. A test relying on a
# header it does not include still fails without it: configure with -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON.
add_library(gravel_test_main STATIC support/test_main.cpp)
target_link_libraries(gravel_test_main PUBLIC gravel_flags Eigen3::Eigen GTest::gtest MPI::MPI_CXX OpenMP::OpenMP_CXX)
target_precompile_headers(gravel_test_main PRIVATE <algorithm> <array> <cmath> <cstdint> <cstdio> <filesystem>
  <functional> <map> <memory> <optional> <span> <string> <string_view> <utility> <variant> <vector>
  <Eigen/Core> <Eigen/Geometry> <gtest/gtest.h> <mpi.h>)

# gravel_test(name SOURCES ... LIBS ... [LABELS ...] [NP 1 2 4] [TIMEOUT s] [ARGS ...])
# Without NP: one ctest test running the whole binary (one MPI start-up instead of one per case; the
# GoogleTest report names the failing cases). With NP: the binary under mpirun at each rank count; it fails
# if it fails on any rank.
function(gravel_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS;NP;ARGS" ${ARGN})
  if(NOT T_SOURCES)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} gravel_test_main)
  target_precompile_headers(${name} REUSE_FROM gravel_test_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE GRAVEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             GRAVEL_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if(T_NP)
    foreach(np ${T_NP})
      add_test(NAME ${name}_np${np} COMMAND ${GRAVEL_MPIRUN} -np ${np} $<TARGET_FILE:${name}>)
      # One thread per rank: several ranks share the CI machine's two cores. PROCESSORS: ctest runs
      # nothing beside a job that fills the machine (ranks waiting in MPI spin; sharing the cores with
      # another test made the slowest jobs five times slower).
      set_tests_properties(${name}_np${np} PROPERTIES LABELS "mpi;${T_LABELS}" TIMEOUT ${T_TIMEOUT}
                           ENVIRONMENT OMP_NUM_THREADS=1 PROCESSORS ${np})
    endforeach()
  else()
    add_test(NAME ${name} COMMAND $<TARGET_FILE:${name}> ${T_ARGS})
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

# gravel_suite(module LIBS ... [NP ...]): tests/unit/<module>/*.cpp -> <module>_unit (serial), and
# tests/mpi/<module>/*.cpp -> <module>_mpi at 1, 2 and 4 ranks (or the NP given).
function(gravel_suite module)
  cmake_parse_arguments(S "" "" "LIBS;NP" ${ARGN})
  if(NOT S_NP)
    set(S_NP 1 2 4)
  endif()
  file(GLOB unit CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/*.cpp)
  file(GLOB mpi CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/${module}/*.cpp)
  gravel_test(${module}_unit SOURCES ${unit} LIBS ${S_LIBS} LABELS unit)
  gravel_test(${module}_mpi SOURCES ${mpi} LIBS ${S_LIBS} LABELS mpi NP ${S_NP})
endfunction()

gravel_suite(core      LIBS gravel_core gravel_parallel)
gravel_suite(particles LIBS gravel_particles)
gravel_suite(config    LIBS gravel_config)
if(TARGET config_unit)  # the key-table tests read the reader's internal header (describe_range)
  target_include_directories(config_unit PRIVATE ${PROJECT_SOURCE_DIR}/src/config)
endif()
gravel_suite(ic        LIBS gravel_ic)
gravel_suite(io        LIBS gravel_io gravel_ic gravel_config)
gravel_suite(domain    LIBS gravel_domain gravel_ic NP 1 2 3 4)
gravel_suite(tree      LIBS gravel_tree gravel_ic)
gravel_suite(gravity   LIBS gravel_gravity gravel_domain gravel_analysis gravel_ic NP 1 2 3 4)
gravel_suite(dem       LIBS gravel_dem)
gravel_suite(contact   LIBS gravel_contact gravel_ic NP 1 2 3 4)
foreach(target contact_unit contact_mpi)
  if(TARGET ${target})  # the pair-kernel tests read the kernel's internal header
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src/contact)
  endif()
endforeach()
if(TARGET gravel_merge)
  gravel_suite(merge   LIBS gravel_merge)
endif()
if(TARGET gravel_handoff)
  gravel_suite(handoff LIBS gravel_handoff gravel_ic)
  # ~105 s on a quiet 2-core machine (the settled core of 5,000 spheres alone ~60 s): room for a busy one.
  set_tests_properties(handoff_unit PROPERTIES TIMEOUT 900)
endif()
gravel_suite(integrate LIBS gravel_integrate gravel_gravity gravel_analysis gravel_ic)
gravel_suite(analysis  LIBS gravel_analysis gravel_ic NP 1 3)
# The rank-count test runs its scene on 1, 2, ... and all the job's ranks itself: 4 covers 1 to 4.
gravel_suite(sim       LIBS libgravel NP 4)

# Physics against analytic answers (serial; a few seconds to a minute each).
# The slowest suites of the binary are tests of their own, so that ctest can run them beside others; the
# test named `validation` runs all the rest. They use every core (OpenMP), hence PROCESSORS.
file(GLOB validation_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*.cpp)
set(validation_own_suites ColdCollapse TreeEnergy SsdemRubblePile SsdemExtreme)
list(TRANSFORM validation_own_suites APPEND ".*" OUTPUT_VARIABLE validation_own_filters)
list(JOIN validation_own_filters ":" validation_others)
gravel_test(validation SOURCES ${validation_sources} LIBS libgravel LABELS validation TIMEOUT 900
            ARGS --gtest_filter=-${validation_others})
foreach(suite ${validation_own_suites})
  add_test(NAME validation_${suite} COMMAND $<TARGET_FILE:validation> --gtest_filter=${suite}.*)
  set_tests_properties(validation_${suite} PROPERTIES LABELS validation TIMEOUT 900 PROCESSORS 2)
endforeach()
# The 5000-sphere rubble pile (minutes): a DISABLED_ case of the validation binary, run only with -L long.
add_test(NAME validation_ssdem_rubble_pile_5000
         COMMAND $<TARGET_FILE:validation> --gtest_also_run_disabled_tests
                 --gtest_filter=SsdemRubblePile.DISABLED_FiveThousandSpheresSettleFromALooseCloud)
set_tests_properties(validation_ssdem_rubble_pile_5000 PROPERTIES LABELS "validation;long" TIMEOUT 5400)

# Layering: the module graph (scripts/check_modules, also run by scripts/test before the build) passes,
# and fails, naming the edge, when CMakeLists.txt is made to declare one that the documented graph lacks.
add_test(NAME layering_check_modules COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_modules)
add_test(NAME layering_check_modules_added_edge
         COMMAND sh -c "\"$0\" --add-edge tree:handoff; echo \"exit status $?\""
                 ${PROJECT_SOURCE_DIR}/scripts/check_modules)
set_tests_properties(layering_check_modules_added_edge PROPERTIES PASS_REGULAR_EXPRESSION
  "declares tree -> handoff, which the graph in docs/architecture.md does not have.*exit status 1")
# And it names an include that relies on an undeclared module: told that gravity does not declare tree, it
# lists gravity's includes of tree headers.
add_test(NAME layering_check_modules_dropped_edge
         COMMAND sh -c "\"$0\" --drop-edge gravity:tree; echo \"exit status $?\""
                 ${PROJECT_SOURCE_DIR}/scripts/check_modules)
set_tests_properties(layering_check_modules_dropped_edge PROPERTIES PASS_REGULAR_EXPRESSION
  "src/gravity/[a-z_/]+\\.[ch]pp:[0-9]+: includes gravel/tree/[a-z_]+\\.hpp, but gravity does not declare tree.*\
exit status 1")
set_tests_properties(layering_check_modules layering_check_modules_added_edge
                     layering_check_modules_dropped_edge PROPERTIES LABELS layering TIMEOUT 60)

# An include of a module the target does not declare fails to compile: two one-line sources, each built
# against gravel_tree alone (which declares particles and core, not handoff). They are outside `all`; the
# tests compile just the one object (make's <target>/fast: no dependent targets, no build-system check), so
# they need no library built and touch nothing that ctest's other tests or a build use. (Other generators
# have no /fast and build gravel_tree first: the lock keeps the two probes from building it at once.)
add_library(layering_probe_undeclared OBJECT EXCLUDE_FROM_ALL layering/undeclared_include.cpp)
add_library(layering_probe_declared OBJECT EXCLUDE_FROM_ALL layering/declared_include.cpp)
foreach(probe undeclared declared)
  target_link_libraries(layering_probe_${probe} PRIVATE gravel_tree)
  set(target layering_probe_${probe})
  if(CMAKE_GENERATOR MATCHES "Makefiles")
    string(APPEND target "/fast")
  endif()
  add_test(NAME layering_${probe}_include
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${target})
  set_tests_properties(layering_${probe}_include PROPERTIES LABELS layering TIMEOUT 120
                       RESOURCE_LOCK layering_probe_build)
endforeach()
# Passes only on the compiler's complaint about that header, not on any other failure.
set_tests_properties(layering_undeclared_include PROPERTIES
                     PASS_REGULAR_EXPRESSION "gravel/handoff/pipeline\\.hpp: No such file")

# The command line end to end: bad input, restarts, output files (bash scripts driving the gravel binary).
foreach(script errors restart output contacts_guard contact_levels contacts_ranks bench_contacts bench_reaccumulation handoff
               accuracy_handoff handoff_plot
               config_reference hard_sphere hard_sphere_pile hard_sphere_cloud analyse impact suite suite_errors
               suite_resume suite_rubble_piles)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/${script}.sh)
    continue()
  endif()
  add_test(NAME cli_${script} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${script}.sh $<TARGET_FILE:gravel>)
  set_tests_properties(cli_${script} PROPERTIES LABELS "cli" TIMEOUT 600)
endforeach()
# 10^4 steps of a settled hard-sphere pile, tens of bounces per sphere and step (about 10 minutes).
if(TEST cli_hard_sphere_pile)
  set_tests_properties(cli_hard_sphere_pile PROPERTIES LABELS "cli;long" TIMEOUT 3600)
endif()
# configs/suites/rubble_piles.toml whole: six impacts, about 9 minutes.
if(TEST cli_suite_rubble_piles)
  set_tests_properties(cli_suite_rubble_piles PROPERTIES LABELS "cli;long" TIMEOUT 1800)
endif()
# Six settling runs (default and domain.reproducible, each on 1, 2 and 4 ranks) and four half restarts.
set_tests_properties(cli_contacts_ranks PROPERTIES TIMEOUT 1200)
# Seconds each of the slowest tests takes on a 2-core CI machine (handoff_unit with the coherent
# 4e5-particle end states): ctest starts the costliest first, so that none of them is left running alone
# at the end of a clean clone's first run (later runs use the times ctest records itself).
foreach(test_cost handoff_unit:100 cli_hard_sphere_cloud:93 cli_hard_sphere:70 cli_contacts_ranks:53
                  validation_SsdemRubblePile:43 validation_TreeEnergy:40
                  ic_unit:28 cli_restart:26 validation_ColdCollapse:21 cli_accuracy_handoff:20
                  cli_handoff_plot:16 cli_suite_resume:25 cli_impact:20)
  string(REPLACE ":" ";" test_cost ${test_cost})
  list(GET test_cost 0 test)
  list(GET test_cost 1 cost)
  if(TEST ${test})
    set_tests_properties(${test} PROPERTIES COST ${cost})
  endif()
endforeach()
# The scripts that run gravel under mpirun on several ranks fill the machine (see gravel_test).
foreach(script restart output contacts_ranks bench_reaccumulation handoff handoff_plot suite suite_resume)
  if(TEST cli_${script})
    set_tests_properties(cli_${script} PROPERTIES PROCESSORS 4)
  endif()
endforeach()
