# One test executable per test file, so that a file that fails to build stops only itself.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE raygrid_cli_lib GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    RAYGRID_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RAYGRID_SHARED_SCENES="${PROJECT_SOURCE_DIR}/../shared/scenes"
    RAYGRID_BINARY="$<TARGET_FILE:raygrid_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The EXR tests write their inputs with OpenEXR's own writers and read its headers.
target_link_libraries(image_io_test PRIVATE OpenEXR::OpenEXR)

# The mesh tests convert the real meshes with assimp's own exporter.
target_link_libraries(mesh_reader_test PRIVATE assimp::assimp)

# The Embree oracle compares with Embree through the bench's own loops (cli/bench_trace.h).
target_link_libraries(embree_oracle_test PRIVATE raygrid_bench_cli)

# The start-up test asks whether the full program maps Embree, so it needs RAYGRID_HAVE_EMBREE.
target_link_libraries(lean_start_test PRIVATE raygrid_bench_cli)
