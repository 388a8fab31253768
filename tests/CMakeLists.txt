# Tiers, as Magnum names them: *Test needs nothing, *GLTest needs a GL context (llvmpipe),
# *IntegrationTest starts the real build/trompe. `ctest -R GLTest` selects a tier.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(trompe_test_support STATIC support/ImageCompare.cpp)
target_include_directories(trompe_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trompe_test_support PUBLIC trompe::assets) # no GL: the hostile tests link it

# Differential testing, GL against the reference (the Conformance rule, random scenes, shrinking):
# it needs both implementations, so it lives with the tests; bench/ (built only with them) links it.
add_library(trompe_differential STATIC support/Differential.cpp)
add_library(trompe::differential ALIAS trompe_differential)
target_include_directories(trompe_differential PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trompe_differential PUBLIC trompe::reference trompe::renderer nlohmann_json::nlohmann_json PRIVATE Boost::headers)

# trompe_test(NAME LINKS libraries... SOURCES files...): a test executable that links only the tier
# it tests (a protocol test cannot reach the renderer), its tests registered one by one.
function(trompe_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "" "LINKS;SOURCES")
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LINKS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TROMPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TROMPE_BINARY="${PROJECT_BINARY_DIR}/trompe" TROMPE_VERSION="${PROJECT_VERSION}")
  # Labelled by executable, so that a tier runs alone: `ctest -L server_tests` (scripts/sanitize-short.sh).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${name})
endfunction()

# The folders mirror the sources: tests/protocol → protocol/, tests/assets → assets/, ...
trompe_test(protocol_tests LINKS trompe::protocol SOURCES protocol/SceneParserTest.cpp protocol/JsonTextTest.cpp protocol/CanonicalSceneTest.cpp protocol/ExpectedTest.cpp
  protocol/ResolveTest.cpp)
trompe_test(assets_tests LINKS trompe::assets ZLIB::ZLIB SOURCES assets/MeshImportTest.cpp assets/PlyReaderTest.cpp assets/ImageDecodeTest.cpp assets/PngCodecTest.cpp)
trompe_test(geometry_tests LINKS trompe::geometry SOURCES renderer/GeometryTest.cpp renderer/HandComputedTest.cpp renderer/OutlineTest.cpp renderer/FramePlanTest.cpp
  renderer/ShadowBvhTest.cpp)
trompe_test(reference_tests LINKS trompe::reference trompe::geometry SOURCES reference/ReferenceTest.cpp reference/ShadowTest.cpp
  reference/TransparencyTest.cpp reference/InstanceTest.cpp)
trompe_test(renderer_tests LINKS trompe_test_support trompe::renderer ZLIB::ZLIB SOURCES renderer/ImageMetricsTest.cpp renderer/FrameStagesTest.cpp)
trompe_test(renderer_gl_tests LINKS trompe_test_support trompe::differential
            SOURCES renderer/RendererGLTest.cpp renderer/AutoCullGLTest.cpp renderer/RenderCacheGLTest.cpp renderer/GlStagesGLTest.cpp)
trompe_test(shadow_gl_tests LINKS trompe_test_support trompe::differential SOURCES renderer/ShadowGLTest.cpp)
trompe_test(stress_gl_tests LINKS trompe_test_support trompe::differential SOURCES renderer/StressGLTest.cpp)
trompe_test(texture_gl_tests LINKS trompe_test_support trompe::differential PkgConfig::OIIO SOURCES renderer/TextureGLTest.cpp) # OIIO writes its test images
trompe_test(conformance_gl_tests LINKS trompe_test_support trompe::differential
            SOURCES renderer/ConformanceGLTest.cpp renderer/DifferentialGLTest.cpp renderer/BuffersGLTest.cpp renderer/DeepColorGLTest.cpp
                    renderer/TransparencyGLTest.cpp renderer/InstancesGLTest.cpp)
trompe_test(server_tests LINKS trompe::server
            SOURCES server/RouterTest.cpp server/WorkerProtocolTest.cpp server/AdmissionTest.cpp server/ContainerLimitsTest.cpp server/LogTest.cpp
                    server/ResponseCacheTest.cpp server/RenderJobTest.cpp)
trompe_test(integration_tests LINKS trompe_test_support trompe::differential trompe::server SOURCES integration/ServerIntegrationTest.cpp)
add_dependencies(integration_tests trompe)
trompe_test(hostile_tests LINKS trompe_test_support trompe::server SOURCES integration/HostileIntegrationTest.cpp)
add_dependencies(hostile_tests trompe)
trompe_test(fuzz_regression_tests LINKS trompe::server SOURCES fuzz/FuzzRegressionTest.cpp)
target_include_directories(fuzz_regression_tests PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)

# GL joins the program only in app/: the server library's binaries (its tests, the hostile tests,
# the fuzz harnesses' replay) load no libEGL or libOpenGL, while build/trompe does (bench/fuzz.sh
# checks the libFuzzer builds the same way).
add_test(NAME ServerLinksNoGlTest
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/link/no_gl.sh --gl $<TARGET_FILE:trompe>
                 $<TARGET_FILE:server_tests> $<TARGET_FILE:hostile_tests> $<TARGET_FILE:fuzz_regression_tests>)

