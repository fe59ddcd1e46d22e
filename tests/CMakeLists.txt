# One GoogleTest binary per module folder; tests are discovered before running.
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

# Every file the configure uses (dependency package configs, the files they reference, the
# tools in the cache) comes from a package scripts/install-deps.sh installs: label `deps`.
# The second test shows the check fails on the script before openimageio-tools was added.
add_test(NAME deps_check
  COMMAND bash ${TETRAST_SOURCE_DIR}/scripts/check-deps.sh ${TETRAST_SOURCE_DIR}/scripts/install-deps.sh)
add_test(NAME deps_check_catches_a_missing_package
  COMMAND bash -c "out=$(bash \"$0\" \"$1\" 2>&1); rc=$?; printf '%s\\n' \"$out\"; [ $rc = 1 ] && printf '%s\\n' \"$out\" | grep -q '/usr/bin/iconvert: from openimageio-tools,'"
    ${TETRAST_SOURCE_DIR}/scripts/check-deps.sh ${CMAKE_CURRENT_SOURCE_DIR}/deps/install-deps-215c55d.sh)
set_tests_properties(deps_check deps_check_catches_a_missing_package PROPERTIES LABELS deps TIMEOUT 300)
