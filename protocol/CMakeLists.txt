# The scene format: structs, parser and validator, and the JSON Schema served at /v1/schema.
set(TROMPE_SCHEMA ${CMAKE_CURRENT_SOURCE_DIR}/scene.schema.json)
set(TROMPE_SCHEMA_CPP ${CMAKE_CURRENT_BINARY_DIR}/SchemaText.cpp)
add_custom_command(
  OUTPUT ${TROMPE_SCHEMA_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${TROMPE_SCHEMA_CPP} -DNAMESPACE=trompe -DINPUTS=schemaText=${TROMPE_SCHEMA}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${TROMPE_SCHEMA} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake)
add_library(trompe_protocol STATIC
  Scene.cpp                                 # the structs' own answers
  JsonReader.cpp JsonScan.cpp JsonText.cpp  # JSON text: parse, count, quote
  Problems.cpp ObjectReader.cpp             # problems at pointers; one object's fields
  Transforms.cpp                            # vector and matrix arithmetic
  SceneParser.cpp MaterialReader.cpp MeshReader.cpp  # the scene's readers
  CompareRequest.cpp                        # POST /v1/compare's body
  Resolve.cpp                               # the defaults that depend on other data
  CanonicalScene.cpp                        # the ETag's text
  ${TROMPE_SCHEMA_CPP})
add_library(trompe::protocol ALIAS trompe_protocol)
target_include_directories(trompe_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trompe_protocol PUBLIC nlohmann_json::nlohmann_json)
