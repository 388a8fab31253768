# The CPU reference (double precision, ray cast): the second, independent implementation of the
# scene contract, which the GL renderer is checked against. It reads the protocol's structs and the
# decoded assets, and nothing of renderer/. The stages, in order: Rays, Hits (with TileGrid),
# Shading (Lighting with ShadowBvh, Texturing), Transparency, Output (Outlines); ReferenceRenderer.cpp
# lists them.
add_library(trompe_reference STATIC ReferenceRenderer.cpp SceneMeshes.cpp Primitives.cpp Mapping.cpp Frame.cpp WorldMesh.cpp Rays.cpp
  TileGrid.cpp Hits.cpp Lighting.cpp Texturing.cpp Shading.cpp Tracer.cpp Output.cpp Outlines.cpp Ties.cpp ShadowBvh.cpp
  Transparency.cpp)
add_library(trompe::reference ALIAS trompe_reference)
target_include_directories(trompe_reference PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trompe_reference PUBLIC trompe::assets glm::glm)
