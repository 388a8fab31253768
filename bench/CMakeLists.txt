# Benchmarks and measuring tools; figures in notes and docs come from these.
add_executable(reference-render ReferenceRender.cpp)
target_link_libraries(reference-render PRIVATE trompe_reference trompe_renderer)