# Two implementations of the contract check each other only while they share no code: nothing in
# reference/ includes renderer/ (its CMake target links protocol and assets alone, too).
add_test(NAME ReferenceSharesNoRendererCodeTest
         COMMAND sh -c "! grep -rn -E '#include [<\"]renderer/' '${PROJECT_SOURCE_DIR}/reference' || { echo 'reference/ includes renderer/: write its own from the contract'; exit 1; }")

# The version in one place (CMakeLists.txt), and everything that names it following it.
add_test(NAME VersionInOnePlaceTest COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/release/version.sh ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION} $<TARGET_FILE:trompe>)

# The JSON Schema and the parser must agree (python3-jsonschema, Draft 2020-12).
add_test(NAME SchemaAgreementTest
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/protocol/schema_agreement.py
                 ${PROJECT_BINARY_DIR}/trompe ${PROJECT_SOURCE_DIR}/protocol/scene.schema.json ${PROJECT_SOURCE_DIR}/examples)

# The Python client library against a real service (standard library only).
add_test(NAME PythonClientTest
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/clients/python_client_test.py ${PROJECT_BINARY_DIR}/trompe ${PROJECT_SOURCE_DIR})

# The JavaScript client library against a real service (node:test; Debian's nodejs).
find_program(NODE_EXECUTABLE node REQUIRED)
add_test(NAME JsClientTest
         COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/clients/js_client_test.mjs ${PROJECT_BINARY_DIR}/trompe ${PROJECT_SOURCE_DIR})

# The Kubernetes manifests against the Kubernetes schemas, offline once the validator is installed
# (deploy/kubernetes/validate: kubernetes-models from the npm registry, pinned by package-lock.json).
# The mutation list still matches the sources (bench/mutation-score --check; the score itself is a benchmark).
add_test(NAME MutationListTest COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/mutation-score --check)
add_test(NAME KubernetesManifestsTest COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/kubernetes/validate/run.sh)

# docs/scene-format.md is the contract's copy in the repository: it must equal the contract beside
# the checkout (../shared/SCENE-FORMAT.md), so that a change to the contract fails the suite until
# the docs follow. Skipped (77) where the checkout has no contract beside it.
add_test(NAME ContractCopyTest
         COMMAND sh -c "f='${PROJECT_SOURCE_DIR}/../shared/SCENE-FORMAT.md'; [ -f \"$f\" ] || { echo \"no $f beside the checkout\"; exit 77; }; cmp \"$f\" '${PROJECT_SOURCE_DIR}/docs/scene-format.md' || { echo 'docs/scene-format.md differs from the contract: copy it over'; exit 1; }")
set_tests_properties(ContractCopyTest PROPERTIES SKIP_RETURN_CODE 77)

# /metrics against Prometheus's linter (`promtool check metrics`, Debian's prometheus package).
add_test(NAME PromtoolMetricsIntegrationTest
         COMMAND /usr/bin/python3 -W ignore ${CMAKE_CURRENT_SOURCE_DIR}/integration/promtool_metrics_test.py ${PROJECT_BINARY_DIR}/trompe ${PROJECT_SOURCE_DIR})

# Three instances behind HAProxy (deploy/scale-out/run.sh): spread, affinity and its cache hits, an
# instance killed under load with no failed request, a draining instance given no new work.
add_test(NAME ScaleOutIntegrationTest
         COMMAND /usr/bin/python3 -W ignore ${CMAKE_CURRENT_SOURCE_DIR}/integration/scale_out_test.py ${PROJECT_BINARY_DIR}/trompe ${PROJECT_SOURCE_DIR})

# The served OpenAPI document, saved and linted offline by Redocly CLI's recommended ruleset
# (tests/openapi: npm, pinned by package-lock.json; each remaining rule justified in lint-ignore.yaml).
add_test(NAME OpenApiLintTest COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/openapi/run.sh ${PROJECT_BINARY_DIR}/trompe)

# The page at / in Debian's headless Chromium (playwright-core from npm): examples, errors at their
# lines, the compare pane, the layout at 360 and 1280 pixels; screenshots in build/page-screenshots/.
add_test(NAME PageBrowserTest COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/page/run.sh ${PROJECT_BINARY_DIR}/trompe ${PROJECT_BINARY_DIR}/page-screenshots)

# clients/examples/grade.py on a generated class, against a real service.
add_test(NAME GradeReportTest
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/clients/grade_test.py ${PROJECT_BINARY_DIR}/trompe ${PROJECT_SOURCE_DIR})

# Every shell example of the README's "Using it" section, run as written against a real service.
add_test(NAME ReadmeExamplesTest
         COMMAND /usr/bin/python3 -W ignore ${CMAKE_CURRENT_SOURCE_DIR}/clients/readme_test.py ${PROJECT_BINARY_DIR}/trompe ${PROJECT_SOURCE_DIR})

# Every relative link of README.md and docs/*.md resolves (file and heading).
add_test(NAME ReadmeLinksTest COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/clients/readme_links_test.py ${PROJECT_SOURCE_DIR})
