# One GoogleTest binary per module folder (style.md §7); tests are discovered before running.
include(GoogleTest)
function(tetrast_test_suite module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(tetrast_${module}_tests ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
  target_link_libraries(tetrast_${module}_tests PRIVATE ${ARGN} GTest::gtest tetrast_warnings tetrast_paths)
  target_include_directories(tetrast_${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(tetrast_${module}_tests
    DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS ${module} ENVIRONMENT "TETRAST_BIN=$<TARGET_FILE:tetrast>")
endfunction()

tetrast_test_suite(core tetrast::core)
tetrast_test_suite(raster tetrast::raster)
tetrast_test_suite(pipeline tetrast::pipeline)
tetrast_test_suite(sort tetrast::sort tetrast::tetra tetrast::scene)
tetrast_test_suite(tetra tetrast::tetra tetrast::reference tetrast::scene)
tetrast_test_suite(reference tetrast::reference tetrast::tetra tetrast::scene)
tetrast_test_suite(apps tetrast::scene)
if(TARGET tetrast_apps_tests)
  add_dependencies(tetrast_apps_tests tetrast)
endif()

# The golden images (tests/golden/images.txt): every shipped algorithm family on the demo,
# Blunt Fin and SPX, hashed pixel for pixel by OpenImageIO's iinfo against
# tests/golden/hashes.txt. Label `golden`.
add_test(NAME golden_images
  COMMAND bash ${TETRAST_SOURCE_DIR}/scripts/golden-images.sh --tetrast $<TARGET_FILE:tetrast>)
set_tests_properties(golden_images PROPERTIES LABELS golden TIMEOUT 600)

# The data sets in data/ are the published files byte for byte (data/SHA256SUMS, the digests
# data/README.md gives with each set's provenance). Label `data`.
add_test(NAME data_checksums COMMAND sha256sum --check --strict --quiet SHA256SUMS
  WORKING_DIRECTORY ${TETRAST_SOURCE_DIR}/data)
set_tests_properties(data_checksums PROPERTIES LABELS data)

# The report opened in a real browser (headless Chromium): label `browser`. Disabled when
# chromium is not installed at configure time; `scripts/browser-test.sh` installs it and
# runs the same check by hand.
find_program(TETRAST_CHROMIUM NAMES chromium chromium-browser)
add_test(NAME report_browser
  COMMAND bash ${TETRAST_SOURCE_DIR}/scripts/browser-test.sh --tetrast $<TARGET_FILE:tetrast>)
set_tests_properties(report_browser PROPERTIES LABELS browser TIMEOUT 180)
if(NOT TETRAST_CHROMIUM)
  set_tests_properties(report_browser PROPERTIES DISABLED TRUE)
endif()

