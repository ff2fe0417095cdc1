include(GoogleTest)

# The real Stanford scans live beside the project, never inside it. Tests that use them fail (not
# skip) when the folder is missing.
set(MESHZIPPER_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder holding bunny/data and bunny/reconstruction")

add_library(meshzipper_test_support STATIC
  support/test_data.cpp
  support/synthetic_scans.cpp
  support/mesh_checks.cpp
)
target_include_directories(meshzipper_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(meshzipper_test_support PUBLIC
  MESHZIPPER_DATA_DIR="${MESHZIPPER_DATA_DIR}" MESHZIPPER_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  MESHZIPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(meshzipper_test_support PUBLIC meshzipper::meshzipper GTest::gtest GTest::gmock
  PRIVATE CGAL::CGAL)
meshzipper_warnings(meshzipper_test_support)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# meshzipper_test(NAME LABEL src...): one gtest binary per area, so each area builds on its own.
# Unit binaries run one ctest test per gtest case; the binaries on the real scans (label "scan") run
# as one ctest test each, so that their suite fixture zips the scans once, not once per case.
function(meshzipper_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE meshzipper_test_support GTest::gtest_main)
  meshzipper_warnings(${name})
  if(label STREQUAL "scan")
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT 1800)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

meshzipper_test(test_core unit
  mesh_test.cpp
  range_grid_test.cpp
  validation_test.cpp
  virtual_scanner_test.cpp
)
meshzipper_test(test_io unit
  ply_test.cpp
  formats_test.cpp
  alignment_test.cpp
  bad_input_test.cpp
  corpus_test.cpp
)
meshzipper_test(test_stanford_io scan
  stanford_io_test.cpp
)
meshzipper_test(test_zipper unit
  face_index_test.cpp
  preprocess_test.cpp
  erosion_test.cpp
  clip_test.cpp
  clean_seam_test.cpp
  crossing_search_test.cpp
  repair_test.cpp
  zipper_test.cpp
)
meshzipper_test(test_stanford_zipper scan
  stanford_zipper_test.cpp
)
meshzipper_test(test_support unit support_test.cpp)
target_link_libraries(test_zipper PRIVATE CGAL::CGAL embree)

# The command line: exit codes and the main job, through the real executable.
add_test(NAME cli COMMAND ${CMAKE_COMMAND} -DMESHZIPPER=$<TARGET_FILE:meshzipper_cli>
  -DDATA=${MESHZIPPER_DATA_DIR} -DTMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/cli -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
set_tests_properties(cli PROPERTIES LABELS "cli")
