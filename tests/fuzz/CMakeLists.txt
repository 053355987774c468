# libFuzzer targets (RAYGRID_FUZZ, clang only): one per reader and per texture decoder, each with a
# seed corpus in corpus/<name>/. tools/fuzz.sh runs them.
foreach(name ray_reader nff_reader obj_reader pnm_decoder pfm_decoder exr_decoder stb_image_decoder)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE raygrid)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
