cmake_minimum_required(VERSION 3.25)
project(mpca VERSION 0.3.0 LANGUAGES C CXX)

# Build options, prefixed with the project name (meshoptimizer style).
option(MPCA_BUILD_TOOLS "Build mpca-enc, mpca-dec, mpca-info and the corpus generator" ON)
option(MPCA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MPCA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MPCA_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MPCA_FUZZ "Also build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The C header carries the version the library reports; keep them one.
file(STRINGS include/mpca/mpca.h _mpca_version_lines REGEX "#define MPCA_VERSION_(MAJOR|MINOR|PATCH) ")
string(REGEX REPLACE "[^0-9;]" "" _mpca_version_digits "${_mpca_version_lines}")
string(REPLACE ";" "." _mpca_header_version "${_mpca_version_digits}")
if(NOT _mpca_header_version STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "include/mpca/mpca.h says ${_mpca_header_version}, project() says ${PROJECT_VERSION}")
endif()

# Hardened builds (scripts/hardening-tests.sh): sanitizers abort on the
# first report so that a test fails; fuzzing adds coverage instrumentation.
if(MPCA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
    $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MPCA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MPCA_FUZZ needs clang (configure with CC=clang CXX=clang++)")
  endif()
  # Comparison tracing (part of fuzzer-no-link) costs the round-trip target
  # 60 % of its time in the encoder's sorts; a long campaign of that target
  # may trade it for edges only: -fsanitize-coverage=inline-8bit-counters,pc-table
  set(MPCA_FUZZ_INSTRUMENT "-fsanitize=fuzzer-no-link" CACHE STRING "Coverage instrumentation of MPCA_FUZZ builds")
  separate_arguments(_mpca_fuzz_instrument UNIX_COMMAND "${MPCA_FUZZ_INSTRUMENT}")
  add_compile_options(${_mpca_fuzz_instrument})
endif()

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(draco 1.5 REQUIRED CONFIG)
find_package(zstd 1.5 REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(MPCA_WARNINGS -Wall -Wextra -Wno-unused-parameter)

# ---------------------------------------------------------------- decoder
# Everything a game runtime links: container parsing, CRC, integer streams,
# Draco connectivity decoding, dequantization and reconstruction. No Eigen
# solvers, no tinygltf, no encoder code.
# The decoder is the folder codec/dec (as zstd's lib/decompress) plus the
# container reader; nothing of codec/enc may appear here.
file(GLOB MPCA_DECODER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/codec/dec/*.cpp)
add_library(mpca_decoder STATIC
  format/crc32.cpp
  format/container_reader.cpp
  ${MPCA_DECODER_SOURCES}
)
target_include_directories(mpca_decoder PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(mpca_decoder PROPERTIES EXPORT_NAME decoder)
target_link_libraries(mpca_decoder PRIVATE zstd::libzstd_shared draco::draco)
# No fused multiply-add contraction: the reconstruction's arithmetic order
# is specified (spec section 5), so every build decodes bit for bit alike.
target_compile_options(mpca_decoder PRIVATE ${MPCA_WARNINGS} -ffp-contract=off)
add_library(mpca::decoder ALIAS mpca_decoder)

# The installed decoder is one prelinked object: mpca's code and the Draco
# decoder objects it needs (from Debian's libdraco.a) linked with `ld -r`,
# then every global symbol but the C API's mpca_* made local. An engine links
# it with zstd and the C++ runtime only: no libdraco.so in its process, so
# neither Draco's symbols nor the older tinygltf that libdraco.so exports
# can clash with the engine's own (tests/consumer/run.sh checks the final
# link). The in-tree tools keep linking the shared Draco.
find_library(MPCA_DRACO_ARCHIVE NAMES libdraco.a REQUIRED)
set(MPCA_DECODER_DIST ${CMAKE_BINARY_DIR}/dist/libmpca_decoder.a)
add_custom_command(OUTPUT ${MPCA_DECODER_DIST}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/dist
  COMMAND ${CMAKE_LINKER} -r -o ${CMAKE_BINARY_DIR}/dist/mpca_decoder.o
    --whole-archive $<TARGET_FILE:mpca_decoder> --no-whole-archive ${MPCA_DRACO_ARCHIVE}
  COMMAND ${CMAKE_OBJCOPY} --wildcard --keep-global-symbol=mpca_* ${CMAKE_BINARY_DIR}/dist/mpca_decoder.o
  COMMAND ${CMAKE_COMMAND} -E rm -f ${MPCA_DECODER_DIST}
  COMMAND ${CMAKE_AR} rcs ${MPCA_DECODER_DIST} ${CMAKE_BINARY_DIR}/dist/mpca_decoder.o
  DEPENDS mpca_decoder ${MPCA_DRACO_ARCHIVE}
  COMMENT "Prelinking the installed decoder with Draco, exporting only mpca_*"
  VERBATIM)
add_custom_target(mpca_decoder_dist ALL DEPENDS ${MPCA_DECODER_DIST})

# ---------------------------------------------------------------- encoder
# The encoder: codec/enc (with its baselines), the types in codec/common,
# and the container writer.
file(GLOB MPCA_ENCODER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/codec/enc/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/codec/enc/baselines/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/codec/common/*.cpp)
add_library(mpca_encoder STATIC
  format/container_writer.cpp
  format/metadata.cpp  # META parsing for mpca-info; decoders must not depend on metadata
  ${MPCA_ENCODER_SOURCES}
)
target_include_directories(mpca_encoder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mpca_encoder PUBLIC mpca_decoder Eigen3::Eigen
  PRIVATE zstd::libzstd_shared draco::draco)
target_compile_options(mpca_encoder PRIVATE ${MPCA_WARNINGS})
add_library(mpca::encoder ALIAS mpca_encoder)

# ---------------------------------------------------------------- inputs/outputs
# tinygltf is compiled into the project with a renamed namespace: Debian's
# libdraco exports an older tinygltf under the original name (see
# ../shared/NOTES-deps.md, pitfall 1).
add_library(mpca_io STATIC
  io/file_util.cpp
  io/pc2.cpp
  io/obj.cpp
  io/obj_sequence.cpp
  io/gltf_reader.cpp
  io/tinygltf_impl.cpp
  io/input.cpp
  corpus/generator.cpp
  corpus/families.cpp
)
set_source_files_properties(io/gltf_reader.cpp io/tinygltf_impl.cpp
  PROPERTIES COMPILE_DEFINITIONS "tinygltf=mpca_tinygltf")
target_include_directories(mpca_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# nlohmann_json and stb come before draco: with --as-needed, -lstb would
# otherwise be dropped in favour of libdraco's private copy of stb.
target_link_libraries(mpca_io PUBLIC nlohmann_json::nlohmann_json PkgConfig::STB
  PRIVATE Eigen3::Eigen)
target_compile_options(mpca_io PRIVATE ${MPCA_WARNINGS})

if(MPCA_BUILD_TOOLS OR MPCA_BUILD_TESTS)
  find_package(CLI11 2.1 REQUIRED CONFIG)
  # The tools' own code, and the libraries beside the codec they use:
  # codec/export (glTF, PLY, GLB) and codec/render (the software rasteriser).
  add_library(mpca_toolkit STATIC tools/tool_common.cpp tools/report.cpp tools/seg_report.cpp tools/file_report.cpp
    codec/render/render.cpp codec/render/views.cpp codec/render/plot_canvas.cpp
    codec/export/mesh_export.cpp codec/export/glb_builder.cpp codec/export/gltf_export.cpp)
  target_include_directories(mpca_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mpca_toolkit PUBLIC mpca_io mpca_encoder nlohmann_json::nlohmann_json)
  foreach(tool enc dec info gen seg rd)
    add_executable(mpca-${tool} tools/mpca_${tool}.cpp)
    target_link_libraries(mpca-${tool} PRIVATE mpca_toolkit CLI11::CLI11)
    target_compile_options(mpca-${tool} PRIVATE ${MPCA_WARNINGS})
  endforeach()
endif()

# ---------------------------------------------------------------- examples
# Plain C99 against the public header only: what an engine's code sees.
add_executable(mpca_playback examples/playback.c)
set_target_properties(mpca_playback PROPERTIES OUTPUT_NAME playback C_STANDARD 99
  C_STANDARD_REQUIRED ON C_EXTENSIONS OFF RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/examples)
target_link_libraries(mpca_playback PRIVATE mpca_decoder)
target_compile_options(mpca_playback PRIVATE -Wall -Wextra -pedantic)

# ---------------------------------------------------------------- install
# Component "decoder": library, header, CMake package, pkg-config file;
# component "tools": the command-line programs.
install(FILES ${MPCA_DECODER_DIST} DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT decoder)
install(FILES include/mpca/mpca.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mpca COMPONENT decoder)
set(MPCA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mpca)
configure_package_config_file(cmake/mpcaConfig.cmake.in ${CMAKE_BINARY_DIR}/mpcaConfig.cmake
  INSTALL_DESTINATION ${MPCA_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/mpcaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/mpcaConfig.cmake ${CMAKE_BINARY_DIR}/mpcaConfigVersion.cmake
  DESTINATION ${MPCA_CMAKE_DIR} COMPONENT decoder)
file(RELATIVE_PATH MPCA_PC_RELATIVE_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/mpca-decoder.pc.in ${CMAKE_BINARY_DIR}/mpca-decoder.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/mpca-decoder.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
  COMPONENT decoder)
if(MPCA_BUILD_TOOLS)
  install(TARGETS mpca-enc mpca-dec mpca-info mpca-seg mpca-rd mpca-gen
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
endif()

if(MPCA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(MPCA_BUILD_BENCH)
  find_package(benchmark 1.7 CONFIG)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()
