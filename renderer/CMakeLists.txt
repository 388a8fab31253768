# Rendering: GL-free geometry and frame planning, and the EGL/GL renderer behind the Renderer seam.
set(SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
set(SHADERS ${SHADER_DIR}/lighting.glsl ${SHADER_DIR}/scene.vert ${SHADER_DIR}/scene.frag ${SHADER_DIR}/objectDepth.vert ${SHADER_DIR}/objectDepth.frag ${SHADER_DIR}/mapping.glsl ${SHADER_DIR}/color.glsl ${SHADER_DIR}/resolve.vert ${SHADER_DIR}/resolve.frag ${SHADER_DIR}/shadow.glsl ${SHADER_DIR}/texture.glsl ${SHADER_DIR}/composite.frag)
set(SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/ShaderSources.cpp)
add_custom_command(
  OUTPUT ${SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_CPP} -DNAMESPACE=trompe::shaders
          "-DINPUTS=lighting=${SHADER_DIR}/lighting.glsl\;sceneVert=${SHADER_DIR}/scene.vert\;sceneFrag=${SHADER_DIR}/scene.frag\;objectDepthVert=${SHADER_DIR}/objectDepth.vert\;objectDepthFrag=${SHADER_DIR}/objectDepth.frag\;mapping=${SHADER_DIR}/mapping.glsl\;color=${SHADER_DIR}/color.glsl\;resolveVert=${SHADER_DIR}/resolve.vert\;resolveFrag=${SHADER_DIR}/resolve.frag\;shadow=${SHADER_DIR}/shadow.glsl\;texture=${SHADER_DIR}/texture.glsl\;compositeFrag=${SHADER_DIR}/composite.frag"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${SHADERS} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake)

# GL-free: used by the reference renderer and tests without a context.
# OpenImageIO and Assimp are reached only through the codec module, opened on first use
# (codecs/Codecs.h): it is written beside build/trompe, which finds it there.
# GL-free: the format's geometry (tessellation, normals, uv mapping), the frame plan, outlines.
add_library(trompe_geometry STATIC Geometry.cpp FramePlan.cpp Outline.cpp ShadowBvh.cpp ShadowCells.cpp UvMapping.cpp)
add_library(trompe::geometry ALIAS trompe_geometry)
target_include_directories(trompe_geometry PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trompe_geometry PUBLIC trompe::assets glm::glm)

# Image comparison (PSNR, SSIM, heatmaps): for /v1/compare and the tests.
add_library(trompe_metrics STATIC ImageMetrics.cpp)
add_library(trompe::metrics ALIAS trompe_metrics)
target_include_directories(trompe_metrics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trompe_metrics PUBLIC trompe::assets)

# The seam (Renderer.h), header only: what the server may know of rendering, with no GL behind it.
# The GL implementation joins the program in app/ alone (the worker and the CLI construct it).
add_library(trompe_renderer_interface INTERFACE)
add_library(trompe::renderer_interface ALIAS trompe_renderer_interface)
target_include_directories(trompe_renderer_interface INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(trompe_renderer_interface INTERFACE trompe::assets)

# The frame's stages are in gl/ (GlRenderer.h lists them); ColorConversion, ShaderFeatures,
# Texturing and MeshUpload's interleave are GL-free and tested without a context.
add_library(trompe_renderer STATIC GlRenderer.cpp EglContext.cpp
  gl/ColorConversion.cpp gl/Frame.cpp gl/IdPass.cpp gl/MeshUpload.cpp gl/ProgramCache.cpp gl/Readback.cpp
  gl/RenderCache.cpp gl/RenderTargets.cpp gl/ScenePass.cpp gl/ShaderFeatures.cpp gl/Shadows.cpp gl/Texturing.cpp gl/TextureUpload.cpp
  ${SHADER_CPP})
target_include_directories(trompe_renderer PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_library(trompe::renderer ALIAS trompe_renderer)
target_link_libraries(trompe_renderer PUBLIC trompe::renderer_interface trompe::geometry trompe::metrics OpenGL::OpenGL OpenGL::EGL)

