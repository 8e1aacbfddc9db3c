# vw_bench: voxwarp against OpenVDB's GridTransformer / GridResampler, side by side in one
# process (docs/performance.md). Built with everything else, but never part of the default
# ctest run:
#   cmake --build build --target bench                 # build and run the full benchmark
#   cmake -DVOXWARP_BENCH=ON ... && ctest -L bench     # the same as a ctest entry
option(VOXWARP_BENCH "Register the benchmark as a ctest entry (label bench)" OFF)

# The reference functor's mapping (tests/reference/ref_mapping.cpp) is linked, not copied.
add_executable(vw_bench vw_bench.cpp ${PROJECT_SOURCE_DIR}/tests/reference/ref_mapping.cpp)
set_target_properties(vw_bench PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                          CXX_EXTENSIONS OFF LINKER_LANGUAGE CXX)
target_include_directories(vw_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/reference
                                            ${OPENVDB_INCLUDE_DIR} ${JANSSON_INCLUDE_DIR})
# The real fog input (the Stanford bunny at 256, made by tests/data/fetch-meshes) is read
# from the source tree's mesh cache unless --bunny names another file.
target_compile_definitions(vw_bench PRIVATE
                           VW_BENCH_DATA="${PROJECT_SOURCE_DIR}/tests/data/cache")
# OpenVDB 10's headers use deprecated declarations; the rest must be warning-free.
target_compile_options(vw_bench PRIVATE -Wall -Wextra -Wno-deprecated-declarations)
if(NOT TARGET Imath::Imath)
  find_package(Imath CONFIG REQUIRED)
endif()
target_link_libraries(vw_bench PRIVATE voxwarp_core ${OPENVDB_LIBRARY} TBB::tbb Imath::Imath)
# Times the engine's finishing step (pruning / level-set rebuild) inside vw_warp_file
# without touching the engine: calls from warp.c to vw_out_grid_finish go through
# __wrap_vw_out_grid_finish in vw_bench.cpp, which calls the real one.
target_link_options(vw_bench PRIVATE "LINKER:--wrap=vw_out_grid_finish")

# Level-set finishing methods side by side (issue 12; docs/performance.md): built only on
# request, `cmake --build build --target ls_finish_compare`.
add_executable(ls_finish_compare EXCLUDE_FROM_ALL ls_finish_compare.cpp)
set_target_properties(ls_finish_compare PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                                   CXX_EXTENSIONS OFF)
target_include_directories(ls_finish_compare PRIVATE ${OPENVDB_INCLUDE_DIR})
target_compile_options(ls_finish_compare PRIVATE -Wall -Wextra -Wno-deprecated-declarations)
target_link_libraries(ls_finish_compare PRIVATE ${OPENVDB_LIBRARY} TBB::tbb Imath::Imath)

add_custom_target(bench
  COMMAND vw_bench
  DEPENDS vw_bench
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  USES_TERMINAL
  COMMENT "voxwarp benchmark (docs/performance.md)")

if(VOXWARP_BENCH)
  add_test(NAME bench.vw_bench COMMAND vw_bench)
  set_tests_properties(bench.vw_bench PROPERTIES LABELS bench TIMEOUT 3600 RUN_SERIAL TRUE)
endif()
