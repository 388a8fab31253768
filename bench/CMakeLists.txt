# Benchmarks and measuring tools; figures in notes and docs come from these.
add_executable(reference-render ReferenceRender.cpp)
target_link_libraries(reference-render PRIVATE trompe::reference trompe::renderer)

set(MINIMAL_CPP ${CMAKE_CURRENT_BINARY_DIR}/MinimalShaders.cpp)
add_custom_command(
  OUTPUT ${MINIMAL_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${MINIMAL_CPP} -DNAMESPACE=trompe::bench
          "-DINPUTS=minimalVert=${CMAKE_CURRENT_SOURCE_DIR}/minimal/minimal.vert\;minimalFrag=${CMAKE_CURRENT_SOURCE_DIR}/minimal/minimal.frag"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS minimal/minimal.vert minimal/minimal.frag ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake)
add_executable(stage-timings StageTimings.cpp ${MINIMAL_CPP})
target_link_libraries(stage-timings PRIVATE trompe::renderer PkgConfig::OIIO PkgConfig::DEFLATE PkgConfig::ISAL ZLIB::ZLIB)

add_executable(accuracy Accuracy.cpp)
target_link_libraries(accuracy PRIVATE trompe::reference trompe::renderer)

add_executable(mesh-fuzz MeshFuzz.cpp)
target_link_libraries(mesh-fuzz PRIVATE trompe::assets)

add_executable(differential Differential.cpp)
target_link_libraries(differential PRIVATE trompe::differential)

# The raw EGL floor of S1 with libspng (bench/s1.sh); built where libspng-dev is installed.
pkg_check_modules(SPNG QUIET IMPORTED_TARGET spng)
if(SPNG_FOUND)
  add_executable(floor Floor.cpp ${MINIMAL_CPP})
  target_link_libraries(floor PRIVATE trompe::renderer PkgConfig::SPNG)
endif()

add_executable(error-vs-time ErrorVsTime.cpp)
target_link_libraries(error-vs-time PRIVATE trompe::reference trompe::renderer)

add_executable(import-isolation ImportIsolation.cpp)
target_link_libraries(import-isolation PRIVATE trompe::assets)

# Mesa 22.3 llvmpipe's fence race with rasteriser threads, against LP_NUM_THREADS=0 (docs/hardening.md).
add_executable(fence-race FenceRace.cpp)
target_link_libraries(fence-race PRIVATE trompe::renderer)

add_executable(output-kinds OutputKinds.cpp)
target_link_libraries(output-kinds PRIVATE trompe::renderer)
add_executable(transparency Transparency.cpp)
target_link_libraries(transparency PRIVATE trompe::renderer)

add_executable(round-trip RoundTrip.cpp)

# Format 1.2's shadows: each scene against itself unshadowed, and the BVH's build time (docs/shadows.md).
add_executable(shadows Shadows.cpp)
target_link_libraries(shadows PRIVATE trompe::renderer)

add_executable(instances Instances.cpp)
target_link_libraries(instances PRIVATE trompe::renderer)
