# Soak test (tests/soak/soak.sh, docs/reliability.md): hundreds of random feature warps of
# one file, default mode against --exact, a sample under valgrind, signals at random
# moments. Not in the default run: registered DISABLED (label soak) unless -DVOXWARP_SOAK=ON;
# `cmake --build B --target soak` runs it directly in any configuration.
option(VOXWARP_SOAK "Enable the soak test in ctest (long: minutes to an hour)" OFF)
set(soak_env "VOXWARP=$<TARGET_FILE:voxwarp>;VW_REF=$<TARGET_FILE:vw_ref>;VW_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/scratch")
add_test(NAME soak.random_features COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh)
set_tests_properties(soak.random_features PROPERTIES LABELS soak TIMEOUT 14400 ENVIRONMENT "${soak_env}")
if(NOT VOXWARP_SOAK)
  set_tests_properties(soak.random_features PROPERTIES DISABLED TRUE)
endif()
add_custom_target(soak
  COMMAND ${CMAKE_COMMAND} -E env VOXWARP=$<TARGET_FILE:voxwarp> VW_REF=$<TARGET_FILE:vw_ref>
          VW_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/scratch bash ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh
  DEPENDS voxwarp vw_ref
  USES_TERMINAL
  COMMENT "soak: random feature warps, --exact checks, valgrind, signals")
