// Every input kept in fuzz/regressions/<harness>/ (the crashers found by bench/fuzz.sh and the
// reproducers of the hardening issue) replayed through its harness in the normal build: a
// regression crashes this test, or throws out of it.
#include "Harnesses.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using Harness = int (*)(const uint8_t*, size_t);

void replay(const std::string& name, Harness harness) {
    std::filesystem::path dir = std::filesystem::path(TROMPE_SOURCE_DIR) / "fuzz" / "regressions" / name;
    size_t replayed = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        std::ifstream in(entry.path(), std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        std::string input = bytes.str();
        int status = -1;
        EXPECT_NO_THROW(status = harness(reinterpret_cast<const uint8_t*>(input.data()), input.size())) << entry.path();
        EXPECT_EQ(status, 0) << entry.path();
        ++replayed;
    }
    std::printf("%s: %zu inputs replayed\n", name.c_str(), replayed);
}

} // namespace

TEST(FuzzRegressionTest, HttpFront) {
    replay("fuzz_http", trompe::fuzz::fuzzHttp);
}
TEST(FuzzRegressionTest, SceneParser) {
    replay("fuzz_scene_parser", trompe::fuzz::fuzzSceneParser);
}
TEST(FuzzRegressionTest, CompareRequest) {
    replay("fuzz_compare_request", trompe::fuzz::fuzzCompareRequest);
}
TEST(FuzzRegressionTest, MeshImport) {
    replay("fuzz_mesh_import", trompe::fuzz::fuzzMeshImport);
}
TEST(FuzzRegressionTest, ImageDecode) {
    replay("fuzz_image_decode", trompe::fuzz::fuzzImageDecode);
}
