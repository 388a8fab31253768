# The service: HTTP (Boost.Beast), routing, problem+json, the worker processes and the render job.
# It never links GL: it reaches rendering through renderer/Renderer.h alone, and the GL renderer is
# given to it by app/ (ServerLinksNoGlTest checks the binaries).
set(EXAMPLES_CPP ${CMAKE_CURRENT_BINARY_DIR}/ExamplesData.cpp)
file(GLOB EXAMPLE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.json)
add_custom_command(
  OUTPUT ${EXAMPLES_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EXAMPLES_CPP} -DDIR=${PROJECT_SOURCE_DIR}/examples -P ${PROJECT_SOURCE_DIR}/cmake/EmbedExamples.cmake
  DEPENDS ${EXAMPLE_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedExamples.cmake)

set(STATIC_CPP ${CMAKE_CURRENT_BINARY_DIR}/StaticText.cpp)
add_custom_command(
  OUTPUT ${STATIC_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${STATIC_CPP} -DNAMESPACE=trompe
          "-DINPUTS=openapiText=${CMAKE_CURRENT_SOURCE_DIR}/static/openapi.json\;indexHtml=${CMAKE_CURRENT_SOURCE_DIR}/static/index.html\;sceneFormatText=${PROJECT_SOURCE_DIR}/docs/scene-format.md"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS static/openapi.json static/index.html ${PROJECT_SOURCE_DIR}/docs/scene-format.md ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake)

# The build id: the version and the commit, from git or, where the sources have no .git (the container
# image's build stage), from -DTROMPE_COMMIT.
set(TROMPE_COMMIT "" CACHE STRING "The commit the sources are, where they have no .git")
find_package(Git QUIET)
set(TROMPE_BUILD_ID "${PROJECT_VERSION}")
if(TROMPE_COMMIT)
  set(TROMPE_BUILD_ID "${PROJECT_VERSION}+${TROMPE_COMMIT}")
elseif(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE GIT_HEAD OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(GIT_HEAD)
    set(TROMPE_BUILD_ID "${PROJECT_VERSION}+${GIT_HEAD}")
  endif()
endif()
set(TROMPE_BUILD_ID "${TROMPE_BUILD_ID}" PARENT_SCOPE) # `trompe --version` (app/)

add_library(trompe_server STATIC Admission.cpp ContainerLimits.cpp Log.cpp ProcessStats.cpp RenderJob.cpp CompareJob.cpp WorkerProtocol.cpp WorkerPool.cpp ResponseCache.cpp Responses.cpp FieldText.cpp Negotiation.cpp Cors.cpp RequestId.cpp RenderAnswer.cpp CachedRenders.cpp RenderIntake.cpp Readiness.cpp MetricsExposition.cpp OpenApiDocument.cpp Routes.cpp HttpServer.cpp ${EXAMPLES_CPP} ${STATIC_CPP})
target_include_directories(trompe_server PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(trompe_server PRIVATE TROMPE_BUILD_ID="${TROMPE_BUILD_ID}")
add_library(trompe::server ALIAS trompe_server)
target_link_libraries(trompe_server PUBLIC trompe::protocol trompe::assets trompe::metrics trompe::renderer_interface Boost::headers Threads::Threads)

