cmake_minimum_required(VERSION 3.25)
project(trompe VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
find_program(CCACHE ccache)
if(CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE})
endif()
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)
# CI builds with -Werror (scripts/test.sh): a warning is a failure there, not a line in a log.
option(TROMPE_WERROR "Treat compiler warnings as errors" OFF)
if(TROMPE_WERROR)
  add_compile_options(-Werror)
endif()

# assert() in optimised builds too: the test command keeps them (RelWithDebInfo defines NDEBUG).
option(TROMPE_ASSERTS "Keep assert() in optimised builds" OFF)
if(TROMPE_ASSERTS OR TROMPE_SANITIZE)
  foreach(flags CMAKE_CXX_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_MINSIZEREL)
    string(REPLACE "-DNDEBUG" "" ${flags} "${${flags}}")
  endforeach()
endif()
# ASan + UBSan over everything, assertions on (bench/sanitize.sh runs the whole suite so): one flag.
option(TROMPE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Not vptr: its check of an object's memory needs a pipe, so with file descriptors exhausted (as the
# hostile tests do on purpose) every fresh shared_ptr control block reports an "invalid vptr".
if(TROMPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer harnesses in fuzz/ (clang): the libraries instrumented for coverage and sanitizers.
option(TROMPE_FUZZ "Build the libFuzzer harnesses (target: fuzzers; needs clang)" OFF)
if(TROMPE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json 3.10 REQUIRED)
find_package(glm REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
# OpenImageIO's CMake package in Debian 12 references its tools (openimageio-tools); pkg-config does not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal) # igzip, the fast setting's deflate
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
find_package(JPEG REQUIRED)
find_package(ZLIB REQUIRED) # the tests build PNGs byte by byte
find_package(Boost 1.74 REQUIRED)
find_package(assimp 5.2 REQUIRED)
find_package(Threads REQUIRED)

# The tests and benchmarks (on by default); the container image's build stage builds the product only.
option(TROMPE_TESTS "Build the tests and the benchmarks" ON)
enable_testing()

# Each top-level folder is a library, layered one way: protocol ← assets ← renderer ← server ← app
# (docs/architecture.md maps folders to targets); clients/ are the client libraries.
add_subdirectory(protocol)
add_subdirectory(assets)
add_subdirectory(renderer)
add_subdirectory(reference) # the CPU reference: protocol and assets only, never renderer/
add_subdirectory(server)
add_subdirectory(app)
if(TROMPE_TESTS)
  # OpenImageIO writes the tests' images and is the encoder stage-timings compares against; the
  # product reads images with libspng and libjpeg-turbo (assets/ImageDecode.h).
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
  add_subdirectory(tests)
  add_subdirectory(bench)
endif()
if(TROMPE_FUZZ)
  add_subdirectory(fuzz)
endif()
