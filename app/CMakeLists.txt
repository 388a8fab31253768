# The `trompe` executable: serve, worker, render, validate, compare; arguments read by CLI11
# (Debian's libcli11-dev, header-only). Left at build/trompe.
find_package(CLI11 2.1 REQUIRED)
add_executable(trompe main.cpp Commands.cpp)
target_link_libraries(trompe PRIVATE trompe::commands CLI11::CLI11)
target_compile_definitions(trompe PRIVATE TROMPE_BUILD_ID="${TROMPE_BUILD_ID}") # set in server/
set_target_properties(trompe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
