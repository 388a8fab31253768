cmake_minimum_required(VERSION 3.25)
project(trompe VERSION 0.1.0 LANGUAGES CXX)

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

find_package(nlohmann_json 3.10 REQUIRED)
find_package(glm REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
# OpenImageIO's CMake package in Debian 12 references its tools (openimageio-tools); pkg-config does not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

enable_testing()

# Each top-level folder is one target, layered one way: protocol ← renderer ← server; clients use them.
add_subdirectory(protocol)
add_subdirectory(renderer)
add_subdirectory(server)
add_subdirectory(clients)
add_subdirectory(tests)
add_subdirectory(bench)
