# What a scene carries as bytes, turned into what the renderers use, and images back into bytes, no
# GL: mesh files (PLY read here, the others by Assimp), images (libspng, libjpeg-turbo), PNG encoding
# (libdeflate, ISA-L's igzip), base64 and data URIs.

# Assimp in a module opened on first use (codecs/Codecs.h).
add_library(trompe_codecs MODULE codecs/Module.cpp)
set_target_properties(trompe_codecs PROPERTIES OUTPUT_NAME trompe-codecs LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(trompe_codecs PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(trompe_codecs PRIVATE assimp::assimp)

add_library(trompe_assets STATIC Base64.cpp ImageDecode.cpp MeshImport.cpp PlyReader.cpp PngCodec.cpp TextureImage.cpp codecs/Isolated.cpp codecs/Loader.cpp)
add_library(trompe::assets ALIAS trompe_assets)
target_include_directories(trompe_assets PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trompe_assets PUBLIC trompe::protocol PRIVATE Boost::headers PkgConfig::SPNG JPEG::JPEG PkgConfig::DEFLATE PkgConfig::ISAL ${CMAKE_DL_LIBS})
target_compile_definitions(trompe_assets PRIVATE TROMPE_CODECS_BUILD_PATH="$<TARGET_FILE:trompe_codecs>")
add_dependencies(trompe_assets trompe_codecs)
