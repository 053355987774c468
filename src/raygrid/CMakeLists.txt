# One library for all rendering; each layer folder adds its own sources by glob so that a new
# file needs no edit here.
set(RAYGRID_LAYERS math scene geometry accel accel/grid render io)
set(RAYGRID_SOURCES)
foreach(layer ${RAYGRID_LAYERS})
  file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  list(APPEND RAYGRID_SOURCES ${layer_sources})
endforeach()

add_library(raygrid STATIC ${RAYGRID_SOURCES})
# The AVX quad test: this file alone is compiled for AVX, and called only where the processor has
# it, so the binary still runs on any x86-64. No FMA contraction: it must round as the SSE2 test.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/geometry/triangle_avx.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx;-ffp-contract=off")
  # The frustum packet kernel alike, for AVX-512.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/accel/grid/walk_frustum.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-ffp-contract=off")
  # The lane forms of the round sphere and plane tests, of camera rays and of light sampling (with
  # 64-bit multiplications for the random numbers): they must round as the scalar ones.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/geometry/shape_lanes.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/render/camera_lanes.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/render/light_lanes.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-ffp-contract=off")
endif()
target_include_directories(raygrid PUBLIC ${PROJECT_SOURCE_DIR}/src)
if(RAYGRID_TBB)
  target_link_libraries(raygrid PUBLIC TBB::tbb)
else()
  target_include_directories(raygrid BEFORE PUBLIC ${PROJECT_SOURCE_DIR}/src/serial_tbb)
endif()
target_link_libraries(raygrid PUBLIC fmt::fmt Threads::Threads
                      PRIVATE PkgConfig::STB PkgConfig::LZMA PNG::PNG tinyobjloader::tinyobjloader OpenEXR::OpenEXR assimp::assimp)

# The Embree peer (peer/): Embree 3 holding a World's geometry, which `raygrid bench` times raygrid
# against and the oracle tests compare with. Only they link it: the core library knows no Embree.
if(RAYGRID_EMBREE)
  file(GLOB peer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/peer/*.cpp)
  add_library(raygrid_embree_peer STATIC ${peer_sources})
  target_link_libraries(raygrid_embree_peer PUBLIC raygrid embree)
  target_compile_definitions(raygrid_embree_peer PUBLIC RAYGRID_HAVE_EMBREE=1)
endif()

# The viewer is optional: a headless build leaves it out and 'raygrid view' says so.
if(RAYGRID_VIEWER)
  file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*.cpp)
endif()
if(RAYGRID_VIEWER AND viewer_sources)
  add_library(raygrid_viewer STATIC ${viewer_sources})
  target_link_libraries(raygrid_viewer PUBLIC raygrid SDL2::SDL2)
  target_compile_definitions(raygrid_viewer PUBLIC RAYGRID_HAVE_VIEWER=1)
endif()

# One image across MPI ranks: only raygrid_distributed's *_mpi.cpp see MPI; without it, a launch of
# several ranks is refused with a message. raygrid_distributed_local is always the one without MPI,
# for the lean raygrid executable, which hands launches of several ranks to raygrid-full.
file(GLOB distributed_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/distributed/*.cpp)
set(distributed_mpi_sources ${distributed_sources})
list(FILTER distributed_mpi_sources INCLUDE REGEX ".*_mpi\\.cpp$")
list(FILTER distributed_mpi_sources EXCLUDE REGEX ".*_without_mpi\\.cpp$")
list(FILTER distributed_sources EXCLUDE REGEX ".*_mpi\\.cpp$")
add_library(raygrid_distributed_common OBJECT ${distributed_sources})
target_link_libraries(raygrid_distributed_common PUBLIC raygrid)
add_library(raygrid_distributed_local STATIC $<TARGET_OBJECTS:raygrid_distributed_common>
                                             ${CMAKE_CURRENT_SOURCE_DIR}/distributed/rank_group_without_mpi.cpp)
target_link_libraries(raygrid_distributed_local PUBLIC raygrid)
# What RankGroup::builtIn() says there: whether raygrid-full has MPI (render --help tells).
if(RAYGRID_MPI)
  target_compile_definitions(raygrid_distributed_local PRIVATE RAYGRID_BUILD_HAS_MPI=true)
else()
  target_compile_definitions(raygrid_distributed_local PRIVATE RAYGRID_BUILD_HAS_MPI=false)
endif()
if(RAYGRID_MPI)
  add_library(raygrid_distributed STATIC $<TARGET_OBJECTS:raygrid_distributed_common> ${distributed_mpi_sources})
  target_link_libraries(raygrid_distributed PUBLIC raygrid PRIVATE MPI::MPI_CXX)
  target_compile_definitions(raygrid_distributed PUBLIC RAYGRID_HAVE_MPI=1 RAYGRID_MPIEXEC="${MPIEXEC_EXECUTABLE}")
else()
  add_library(raygrid_distributed ALIAS raygrid_distributed_local)
endif()

# The subcommands and what they share, in three parts by what they link: raygrid_cli_core (render,
# info and the shared options; it leaves the rank group to the executable, which picks
# raygrid_distributed or raygrid_distributed_local), raygrid_cli_lib (adds view, the viewer and
# MPI) and raygrid_bench_cli (adds bench and the Embree peer). main.cpp, commands.cpp (runCli,
# which registers every subcommand) and the rest make the executables (../../CMakeLists.txt).
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
set(bench_cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_command.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_trace.cpp)
set(view_cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/view_command.cpp)
list(REMOVE_ITEM cli_sources ${bench_cli_sources} ${view_cli_sources})
foreach(entry main full_main commands delegated_commands full_program)
  list(REMOVE_ITEM cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/${entry}.cpp)
endforeach()
add_library(raygrid_cli_core STATIC ${cli_sources})
target_link_libraries(raygrid_cli_core PUBLIC raygrid CLI11::CLI11)
add_library(raygrid_cli_lib STATIC ${view_cli_sources})
target_link_libraries(raygrid_cli_lib PUBLIC raygrid_cli_core raygrid_distributed)
if(TARGET raygrid_viewer)
  target_link_libraries(raygrid_cli_lib PUBLIC raygrid_viewer)
endif()
add_library(raygrid_bench_cli STATIC ${bench_cli_sources})
target_link_libraries(raygrid_bench_cli PUBLIC raygrid_cli_lib)
if(TARGET raygrid_embree_peer)
  target_link_libraries(raygrid_bench_cli PUBLIC raygrid_embree_peer)
endif()
