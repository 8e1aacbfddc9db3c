# End-to-end tests of the voxwarp command, checked against OpenVDB's own resamplers
# (tests/reference/vw_ref) and analytic expectations. Each script gets the tools in its
# environment and a scratch folder of its own.
file(GLOB E2E_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.sh)
foreach(script ${E2E_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME e2e.${name} COMMAND bash ${script})
  set_tests_properties(e2e.${name} PROPERTIES
    LABELS e2e
    TIMEOUT 600
    SKIP_RETURN_CODE 77
    ENVIRONMENT "VOXWARP=$<TARGET_FILE:voxwarp>;VW_REF=$<TARGET_FILE:vw_ref>;VW_SRC=${PROJECT_SOURCE_DIR};VW_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/${name}")
endforeach()
# test_threads measures the CPU time a second thread gets; a test on the other core takes
# it (under ctest -j2 the renormalizing warp's second thread got 50 ms against its usual
# 80-140 ms, below the check's 53), so it runs alone.
set_tests_properties(e2e.test_threads PROPERTIES RUN_SERIAL TRUE)
