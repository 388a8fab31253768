# Rendering: GL-free geometry and frame planning, the EGL/GL renderer, PNG coding.
set(SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
set(SHADERS ${SHADER_DIR}/lighting.glsl ${SHADER_DIR}/scene.vert ${SHADER_DIR}/scene.frag ${SHADER_DIR}/objectDepth.vert ${SHADER_DIR}/objectDepth.frag ${SHADER_DIR}/mapping.glsl)
set(SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/ShaderSources.cpp)
add_custom_command(
  OUTPUT ${SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_CPP} -DNAMESPACE=trompe::shaders
          "-DINPUTS=lighting=${SHADER_DIR}/lighting.glsl\;sceneVert=${SHADER_DIR}/scene.vert\;sceneFrag=${SHADER_DIR}/scene.frag\;objectDepthVert=${SHADER_DIR}/objectDepth.vert\;objectDepthFrag=${SHADER_DIR}/objectDepth.frag\;mapping=${SHADER_DIR}/mapping.glsl"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${SHADERS} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake)

# GL-free: used by the reference renderer and tests without a context.
# OpenImageIO and Assimp are reached only through the codec module, opened on first use
# (codecs/Codecs.h): it is written beside build/trompe, which finds it there.
add_library(trompe_codecs MODULE codecs/Module.cpp)
set_target_properties(trompe_codecs PROPERTIES OUTPUT_NAME trompe-codecs LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(trompe_codecs PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(trompe_codecs PRIVATE assimp::assimp PkgConfig::OIIO)

add_library(trompe_geometry STATIC Geometry.cpp FramePlan.cpp Outline.cpp MeshImport.cpp PlyReader.cpp ImageMetrics.cpp UvMapping.cpp TextureImage.cpp
                                   codecs/Loader.cpp)
target_include_directories(trompe_geometry PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trompe_geometry PUBLIC trompe_protocol glm::glm PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(trompe_geometry PRIVATE TROMPE_CODECS_BUILD_PATH="$<TARGET_FILE:trompe_codecs>")
add_dependencies(trompe_geometry trompe_codecs)

add_library(trompe_renderer STATIC GlRenderer.cpp EglContext.cpp PngCodec.cpp ${SHADER_CPP})
target_include_directories(trompe_renderer PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trompe_renderer PUBLIC trompe_geometry OpenGL::OpenGL OpenGL::EGL PRIVATE PkgConfig::DEFLATE)

# The CPU reference (double precision, ray cast): what accuracy tests measure against.
add_library(trompe_reference STATIC reference/ReferenceRenderer.cpp reference/Primitives.cpp reference/Mapping.cpp)
target_link_libraries(trompe_reference PUBLIC trompe_geometry)

# Differential testing against the reference: the Conformance rule, random scenes, shrinking.
add_library(trompe_differential STATIC reference/Differential.cpp)
target_link_libraries(trompe_differential PUBLIC trompe_reference trompe_renderer nlohmann_json::nlohmann_json PRIVATE Boost::headers)
