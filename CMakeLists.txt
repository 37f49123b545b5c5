cmake_minimum_required(VERSION 3.20)
project(gearpi VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GP_WERROR "Treat warnings as errors (CI)" OFF)
option(GP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GP_NATIVE "Optimise for the build machine (-march=native)" ON)

add_compile_options(-Wall -Wextra)
if(GP_WERROR)
  add_compile_options(-Werror)
endif()
if(GP_NATIVE)
  add_compile_options(-march=native)
endif()
if(GP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L GP_VERSION="${PROJECT_VERSION}")

find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
find_package(OpenMP REQUIRED COMPONENTS C)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
# ARPACK (arpack-ng): the Arnoldi solver of the periodic steady state (src/pi/steady/steady.c)
find_library(ARPACK_LIBRARY NAMES arpack REQUIRED)
# MPI (OpenMPI) for `gearpi sweep` across processes: optional (GP_MPI=AUTO finds it if present)
set(GP_MPI AUTO CACHE STRING "Build the MPI sweep driver: AUTO, ON or OFF")
if(NOT GP_MPI STREQUAL "OFF")
  if(GP_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS C)
  else()
    find_package(MPI QUIET COMPONENTS C)
  endif()
endif()

# The library, in layers (scripts/check_layers.sh: no #include and no call points up one):
#   numerics  core < ode < model < det, pi, mc < case < sweep: libm, OpenMP, ARPACK only
#   io        case files (libinih), HDF5, CSV, checkpoints: over numerics
#   plot      gnuplot scripts and runs: over io
# Each layer is an OBJECT library whose target_link_libraries name the layer below and the
# outside libraries it uses, so that this graph is the dependency graph. The layers are
# compiled once, position-independent and with hidden symbols (include/gearpi/export.h
# makes the public headers' declarations visible), and combined into the two products:
# libgearpi.a (target gearpi_lib: the program, the tests and the benches link it) and
# libgearpi.so (gearpi_shared: exports the public gp_ API only).
file(GLOB GP_NUMERICS_SOURCES CONFIGURE_DEPENDS
  src/core/*.c src/ode/*.c src/model/*.c src/det/*.c src/pi/*/*.c src/mc/*.c src/nd/*.c
  src/case/*.c src/sweep/*.c)
file(GLOB GP_IO_SOURCES CONFIGURE_DEPENDS src/io/*.c)
file(GLOB GP_PLOT_SOURCES CONFIGURE_DEPENDS src/plot/*.c)
add_library(gp_numerics OBJECT ${GP_NUMERICS_SOURCES})
target_link_libraries(gp_numerics PUBLIC OpenMP::OpenMP_C ${ARPACK_LIBRARY} m)
add_library(gp_io OBJECT ${GP_IO_SOURCES})
target_link_libraries(gp_io PUBLIC gp_numerics PkgConfig::INIH PkgConfig::HDF5)
add_library(gp_plot OBJECT ${GP_PLOT_SOURCES})
target_link_libraries(gp_plot PUBLIC gp_io)
set(GP_LAYERS gp_numerics gp_io gp_plot)
foreach(layer ${GP_LAYERS})
  target_include_directories(${layer} PUBLIC include PRIVATE src ${RANDOM123_INCLUDE_DIR})
  set_target_properties(${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON
    C_VISIBILITY_PRESET hidden)
  # calls between public functions stay direct (and inlinable) inside the library
  target_compile_options(${layer} PRIVATE -fno-semantic-interposition)
endforeach()

# the layers' object files, for the check of their calls (tests/cli_layers.sh)
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/layer_objects.txt CONTENT
  "$<JOIN:$<TARGET_OBJECTS:gp_numerics>;$<TARGET_OBJECTS:gp_io>;$<TARGET_OBJECTS:gp_plot>,\n>\n")

add_library(gearpi_lib STATIC)
target_link_libraries(gearpi_lib PUBLIC ${GP_LAYERS})
add_library(gearpi_shared SHARED)
target_link_libraries(gearpi_shared PRIVATE ${GP_LAYERS})
target_link_options(gearpi_shared PRIVATE -Wl,--version-script=${CMAKE_SOURCE_DIR}/cmake/gearpi.map)
if(GP_SANITIZE OR GP_FUZZ)
  # the sanitizer builds test the code, not the products: no shared library unless asked
  # (make gearpi_shared), no install rules, no manual pages
  set_target_properties(gearpi_shared PROPERTIES EXCLUDE_FROM_ALL ON)
else() # (clang leaves a shared library's sanitizer calls open)
  target_link_options(gearpi_shared PRIVATE -Wl,--no-undefined)
endif()
set_property(TARGET gearpi_shared APPEND PROPERTY LINK_DEPENDS ${CMAKE_SOURCE_DIR}/cmake/gearpi.map)
set_target_properties(gearpi_lib gearpi_shared PROPERTIES OUTPUT_NAME gearpi)
set_target_properties(gearpi_shared PROPERTIES VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})

file(GLOB GP_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.c)
add_executable(gearpi ${GP_CLI_SOURCES})
target_include_directories(gearpi PRIVATE src)
target_link_libraries(gearpi PRIVATE gearpi_lib)
if(MPI_C_FOUND)
  target_compile_definitions(gearpi PRIVATE GP_HAVE_MPI=1)
  target_link_libraries(gearpi PRIVATE MPI::MPI_C)
  message(STATUS "gearpi: MPI sweeps enabled (${MPI_C_LIBRARY_VERSION_STRING})")
else()
  message(STATUS "gearpi: MPI not found or GP_MPI=OFF: sweeps run in one process")
endif()

# cmake --install: headers, both libraries, gearpi.pc, the program, manual pages
if(NOT GP_SANITIZE AND NOT GP_FUZZ)
  include(cmake/install.cmake)
endif()

# Tests: every tests/test_*.c is one executable and one ctest test;
# every tests/cli_*.sh is a shell test that gets the program as $GEARPI.
enable_testing()
# ctest labels: every test is quick or slow (slow: about 10 s or more in the optimised build
# on a loaded 2-core machine); asan marks the tests that make check runs again under
# AddressSanitizer + UndefinedBehaviorSanitizer (ctest -L asan): the fast unit tests, the
# case, export, compare, steady, sweep and reliability commands, and cli_robust (garbage
# input). A new test is quick and not under ASan until listed here.
set(GP_TESTS_SLOW cli_accuracy cli_checkpoint cli_checkpoint_reliability cli_plot
  cli_reliability cli_reliability_mc cli_reproduce_quick cli_robust cli_steady
  cli_steady_resume cli_sweep cli_sweep_mpi cli_wall_rest test_closure
  test_degenerate_normalized test_quasi_stationary test_rattle_first_impact
  test_reliability_mc test_spline_contact test_spline_duffing test_spline_restitution
  test_spline_wall_layer test_steady_tail test_wall_absorbed test_nd_c7 test_excitation_mc
  test_nd_ou test_nd_steady test_nd_additive)
set(GP_TESTS_ASAN test_bspline test_case test_case_examples test_closed_form test_compare
  test_det test_fit test_flow test_flow_closed test_grid test_h5 test_h5_sample test_mc_flow
  test_mc_normal test_ode test_physical test_pi_linear test_pi_operator test_pi_regions
  test_regress_h5 test_reliability test_spline_hermite test_spline_kernels test_steady
  test_steady_tail test_sweep cli_case_errors cli_compare cli_export cli_reliability
  cli_robust cli_steady cli_steady_resume cli_sweep test_case_keys test_model_plugin
  test_toy_scheme test_zero_one test_mc_se cli_casefile_keys test_units test_noisy_lyapunov
  cli_excitation cli_nd_plot test_train_physical test_det_nd test_nd_compare
  test_nd_steady_resume)
function(gp_test_labels name)
  set(labels quick)
  if(name IN_LIST GP_TESTS_SLOW)
    set(labels slow)
  endif()
  if(name IN_LIST GP_TESTS_ASAN)
    list(APPEND labels asan)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}")
endfunction()
file(GLOB GP_TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.c)
foreach(src ${GP_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} tests/testutil.c)
  target_include_directories(${name} PRIVATE src tests ${RANDOM123_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE gearpi_lib)
  target_compile_definitions(${name} PRIVATE GP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # passive OpenMP waiting, as gearpi itself chooses (src/cli/main.c): spinning threads
  # slow a loaded machine's test run several-fold
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=passive")
  gp_test_labels(${name})
endforeach()
# A model as a plug-in: the toy of tests/toy/toy_model.c compiled in by its own file and one
# registry line (tests/toy/toy_models.def): the registry (src/model/registry.c) built with that
# list, linked ahead of the library's.
add_executable(test_model_plugin tests/toy/test_model_plugin.c tests/toy/toy_model.c src/model/registry.c
  tests/testutil.c)
target_include_directories(test_model_plugin PRIVATE src tests)
target_compile_definitions(test_model_plugin PRIVATE GP_MODEL_LIST="toy/toy_models.def")
target_link_libraries(test_model_plugin PRIVATE gearpi_lib)
add_test(NAME test_model_plugin COMMAND test_model_plugin)
gp_test_labels(test_model_plugin)
# A scheme is one file and one line of the registry's list: tests/toy adds a toy scheme
# by its own file and a list that is the standard one plus one line, compiled into the
# registry (src/pi/engine/schemes.c, whose object then takes the place of the library's).
add_executable(test_toy_scheme tests/toy/test_toy_scheme.c tests/toy/toy_scheme.c
  src/pi/engine/schemes.c tests/testutil.c)
target_include_directories(test_toy_scheme PRIVATE src tests ${RANDOM123_INCLUDE_DIR})
target_link_libraries(test_toy_scheme PRIVATE gearpi_lib)
target_compile_definitions(test_toy_scheme PRIVATE GP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GP_SCHEME_LIST="toy/scheme_list.h")
add_test(NAME test_toy_scheme COMMAND test_toy_scheme)
set_tests_properties(test_toy_scheme PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=passive")
gp_test_labels(test_toy_scheme)
file(GLOB GP_CLI_TESTS CONFIGURE_DEPENDS tests/cli_*.sh)
foreach(script ${GP_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${script})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "GEARPI=$<TARGET_FILE:gearpi>;GP_SOURCE_DIR=${CMAKE_SOURCE_DIR};GP_BUILD_DIR=${CMAKE_BINARY_DIR}")
  gp_test_labels(${name})
endforeach()

# The Python package (python/CMakeLists.txt): when python3-dev and numpy are there, unless
# GP_PYTHON=OFF; never in the sanitizer and fuzzing builds.
option(GP_PYTHON "Build the Python package gearpi (skipped without python3-dev, numpy)" ON)
if(GP_PYTHON AND NOT GP_SANITIZE AND NOT GP_FUZZ)
  add_subdirectory(python)
endif()

# Benchmarks: bench/bench_*.c, built on request (make bench), never run as tests; the
# naive baseline bench/naive_*.c is linked into each.
file(GLOB GP_BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.c)
file(GLOB GP_BENCH_NAIVE CONFIGURE_DEPENDS bench/naive_*.c)
foreach(src ${GP_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${src} ${GP_BENCH_NAIVE})
  target_include_directories(${name} PRIVATE src ${RANDOM123_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE gearpi_lib)
  target_compile_definitions(${name} PRIVATE GP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  list(APPEND GP_BENCHES ${name})
endforeach()
if(GP_BENCHES)
  add_custom_target(benches DEPENDS ${GP_BENCHES})
endif()

# --- fuzzing (robust) ---
# libFuzzer targets fuzz/fuzz_*.c and the seed builder fuzz/make_seeds.c (make fuzz,
# scripts/fuzz.sh). Needs clang: CC=clang cmake -DGP_FUZZ=ON. The library is built with
# coverage for the fuzzer and with AddressSanitizer + UndefinedBehaviorSanitizer.
option(GP_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(GP_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GP_FUZZ needs clang (configure with CC=clang)")
  endif()
  set(GP_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  foreach(layer ${GP_LAYERS})
    target_compile_options(${layer} PUBLIC -fsanitize=fuzzer-no-link ${GP_FUZZ_SAN} -g)
  endforeach()
  target_link_options(gearpi_lib INTERFACE ${GP_FUZZ_SAN})
  foreach(name fuzz_case fuzz_h5)
    add_executable(${name} fuzz/${name}.c)
    target_include_directories(${name} PRIVATE src)
    target_link_libraries(${name} PRIVATE gearpi_lib)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_compile_options(${name} PRIVATE -Werror)
  endforeach()
  add_executable(make_seeds fuzz/make_seeds.c)
  target_link_libraries(make_seeds PRIVATE gearpi_lib)
  target_compile_options(make_seeds PRIVATE -Werror)
  add_custom_target(fuzzers DEPENDS fuzz_case fuzz_h5 make_seeds)
endif()
# --- end fuzzing (robust) ---
