find_package(GTest 1.12 REQUIRED CONFIG)
include(GoogleTest)

# Tests read the shared corpus in place and skip with a message without it.
get_filename_component(MPCA_SHARED_CORPUS "${PROJECT_SOURCE_DIR}/../shared/corpus" ABSOLUTE)

function(mpca_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mpca_toolkit GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MPCA_SHARED_CORPUS="${MPCA_SHARED_CORPUS}"
    MPCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MPCA_TOOLS_DIR="$<TARGET_FILE_DIR:mpca-enc>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

mpca_test(format_test format_test.cpp chunk_edit.cpp test_support.cpp)
mpca_test(codec_test codec_test.cpp test_support.cpp)
mpca_test(capi_test capi_test.cpp chunk_edit.cpp test_support.cpp)
mpca_test(corrupt_file_test corrupt_file_test.cpp chunk_edit.cpp test_support.cpp)
find_package(Threads REQUIRED)
find_package(zstd 1.5 REQUIRED CONFIG)
target_link_libraries(capi_test PRIVATE Threads::Threads zstd::libzstd_shared)
target_link_libraries(format_test PRIVATE zstd::libzstd_shared)
mpca_test(io_test io_test.cpp test_support.cpp)
mpca_test(gltf_test gltf_test.cpp test_support.cpp)
mpca_test(gltf_export_test gltf_export_test.cpp test_support.cpp)
mpca_test(motion_test motion_test.cpp test_support.cpp)
mpca_test(boundary_test boundary_test.cpp test_support.cpp)
mpca_test(pca_test pca_test.cpp)
mpca_test(rate_estimate_test rate_estimate_test.cpp)
mpca_test(allocation_test allocation_test.cpp)
mpca_test(coding_tools_test coding_tools_test.cpp chunk_edit.cpp test_support.cpp)
mpca_test(rans_test rans_test.cpp)
mpca_test(map_reference_test map_reference_test.cpp chunk_edit.cpp test_support.cpp)
mpca_test(table_reference_test table_reference_test.cpp chunk_edit.cpp test_support.cpp)
mpca_test(twins_test twins_test.cpp chunk_edit.cpp test_support.cpp)
mpca_test(finish_test finish_test.cpp test_support.cpp)
mpca_test(target_property_test target_property_test.cpp)
mpca_test(corpus_test corpus_test.cpp test_support.cpp)
mpca_test(alloc_test alloc_test.cpp test_support.cpp)
mpca_test(windows_test windows_test.cpp chunk_edit.cpp test_support.cpp)
mpca_test(memory_advice_test memory_advice_test.cpp)
mpca_test(reconstruct_test reconstruct_test.cpp test_support.cpp)
# The reference sums must round as the decoder's do (no fused multiply-add).
target_compile_options(reconstruct_test PRIVATE -ffp-contract=off)
mpca_test(tools_test tools_test.cpp test_support.cpp)
mpca_test(bad_input_test bad_input_test.cpp test_support.cpp)
mpca_test(seg_pictures_test seg_pictures_test.cpp test_support.cpp)
target_link_libraries(seg_pictures_test PRIVATE PkgConfig::STB)
add_dependencies(seg_pictures_test mpca-gen mpca-seg)
add_dependencies(tools_test mpca-enc mpca-dec mpca-info mpca-gen mpca-seg mpca-rd)
add_dependencies(bad_input_test mpca-enc)

# The C example, built in-tree, plays a released file at 60 updates a
# second; and a separate project links the installed package.
set(MPCA_CONFORMANCE ${PROJECT_SOURCE_DIR}/corpus/conformance)
add_test(NAME playback_example
  COMMAND mpca_playback ${MPCA_CONFORMANCE}/creature-medium-v2.0.mpca)
set_tests_properties(playback_example PROPERTIES
  PASS_REGULAR_EXPRESSION "played [0-9]+ updates" FAIL_REGULAR_EXPRESSION "playback: ")
# (Not in sanitizer builds: an outside project would need their runtime.)
if(NOT MPCA_SANITIZE AND NOT MPCA_FUZZ)
  add_test(NAME installed_package_consumer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR}
      ${PROJECT_SOURCE_DIR} ${MPCA_CONFORMANCE}/creature-medium-v2.0.mpca)
  set_tests_properties(installed_package_consumer PROPERTIES TIMEOUT 300)
endif()

# The reference decoder's answers for the JavaScript decoder's tests (web/).
add_executable(web_oracle web_oracle.c)
set_target_properties(web_oracle PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(web_oracle PRIVATE mpca_decoder)
target_compile_options(web_oracle PRIVATE -Wall -Wextra -pedantic)
# The JavaScript decoder (web/) against the reference, and the three.js
# player in Debian's Chromium: npm packages and chromium are installed by
# the fixture, and each test skips with a message without them. (Not in
# sanitizer builds: they test web/, which the Release run already covers.)
if(NOT MPCA_SANITIZE AND NOT MPCA_FUZZ)
  set(MPCA_WEB ${PROJECT_SOURCE_DIR}/web)
  add_test(NAME web_setup COMMAND bash ${MPCA_WEB}/test/setup.sh ${MPCA_WEB})
  set_tests_properties(web_setup PROPERTIES FIXTURES_SETUP web_tools TIMEOUT 900)
  foreach(suite conformance corrupt api topology browser rans)
    add_test(NAME web_${suite}
      COMMAND bash ${MPCA_WEB}/test/run.sh ${MPCA_WEB}/test/${suite}.test.mjs $<TARGET_FILE_DIR:mpca-enc>
        $<TARGET_FILE:web_oracle> ${MPCA_SHARED_CORPUS})
    set_tests_properties(web_${suite} PROPERTIES FIXTURES_REQUIRED web_tools SKIP_RETURN_CODE 77 TIMEOUT 900)
  endforeach()
  add_test(NAME web_kernel_reproducible COMMAND bash ${MPCA_WEB}/test/kernel_reproducible.sh)
  set_tests_properties(web_kernel_reproducible PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# glTF export checked by outside tools: the Khronos validator and three.js
# (npm, test-only, installed into the build tree; the test skips without).
add_test(NAME js_tools_setup
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/js/setup.sh ${CMAKE_CURRENT_SOURCE_DIR}/js ${PROJECT_BINARY_DIR}/js)
set_tests_properties(js_tools_setup PROPERTIES FIXTURES_SETUP js_tools TIMEOUT 400)
add_test(NAME gltf_export_validator_and_threejs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/js/run_players.sh $<TARGET_FILE_DIR:mpca-dec>
    ${PROJECT_BINARY_DIR}/js ${PROJECT_SOURCE_DIR} ${MPCA_SHARED_CORPUS})
set_tests_properties(gltf_export_validator_and_threejs PROPERTIES
  FIXTURES_REQUIRED js_tools SKIP_RETURN_CODE 77 TIMEOUT 600)
# The same exports played by Blender's own glTF importer (Debian's blender,
# headless); the setup installs it when CI runs as root, else the test skips.
add_test(NAME blender_setup COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/blender/setup.sh)
set_tests_properties(blender_setup PROPERTIES FIXTURES_SETUP blender TIMEOUT 900)
add_test(NAME gltf_export_blender
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_blender.sh $<TARGET_FILE_DIR:mpca-dec>
    ${PROJECT_SOURCE_DIR} ${MPCA_SHARED_CORPUS})
set_tests_properties(gltf_export_blender PROPERTIES
  FIXTURES_REQUIRED blender SKIP_RETURN_CODE 77 TIMEOUT 300)
add_subdirectory(fuzz)
