# A project outside the mpca tree that uses only the installed package, the
# way an engine would: find_package(mpca), link mpca::decoder, build the
# plain-C playback example and a C++ file including the same header.
cmake_minimum_required(VERSION 3.16)
project(mpca_consumer LANGUAGES C CXX)
find_package(mpca 0.3 REQUIRED CONFIG)
if(NOT MPCA_EXAMPLE)
  message(FATAL_ERROR "pass -DMPCA_EXAMPLE=path/to/examples/playback.c")
endif()
add_executable(playback ${MPCA_EXAMPLE})
set_target_properties(playback PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(playback PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(playback PRIVATE mpca::decoder)
add_executable(version_cpp version.cpp)
target_compile_options(version_cpp PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(version_cpp PRIVATE mpca::decoder)
