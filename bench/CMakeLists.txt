get_filename_component(MPCA_SHARED_CORPUS "${PROJECT_SOURCE_DIR}/../shared/corpus" ABSOLUTE)
add_executable(mpca_bench codec_bench.cpp)
target_link_libraries(mpca_bench PRIVATE mpca_toolkit benchmark::benchmark)
target_compile_definitions(mpca_bench PRIVATE MPCA_SHARED_CORPUS="${MPCA_SHARED_CORPUS}")

add_executable(mpca_tune_motion tune_motion.cpp)
target_link_libraries(mpca_tune_motion PRIVATE mpca_toolkit)
target_compile_definitions(mpca_tune_motion PRIVATE MPCA_SHARED_CORPUS="${MPCA_SHARED_CORPUS}")

add_executable(mpca_encode_memory encode_memory.cpp)
target_link_libraries(mpca_encode_memory PRIVATE mpca_toolkit)
target_compile_definitions(mpca_encode_memory PRIVATE MPCA_SHARED_CORPUS="${MPCA_SHARED_CORPUS}")

# Issue 14 item 2: Draco's symbol coding against mpca's width 8 on a file's arrays.
add_executable(mpca_draco_symbols draco_symbols.cpp)
target_link_libraries(mpca_draco_symbols PRIVATE mpca_toolkit)
