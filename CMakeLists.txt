cmake_minimum_required(VERSION 3.25)
project(raygrid VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RAYGRID_VIEWER "Build the SDL2 viewer (raygrid view)" ON)
option(RAYGRID_EMBREE "Use Embree 3 as an oracle and benchmark peer when it is installed" ON)
option(RAYGRID_MPI "Render one image across MPI ranks (mpirun) when Open MPI is installed" ON)
option(RAYGRID_TESTS "Build the tests" ON)
option(RAYGRID_TSAN "Build with ThreadSanitizer" OFF)
# OFF builds the World and grid serially (src/serial_tbb): ThreadSanitizer cannot see inside the
# uninstrumented oneTBB, whose hand-offs it reports as races.
option(RAYGRID_TBB "Build the World and grid in parallel with oneTBB" ON)
option(RAYGRID_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, with -fsanitize=fuzzer-no-link)" OFF)

add_compile_options(-Wall -Wextra)
# CI builds with warnings as errors (tools/setup.sh under CI=true), so none can land.
option(RAYGRID_WERROR "Treat compiler warnings as errors" OFF)
if(RAYGRID_WERROR)
  add_compile_options(-Werror)
endif()
if(RAYGRID_TSAN)
  add_compile_options(-fsanitize=thread -g)
  add_link_options(-fsanitize=thread)
endif()

find_package(PkgConfig REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
if(RAYGRID_TBB)
  find_package(TBB REQUIRED)
endif()
find_package(tinyobjloader CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(assimp CONFIG REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

if(RAYGRID_VIEWER)
  find_package(SDL2 CONFIG)
  if(NOT SDL2_FOUND)
    message(WARNING "SDL2 not found: 'raygrid view' is turned off")
    set(RAYGRID_VIEWER OFF)
  endif()
endif()
if(RAYGRID_EMBREE)
  find_package(embree 3 CONFIG QUIET)
  if(NOT embree_FOUND)
    message(STATUS "Embree 3 not found: the Embree oracle and bench peer are turned off")
    set(RAYGRID_EMBREE OFF)
  endif()
endif()
if(RAYGRID_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "MPI not found: 'raygrid render' under mpirun is turned off")
    set(RAYGRID_MPI OFF)
  endif()
endif()

add_subdirectory(src/raygrid)

# Two executables side by side. raygrid-full has every subcommand and links the viewer (SDL2 and
# its ~40 libraries), MPI and Embree. raygrid, the one to run, links none of them: it does render,
# info, --version and --help itself, and execs raygrid-full with the same arguments for view, bench
# and launches of several ranks (docs/architecture.md), so that it starts in under half the time.
add_executable(raygrid_full src/raygrid/cli/full_main.cpp src/raygrid/cli/commands.cpp)
set_target_properties(raygrid_full PROPERTIES OUTPUT_NAME raygrid-full RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(raygrid_full PRIVATE raygrid_cli_lib raygrid_bench_cli)
target_compile_definitions(raygrid_full PRIVATE RAYGRID_VERSION="${PROJECT_VERSION}")

add_executable(raygrid_cli src/raygrid/cli/main.cpp src/raygrid/cli/commands.cpp src/raygrid/cli/delegated_commands.cpp
                           src/raygrid/cli/full_program.cpp)
set_target_properties(raygrid_cli PROPERTIES OUTPUT_NAME raygrid RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(raygrid_cli PRIVATE raygrid_cli_core raygrid_distributed_local)
target_compile_definitions(raygrid_cli PRIVATE RAYGRID_VERSION="${PROJECT_VERSION}"
                                               RAYGRID_FULL_PROGRAM="$<TARGET_FILE_NAME:raygrid_full>")
# Building raygrid builds what it runs.
add_dependencies(raygrid_cli raygrid_full)

if(RAYGRID_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
if(RAYGRID_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
