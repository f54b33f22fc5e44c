cmake_minimum_required(VERSION 3.18)
project(malha VERSION 0.1.0 LANGUAGES CXX)

# Malha: Terzopoulos's simplified elastically deformable surfaces with the Unicamp paper's
# fixed points, seam-correct operators and sampled-obstacle collisions.
# One target per layer, a one-way chain: topology <- solver <- io <- apps (io reads scene files
# into the solver's typed options and writes its results).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MALHA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MALHA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(MALHA_WERROR "Treat warnings as errors" OFF)
option(MALHA_SANITIZE "Build everything with AddressSanitizer and UBSan (clang or gcc)" OFF)
option(MALHA_FUZZ "Build the libFuzzer harnesses of the readers (clang; implies MALHA_SANITIZE)" OFF)
if(MALHA_FUZZ)
  set(MALHA_SANITIZE ON)
endif()
if(MALHA_SANITIZE)
  # Every target, libraries included, so a fault anywhere is caught; UBSan stops at the first.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(MALHA_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CGAL REQUIRED)  # obstacle point sets and search trees (solver/contact/obstacle.cpp only)

# Debian 12 ships SuiteSparse without CMake package files: locate the two libraries by hand.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(malha_suitesparse INTERFACE)
target_include_directories(malha_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(malha_suitesparse INTERFACE
  ${CHOLMOD_LIBRARY} ${UMFPACK_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY})

# Warnings as an interface target, so every layer builds with the same set.
add_library(malha_warnings INTERFACE)
target_compile_options(malha_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(MALHA_WERROR)
  target_compile_options(malha_warnings INTERFACE -Werror)
endif()

# ---- topology: half-edge mesh, validation, welding, grid generators and walks --------------
add_library(malha_topology
  topology/halfedge_mesh.cpp
  topology/soup_analysis.cpp
  topology/mesh_report.cpp
  topology/weld.cpp
  topology/grid.cpp
  topology/grid_walk.cpp
  topology/mesh_generators.cpp
  topology/validity.cpp)
add_library(malha::topology ALIAS malha_topology)
target_include_directories(malha_topology PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(malha_topology PUBLIC Eigen3::Eigen PRIVATE malha_warnings)

# ---- solver: discretization, terms, integrators, contact, linear algebra --------------------
add_library(malha_solver
  solver/discretization/operators.cpp
  solver/discretization/geometry.cpp
  solver/discretization/lumping.cpp
  solver/terms/block_hessian.cpp
  solver/terms/operator_products.cpp
  solver/terms/row_blocks.cpp
  solver/terms/stretch.cpp
  solver/terms/bending.cpp
  solver/terms/hinge_set.cpp
  solver/terms/hinge_bending.cpp
  solver/terms/elastic_model.cpp
  solver/terms/loads.cpp
  solver/integrators/fixed_points.cpp
  solver/integrators/dof_map.cpp
  solver/integrators/integrator.cpp
  solver/integrators/paper_scheme.cpp
  solver/integrators/incremental_potential.cpp
  solver/integrators/implicit_newton.cpp
  solver/integrators/quasi_newton.cpp
  solver/integrators/symplectic_euler.cpp
  solver/contact/rigid_motion.cpp
  solver/contact/obstacle.cpp
  solver/contact/collision.cpp
  solver/linear/linear_solver.cpp
  solver/linear/conjugate_gradients.cpp
  solver/problem.cpp
  solver/parallel.cpp
  solver/memory_limit.cpp
  solver/energy_balance.cpp
  solver/simulation.cpp)
add_library(malha::solver ALIAS malha_solver)
target_link_libraries(malha_solver PUBLIC malha::topology PRIVATE malha_suitesparse CGAL::CGAL malha_warnings)
# The kernels' threads (solver/parallel.hpp): OpenMP's persistent team and static schedules
# cost a few microseconds a loop, which a 0.1 ms kernel can afford; results do not depend on
# the thread count (solver/terms/row_blocks.hpp).
option(MALHA_OPENMP "Run the solver's kernels on every core (OpenMP)" ON)
if(MALHA_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(malha_solver PUBLIC OpenMP::OpenMP_CXX)
endif()

# ---- io: OFF/OBJ meshes, scene files into the solver's options -----------------------------
add_library(malha_io
  io/mesh_io.cpp
  io/vtk_io.cpp
  io/mesh_layout.cpp
  io/scene.cpp)
add_library(malha::io ALIAS malha_io)
target_link_libraries(malha_io PUBLIC malha::topology malha::solver PRIVATE nlohmann_json::nlohmann_json malha_warnings)

# ---- apps ---------------------------------------------------------------------------------
add_executable(malha
  apps/malha/main.cpp
  apps/malha/inspect_command.cpp
  apps/malha/simulate_command.cpp
  apps/malha/run_directory.cpp
  apps/malha/paraview_output.cpp
  apps/malha/progress.cpp
  apps/malha/csv_log.cpp
  apps/malha/view_command.cpp
  apps/malha/sweep.cpp
  apps/malha/sweep_command.cpp
  apps/malha/generate_command.cpp
  apps/malha/checkpoint.cpp)
target_link_libraries(malha PRIVATE malha::io malha::solver nlohmann_json::nlohmann_json CLI11::CLI11 malha_warnings)
# The viewer page's template, compiled in (apps/malha/viewer.html).
file(READ ${PROJECT_SOURCE_DIR}/apps/malha/viewer.html MALHA_VIEWER_HTML)
configure_file(${PROJECT_SOURCE_DIR}/apps/malha/viewer_html.hpp.in ${PROJECT_BINARY_DIR}/generated/viewer_html.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/malha/viewer.html)
# The sweep's chart script, compiled in the same way (apps/malha/sweep_charts.py).
file(READ ${PROJECT_SOURCE_DIR}/apps/malha/sweep_charts.py MALHA_SWEEP_CHARTS_PY)
configure_file(${PROJECT_SOURCE_DIR}/apps/malha/sweep_charts_py.hpp.in ${PROJECT_BINARY_DIR}/generated/sweep_charts_py.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/malha/sweep_charts.py)
target_include_directories(malha PRIVATE ${PROJECT_BINARY_DIR}/generated)

if(MALHA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_mesh_build apps/bench/bench_mesh_build.cpp)
  target_link_libraries(bench_mesh_build PRIVATE malha::io malha::solver malha::topology CGAL::CGAL
    benchmark::benchmark)
  add_executable(bench_mesh_step apps/bench/bench_mesh_step.cpp)
  target_link_libraries(bench_mesh_step PRIVATE malha::solver benchmark::benchmark)
  add_executable(bench_kernels apps/bench/bench_kernels.cpp)
  target_link_libraries(bench_kernels PRIVATE malha::solver malha::topology benchmark::benchmark)
  add_executable(bench_step apps/bench/bench_step.cpp)
  target_link_libraries(bench_step PRIVATE malha::solver benchmark::benchmark)
  add_executable(bench_collision apps/bench/bench_collision.cpp)
  target_link_libraries(bench_collision PRIVATE malha::solver benchmark::benchmark)
  add_executable(bench_accuracy apps/bench/bench_accuracy.cpp)
  target_link_libraries(bench_accuracy PRIVATE malha::io malha::solver)
  add_executable(bench_stability apps/bench/bench_stability.cpp)
  target_link_libraries(bench_stability PRIVATE malha::solver)
endif()

if(MALHA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(MALHA_FUZZ)
  foreach(reader off obj scene)
    add_executable(fuzz_${reader} tests/fuzz/fuzz_${reader}.cpp)
    target_link_libraries(fuzz_${reader} PRIVATE malha::io malha::solver malha::topology)
    target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
