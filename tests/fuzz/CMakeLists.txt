# Robustness (docs/reliability.md):
#   - vw_fault_make: a helper that writes small and odd .vdb files (every compression, empty
#     grids, NaN/inf values, huge tiles, frustum transforms) for the fault tests and the
#     fuzz seed corpus; built in every configuration (tests/e2e/test_faults.sh uses it).
#   - fuzz.regressions: replays every input the fuzzers ever crashed on (regressions/) and
#     the seed corpora through the ordinary voxwarp command; in the default run.
#   - with -DVOXWARP_FUZZ=ON and clang for C and C++ (CC=clang CXX=clang++): the libFuzzer
#     targets fuzz_scene and fuzz_vdb, and `cmake --build B --target fuzz`, which runs each
#     for VOXWARP_FUZZ_SECONDS seconds on a working copy of its seed corpus.
if(NOT TARGET Imath::Imath)
  find_package(Imath CONFIG REQUIRED)
endif()
add_executable(vw_fault_make vw_fault_make.cpp)
target_include_directories(vw_fault_make PRIVATE ${OPENVDB_INCLUDE_DIR})
target_compile_options(vw_fault_make PRIVATE -Wno-deprecated-declarations)
target_link_libraries(vw_fault_make PRIVATE ${OPENVDB_LIBRARY} TBB::tbb Imath::Imath)

add_test(NAME fuzz.regressions COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay.sh)
set_tests_properties(fuzz.regressions PROPERTIES
  LABELS fuzz
  TIMEOUT 900
  ENVIRONMENT "VOXWARP=$<TARGET_FILE:voxwarp>;VW_FAULT_MAKE=$<TARGET_FILE:vw_fault_make>;VW_SRC=${PROJECT_SOURCE_DIR};VW_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/regressions")

if(NOT VOXWARP_FUZZ)
  return()
endif()
if(NOT (CMAKE_C_COMPILER_ID MATCHES "Clang" AND CMAKE_CXX_COMPILER_ID MATCHES "Clang"))
  message(WARNING "VOXWARP_FUZZ needs clang for C and C++ (configure with CC=clang CXX=clang++); "
                  "the fuzz targets are not built")
  return()
endif()

# Coverage instrumentation and ASan + UBSan for the engine's own code (C and the C++ volume
# layer); OpenVDB, TBB and jansson are the system's, not instrumented. Everything that links
# the engine (voxwarp, the unit tests) then needs the sanitizer runtimes too.
set(VW_FUZZ_COMPILE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
foreach(layer ${VW_LAYERS})
  target_compile_options(${layer} PRIVATE ${VW_FUZZ_COMPILE})
endforeach()
target_compile_options(vw_volume PRIVATE
                       -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/ubsan_ignore.txt)
# The per-voxel loops (the warp's block and leaf loops, sampling, tree lookups, the lattice
# of mapped positions, the NanoVDB conversion of a tree that OpenVDB already read) keep
# their edge counters and ASan/UBSan but lose comparison tracing: it cost about half of a
# valid input's time (a callback per index and float comparison per voxel), and the
# fuzzer cannot steer voxel values through those comparisons anyway.
# The same for the C++ volume layer except the validator (the code a malformed file must
# get through, whose length and flag comparisons the fuzzer does steer): its sources are
# mostly OpenVDB's and NanoVDB's templates over every entry of a 32^3 upper node (reading,
# the NanoVDB conversion, statistics), and an inline template keeps whichever TU's copy the
# linker sees first, so cmp tracing off in vw_nano.cpp alone did not take it out of them.
file(GLOB vw_volume_cxx ${PROJECT_SOURCE_DIR}/volume/*.cpp)
list(REMOVE_ITEM vw_volume_cxx ${PROJECT_SOURCE_DIR}/volume/vw_validate.cpp)
set_source_files_properties(
  ${PROJECT_SOURCE_DIR}/src/engine/warp.c ${PROJECT_SOURCE_DIR}/src/core/sampler.c
  ${PROJECT_SOURCE_DIR}/src/core/nano_reader.c ${PROJECT_SOURCE_DIR}/src/engine/adaptive.c
  ${PROJECT_SOURCE_DIR}/src/engine/piece_fill.c
  ${vw_volume_cxx}
  DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
target_link_options(voxwarp_core INTERFACE -fsanitize=address,undefined)
target_link_options(voxwarp_shared PRIVATE -fsanitize=address,undefined)
target_link_options(voxwarp PRIVATE -fsanitize=address,undefined)

set(VOXWARP_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs under the fuzz target")
# Open bugs the harnesses tolerate so that a run looks past them (fuzz_scene.c,
# docs/reliability.md "Open bugs"); empty it once they are fixed.
set(VOXWARP_FUZZ_KNOWN "" CACHE STRING "VW_FUZZ_KNOWN for the fuzz harnesses")
set(fuzz_runs ${CMAKE_CURRENT_BINARY_DIR}/runs)
file(MAKE_DIRECTORY ${fuzz_runs})
foreach(name fuzz_scene fuzz_vdb)
  add_executable(${name} ${name}.c fuzz_serial.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE voxwarp_core)
  set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
endforeach()

# Each kept crash input, once through its harness (libFuzzer runs the files given, no fuzzing).
foreach(kind scene vdb)
  add_test(NAME fuzz.harness_${kind}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_harness.sh $<TARGET_FILE:fuzz_${kind}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${kind})
  set_tests_properties(fuzz.harness_${kind} PROPERTIES LABELS fuzz TIMEOUT 600
                       ENVIRONMENT "VW_FUZZ_KNOWN=${VOXWARP_FUZZ_KNOWN}")
endforeach()

# cmake --build B --target fuzz: new corpus entries go to B/tests/fuzz/runs/corpus_*, crashes
# to B/tests/fuzz/runs/artifacts (copy the ones worth keeping to regressions/).
add_custom_target(fuzz
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fuzz_runs}/corpus_scene ${fuzz_runs}/corpus_vdb
          ${fuzz_runs}/artifacts
  COMMAND ${CMAKE_COMMAND} -E env VW_FUZZ_KNOWN=${VOXWARP_FUZZ_KNOWN}
          $<TARGET_FILE:fuzz_scene> -max_total_time=${VOXWARP_FUZZ_SECONDS} -timeout=20
          -max_len=4096 -dict=${CMAKE_CURRENT_SOURCE_DIR}/scene.dict -print_final_stats=1
          -artifact_prefix=${fuzz_runs}/artifacts/scene-
          ${fuzz_runs}/corpus_scene ${CMAKE_CURRENT_SOURCE_DIR}/corpus_scene
  COMMAND ${CMAKE_COMMAND} -E env VW_FUZZ_KNOWN=${VOXWARP_FUZZ_KNOWN}
          $<TARGET_FILE:fuzz_vdb> -max_total_time=${VOXWARP_FUZZ_SECONDS} -timeout=30
          -max_len=24576 -rss_limit_mb=3072 -print_final_stats=1
          -artifact_prefix=${fuzz_runs}/artifacts/vdb-
          ${fuzz_runs}/corpus_vdb ${CMAKE_CURRENT_SOURCE_DIR}/corpus_vdb
  DEPENDS fuzz_scene fuzz_vdb
  WORKING_DIRECTORY ${fuzz_runs}
  USES_TERMINAL
  COMMENT "libFuzzer: fuzz_scene and fuzz_vdb, ${VOXWARP_FUZZ_SECONDS} s each")
