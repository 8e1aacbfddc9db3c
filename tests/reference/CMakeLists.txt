# vw_ref: independent reference tool (C++17 against OpenVDB), written from CONTRACT.md.
add_executable(vw_ref
  vw_ref.cpp
  ref_common.cpp
  ref_mapping.cpp
  ref_make.cpp
  ref_mantaflow.cpp
  ref_warp.cpp
  ref_compare.cpp
  ref_levelset.cpp
  ref_match.cpp
  ref_forward.cpp
  ref_tets.cpp)
set_target_properties(vw_ref PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_include_directories(vw_ref PRIVATE ${OPENVDB_INCLUDE_DIR} ${JANSSON_INCLUDE_DIR})
# OpenVDB 10's headers use deprecated declarations; the rest must be warning-free.
target_compile_options(vw_ref PRIVATE -Wall -Wextra -Werror -Wno-deprecated-declarations)
# libopenvdb's headers use Imath's half: link Imath explicitly (it comes with OpenEXR).
if(NOT TARGET Imath::Imath)
  find_package(Imath CONFIG REQUIRED)
endif()
target_link_libraries(vw_ref PRIVATE ${OPENVDB_LIBRARY} TBB::tbb ${JANSSON_LIBRARY} Imath::Imath)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/selftest.sh)
  add_test(NAME reference.selftest
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/selftest.sh $<TARGET_FILE:vw_ref>)
  set_tests_properties(reference.selftest PROPERTIES LABELS reference)
endif()
