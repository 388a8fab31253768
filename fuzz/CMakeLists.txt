# libFuzzer harnesses (clang only: configure with -DTROMPE_FUZZ=ON and CXX=clang++; see
# bench/fuzz.sh). Each reads bytes the way the service does and fails on any crash, sanitizer
# report or escaped exception. Seeds: the examples and tests (fuzz/seeds.sh); crashers found are
# kept in fuzz/regressions/<harness>/ and replayed by the normal test suite (FuzzRegressionTest).
set(TROMPE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
function(trompe_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${TROMPE_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${TROMPE_FUZZ_FLAGS})
  add_dependencies(fuzzers ${name})
endfunction()
add_custom_target(fuzzers)
trompe_fuzzer(fuzz_scene_parser trompe::server)
trompe_fuzzer(fuzz_compare_request trompe::server)
trompe_fuzzer(fuzz_http trompe::server)
trompe_fuzzer(fuzz_mesh_import trompe::server)
trompe_fuzzer(fuzz_image_decode trompe::server)
