# The `trompe` executable: serve, worker, render, validate. Left at build/trompe.
add_executable(trompe main.cpp)
target_link_libraries(trompe PRIVATE trompe_commands)
target_compile_definitions(trompe PRIVATE TROMPE_BUILD_ID="${TROMPE_BUILD_ID}") # set in server/
set_target_properties(trompe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
