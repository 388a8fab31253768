# The service: HTTP (Boost.Beast), routing, problem+json, the worker processes and the render job.
add_library(trompe_server STATIC RenderJob.cpp)
target_include_directories(trompe_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trompe_server PUBLIC trompe_protocol trompe_renderer Boost::headers Threads::Threads)
