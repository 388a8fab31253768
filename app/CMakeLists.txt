# The `trompe` executable: serve, worker, render, validate, compare; arguments read by CLI11
# (Debian's libcli11-dev, header-only). Left at build/trompe. The one place GL joins the program:
# the worker (WorkerMain.cpp) and the CLI's render (Commands.cpp) construct the GL renderer and hand
# it to the server's render job through renderer/Renderer.h.
find_package(CLI11 2.1 REQUIRED)
add_executable(trompe main.cpp Commands.cpp ServeMain.cpp WorkerMain.cpp)
target_link_libraries(trompe PRIVATE trompe::server trompe::renderer CLI11::CLI11)
target_compile_definitions(trompe PRIVATE TROMPE_BUILD_ID="${TROMPE_BUILD_ID}") # set in server/
set_target_properties(trompe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
