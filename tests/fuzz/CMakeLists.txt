# Fuzz targets (README.md here). Each is built twice: as a replay program
# that runs saved inputs in the normal test suite, and with MPCA_FUZZ (clang)
# as a libFuzzer binary for scripts/hardening-tests.sh.
set(MPCA_FUZZ_TARGETS decode decode_chunks roundtrip info pc2 obj gltf)
add_library(mpca_chunk_edit STATIC ${PROJECT_SOURCE_DIR}/tests/chunk_edit.cpp)
target_link_libraries(mpca_chunk_edit PUBLIC mpca_decoder)

# Inputs each target replays: seeds, then saved findings.
set(_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
set(_found ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set(MPCA_FUZZ_INPUTS_decode ${PROJECT_SOURCE_DIR}/corpus/conformance ${PROJECT_SOURCE_DIR}/corpus/golden)
set(MPCA_FUZZ_INPUTS_decode_chunks ${MPCA_FUZZ_INPUTS_decode})
set(MPCA_FUZZ_INPUTS_info ${MPCA_FUZZ_INPUTS_decode})
set(MPCA_FUZZ_INPUTS_roundtrip ${_seeds}/roundtrip)
set(MPCA_FUZZ_INPUTS_pc2 ${_seeds}/pc2)
set(MPCA_FUZZ_INPUTS_obj ${_seeds}/obj)
set(MPCA_FUZZ_INPUTS_gltf ${_seeds}/gltf)

foreach(target ${MPCA_FUZZ_TARGETS})
  add_executable(fuzz_${target}_replay fuzz_${target}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${target}_replay PRIVATE mpca_toolkit mpca_chunk_edit)
  add_test(NAME fuzz_replay_${target}
    COMMAND fuzz_${target}_replay ${MPCA_FUZZ_INPUTS_${target}} ${_found}/${target})
  if(MPCA_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE MPCA_LIBFUZZER)
    target_link_libraries(fuzz_${target} PRIVATE mpca_toolkit mpca_chunk_edit)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
