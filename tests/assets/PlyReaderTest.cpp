// readPly (assets/PlyReader.cpp) against files written by hand: values, fans, colour scaling,
// other elements read past, and errors that say what and where.
#include "assets/PlyReader.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <variant>

using namespace trompe;

namespace {

InlineMesh read(const std::string& bytes) {
    Expected<InlineMesh> r = readPly(bytes);
    if (!r) {
        ADD_FAILURE() << r.error();
        return {};
    }
    return std::move(r).value();
}

std::string errorOf(const std::string& bytes) {
    Expected<InlineMesh> r = readPly(bytes);
    return r ? std::string("(read)") : r.error();
}

const char* header = "ply\nformat ascii 1.0\n";

} // namespace

TEST(PlyReaderTest, AQuadIsFannedAndColoursAreScaledByTheirTypesMaximum) {
    InlineMesh m = read(std::string(header) + "comment a unit quad\n"
                                              "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                                              "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                                              "element face 1\nproperty list uchar int vertex_indices\n"
                                              "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
                                              "end_header\n"
                                              "0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 51 102 153\n"
                                              "4 0 1 2 3\n"
                                              "0 1\n");
    EXPECT_EQ(m.positions, (std::vector<double>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3})) << "a fan from the first corner";
    ASSERT_EQ(m.colors.size(), 16u) << "RGBA per vertex, alpha 1 where the file has none";
    EXPECT_FLOAT_EQ(m.colors[3], 1.0f);
    EXPECT_FLOAT_EQ(m.colors[12], 0.2f) << "51/255";
    EXPECT_FLOAT_EQ(m.colors[13], 0.4f);
    EXPECT_FLOAT_EQ(m.colors[14], 0.6f);
    EXPECT_TRUE(m.normals.empty());
    EXPECT_TRUE(m.uvs.empty());
}

TEST(PlyReaderTest, BinaryLittleEndianWithNormalsAndUvsReadsExactly) {
    std::string bytes = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                        "property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\n"
                        "property ushort alpha\nelement face 1\nproperty list uchar uint vertex_index\nend_header\n";
    auto put = [&](const auto& v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); };
    const double far = 1e7 + 0.125; // a double keeps the eighth far from the origin
    for (int v = 0; v < 3; ++v) {
        put(v == 1 ? far : 0.0), put(v == 2 ? 1.0 : 0.0), put(0.0);
        put(0.0f), put(0.0f), put(1.0f);
        put(float(v) / 2), put(1.0f - float(v) / 2);
        put(uint16_t(v == 0 ? 65535 : 0));
    }
    put(uint8_t(3)), put(uint32_t(0)), put(uint32_t(1)), put(uint32_t(2));
    InlineMesh m = read(bytes);
    ASSERT_EQ(m.positions.size(), 9u);
    EXPECT_EQ(m.positions[3], far);
    EXPECT_EQ(m.normals, (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}));
    EXPECT_EQ(m.uvs, (std::vector<float>{0, 1, 0.5f, 0.5f, 1, 0}));
    EXPECT_TRUE(m.colors.empty()) << "an alpha without red, green and blue is no colour";
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(PlyReaderTest, ErrorsSayWhatAndWhere) {
    EXPECT_NE(errorOf("plx\n").find("not a PLY file"), std::string::npos);
    EXPECT_NE(errorOf(std::string(header) + "element vertex 1\nproperty float x\n").find("no end_header"), std::string::npos);
    EXPECT_NE(errorOf("ply\nformat ascii 2.0\nend_header\n").find("format"), std::string::npos);
    EXPECT_NE(errorOf(std::string(header) + "element vertex 1\nproperty float y\nend_header\n0\n").find("no x, y and z"), std::string::npos);
    std::string vertices = std::string(header) + "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
    std::string negative = errorOf(vertices + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n");
    EXPECT_NE(negative.find("face 0: -1"), std::string::npos) << negative;
    EXPECT_NE(negative.find("is not a vertex index"), std::string::npos) << negative;
    std::string word = errorOf(vertices + "end_header\n0 0 0\n1 x 0\n0 1 0\n");
    EXPECT_NE(word.find("\"x\" at data byte"), std::string::npos) << word;
    EXPECT_NE(word.find("is not a number"), std::string::npos) << word;
    std::string early = errorOf(vertices + "end_header\n0 0 0\n1 0 0\n");
    EXPECT_NE(early.find("ends early"), std::string::npos) << early;
    // A count the remaining bytes cannot hold is refused before anything is read.
    std::string huge = errorOf(std::string(header) + "element vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n");
    EXPECT_NE(huge.find("more than its"), std::string::npos) << huge;
}
