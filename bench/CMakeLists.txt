file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE raygrid_cli_lib)
  target_compile_definitions(${name} PRIVATE RAYGRID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The packet bench times Embree's 8- and 16-ray calls beside raygrid's, and the build's peer
# Embree's rtcCommitScene on the same primitives, where Embree is built in.
if(TARGET raygrid_embree_peer)
  target_link_libraries(packet_bench PRIVATE raygrid_embree_peer)
  target_link_libraries(build_peer_bench PRIVATE raygrid_embree_peer)
endif()

# The floor bench checks its own flat grid against its read pass (a mismatch exits 1).
add_test(NAME bench.build_floor_smoke COMMAND build_floor_bench --repeat 1 ${PROJECT_SOURCE_DIR}/scenes/default.ray)
# The ray-kind bench traces shadow rays of the default scene, and refuses a kind it does not know.
add_test(NAME bench.ray_kind_smoke COMMAND ray_kind_bench ${PROJECT_SOURCE_DIR}/scenes/default.ray shadow --res 16 --repeat 1)
add_test(NAME bench.ray_kind_refuses_unknown_kind COMMAND ray_kind_bench ${PROJECT_SOURCE_DIR}/scenes/default.ray sideways)
set_tests_properties(bench.ray_kind_refuses_unknown_kind PROPERTIES PASS_REGULAR_EXPRESSION
                     "ray_kind_bench: the ray kind is primary, shadow or secondary, not 'sideways'")
# The peer bench exits 1 when Embree refuses the scene or the commit fails.
add_test(NAME bench.build_peer_smoke COMMAND build_peer_bench --repeat 1 --breakdown ${PROJECT_SOURCE_DIR}/scenes/default.ray)
