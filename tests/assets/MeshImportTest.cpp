// Mesh files through Assimp: each format, node transforms, fan triangulation, and refusals.
#include "assets/MeshImport.h"
#include "assets/Base64.h"
#include "protocol/SceneParser.h"
#include "support/Glb.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>

using namespace trompe;
using trompe::testing::base64;
using trompe::testing::readFile;

namespace {

// One triangle (0,0,0) (1,0,0) (0,1,0) with uvs (0,¼) (1,¼) (0,1), under a node translated by
// (0, 0, 1): a .glb built by hand (JSON chunk + BIN chunk), base64.
const char* triangleGlb =
    "data:model/"
    "gltf-binary;base64,"
    "Z2xURgIAAAAIAwAAqAIAAEpTT057ImFzc2V0IjogeyJ2ZXJzaW9uIjogIjIuMCJ9LCAic2NlbmUiOiAwLCAic2NlbmVzIjogW3sibm9kZXMiOiBbMF19XSwgIm5vZGVzIjogW3sibWVzaCI6IDAsICJ0cm"
    "Fuc2xhdGlvbiI6IFswLCAwLCAxXX1dLCAibWVzaGVzIjogW3sicHJpbWl0aXZlcyI6IFt7ImF0dHJpYnV0ZXMiOiB7IlBPU0lUSU9OIjogMCwgIlRFWENPT1JEXzAiOiAxfSwgImluZGljZXMiOiAyfV19"
    "XSwgImJ1ZmZlcnMiOiBbeyJieXRlTGVuZ3RoIjogNjh9XSwgImJ1ZmZlclZpZXdzIjogW3siYnVmZmVyIjogMCwgImJ5dGVPZmZzZXQiOiAwLCAiYnl0ZUxlbmd0aCI6IDM2fSwgeyJidWZmZXIiOiAwLC"
    "AiYnl0ZU9mZnNldCI6IDM2LCAiYnl0ZUxlbmd0aCI6IDI0fSwgeyJidWZmZXIiOiAwLCAiYnl0ZU9mZnNldCI6IDYwLCAiYnl0ZUxlbmd0aCI6IDZ9XSwgImFjY2Vzc29ycyI6IFt7ImJ1ZmZlclZpZXci"
    "OiAwLCAiY29tcG9uZW50VHlwZSI6IDUxMjYsICJjb3VudCI6IDMsICJ0eXBlIjogIlZFQzMiLCAibWluIjogWzAsIDAsIDBdLCAibWF4IjogWzEsIDEsIDBdfSwgeyJidWZmZXJWaWV3IjogMSwgImNvbX"
    "BvbmVudFR5cGUiOiA1MTI2LCAiY291bnQiOiAzLCAidHlwZSI6ICJWRUMyIn0sIHsiYnVmZmVyVmlldyI6IDIsICJjb21wb25lbnRUeXBlIjogNTEyMywgImNvdW50IjogMywgInR5cGUiOiAiU0NBTEFS"
    "In1dfSAgIEQAAABCSU4AAAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAgD4AAIA/AACAPgAAAAAAAIA/AAABAAIAAAA=";

struct Imported {
    std::vector<Problem> problems;
    InlineMesh mesh;
};

Imported importOne(MeshFileFormat format, const std::string& data) {
    Scene scene;
    Mesh mesh;
    mesh.source = MeshFile{format, data};
    scene.meshes["m"] = mesh;
    Imported out;
    out.problems = importMeshFiles(scene);
    if (auto* in = std::get_if<InlineMesh>(&scene.meshes["m"].source)) out.mesh = *in;
    return out;
}

std::string binaryStl(int triangles) {
    std::string s(80, ' ');
    uint32_t n = uint32_t(triangles);
    s.append(reinterpret_cast<const char*>(&n), 4);
    for (int t = 0; t < triangles; ++t) {
        float v[12] = {0, 0, 1, float(t), 0, 0, float(t) + 1, 0, 0, float(t), 1, 0};
        s.append(reinterpret_cast<const char*>(v), sizeof v);
        s.append(2, '\0');
    }
    return s;
}

} // namespace

TEST(MeshImportTest, ObjPolygonsAreFanTriangulatedWithTheirNormalsAndUvs) {
    Imported r = importOne(MeshFileFormat::Obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 1\nvt 0 1\n"
                                                "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1 5/5/1\n");
    ASSERT_TRUE(r.problems.empty()) << r.problems[0].detail;
    ASSERT_EQ(r.mesh.indices.size(), 9u) << "a pentagon: three triangles";
    // A fan from the first corner: (0, k, k+1).
    const auto& p = r.mesh.positions;
    for (int t = 0; t < 3; ++t) {
        uint32_t a = r.mesh.indices[3 * t];
        EXPECT_EQ(p[3 * a], 0.0f);
        EXPECT_EQ(p[3 * a + 1], 0.0f);
    }
    ASSERT_EQ(r.mesh.normals.size(), r.mesh.positions.size());
    EXPECT_EQ(r.mesh.normals[2], 1.0f);
    ASSERT_EQ(r.mesh.uvs.size() / 2, r.mesh.positions.size() / 3);
}

TEST(MeshImportTest, GlbNodesAreFlattenedAndVIsFlipped) {
    Imported r = importOne(MeshFileFormat::Gltf, triangleGlb);
    ASSERT_TRUE(r.problems.empty()) << r.problems[0].detail;
    ASSERT_EQ(r.mesh.positions.size(), 9u);
    for (int v = 0; v < 3; ++v) EXPECT_EQ(r.mesh.positions[3 * v + 2], 1.0f) << "the node's translation";
    ASSERT_EQ(r.mesh.uvs.size(), 6u);
    EXPECT_FLOAT_EQ(r.mesh.uvs[1], 0.75f) << "glTF's v = ¼ is 1 − ¼ here (origin bottom-left)";
    EXPECT_FLOAT_EQ(r.mesh.uvs[5], 0.0f);
    EXPECT_TRUE(r.mesh.normals.empty()) << "no normals in the file: computed later";
}

TEST(MeshImportTest, PlyWithColoursAndStlBothWays) {
    Imported ply = importOne(MeshFileFormat::Ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                                  "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 1\n"
                                                  "property list uchar int vertex_indices\nend_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n");
    ASSERT_TRUE(ply.problems.empty()) << ply.problems[0].detail;
    ASSERT_EQ(ply.mesh.colors.size(), 12u);
    EXPECT_FLOAT_EQ(ply.mesh.colors[0], 1.0f);
    EXPECT_FLOAT_EQ(ply.mesh.colors[5], 1.0f);
    Imported ascii =
        importOne(MeshFileFormat::Stl, "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
    ASSERT_TRUE(ascii.problems.empty()) << ascii.problems[0].detail;
    EXPECT_EQ(ascii.mesh.indices.size(), 3u);
    Imported binary = importOne(MeshFileFormat::Stl, "data:model/stl;base64," + base64(binaryStl(4)));
    ASSERT_TRUE(binary.problems.empty()) << binary.problems[0].detail;
    EXPECT_EQ(binary.mesh.indices.size(), 12u);
}

TEST(MeshImportTest, BadFilesAre422WithTheReasonAtTheData) {
    for (auto [format, data] :
         {std::pair{MeshFileFormat::Obj, std::string("this is not an obj file\n")}, std::pair{MeshFileFormat::Obj, std::string("v 0 0 0\nv 1 0 0\n")},
          std::pair{MeshFileFormat::Ply, std::string("ply\nformat ascii 1.0\nelement vertex 1\nend_header\n")},
          std::pair{MeshFileFormat::Stl, std::string("data:model/stl;base64," + base64(binaryStl(3)).substr(0, 40))},
          std::pair{MeshFileFormat::Gltf, std::string("data:model/gltf-binary;base64,!!!")}, std::pair{MeshFileFormat::Gltf, std::string("")}}) {
        Imported r = importOne(format, data);
        ASSERT_EQ(r.problems.size(), 1u) << data;
        EXPECT_EQ(r.problems[0].pointer, "/meshes/m/data");
        EXPECT_NE(r.problems[0].detail.find("meshes/m: "), std::string::npos) << r.problems[0].detail;
    }
}

TEST(MeshImportTest, DataUris) {
    Expected<std::string> hello = decodeDataUri("data:text/plain;base64,aGVsbG8=");
    ASSERT_TRUE(hello);
    EXPECT_EQ(*hello, "hello");
    Expected<std::string> text = decodeDataUri("v 0 0 0");
    ASSERT_TRUE(text);
    EXPECT_EQ(*text, "v 0 0 0") << "not a data URI: the file's text";
    Expected<std::string> plain = decodeDataUri("data:text/plain,hello");
    ASSERT_FALSE(plain) << "only base64 data URIs";
    EXPECT_NE(plain.error().find(";base64,"), std::string::npos) << plain.error();
    Expected<std::string> bad = decodeDataUri("data:text/plain;base64,a$b");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().find("byte 24"), std::string::npos) << bad.error();
}

TEST(MeshImportTest, PlyHeaderWithoutEndIsRefused) {
    // Assimp 5.2.5 loops forever on this input; the importer must answer instead.
    Imported r = importOne(MeshFileFormat::Ply, "ply\nformat ascii 1.0\nelement vertex 1\n");
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].detail.find("end_header"), std::string::npos);
}

// Embedded textures: the base-colour image an OBJ's MTL or a .glb names, resolved into the
// texture's source by the import; nothing outside the scene is ever opened.
namespace {

struct Resolved {
    std::vector<Problem> problems;
    Scene scene;
    const ImageSource* image(const std::string& texture) const { return std::get_if<ImageSource>(&scene.textures.at(texture).source); }
};

Resolved resolveScene(const nlohmann::json& meshes, const nlohmann::json& textures) {
    nlohmann::json doc = {{"version", 1}, {"meshes", meshes}, {"textures", textures}, {"objects", {{{"mesh", "m"}}}}};
    ParseResult parsed = parseScene(doc.dump());
    Resolved out;
    if (!parsed.ok()) {
        ADD_FAILURE() << parsed.problems[0].pointer << ": " << parsed.problems[0].detail;
        return out;
    }
    out.scene = *parsed.value;
    out.problems = importMeshFiles(out.scene);
    return out;
}

const char* quadObj = "mtllib crate.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl wood\nf 1/1 2/2 3/3 4/4\n";
const std::string fakePng = "\x89PNG\r\n\x1a\n pretend";

nlohmann::json embedded(const char* mesh = "m") {
    return {{"t", {{"source", {{"embedded", {{"mesh", mesh}}}}}}}};
}

} // namespace

TEST(MeshImportTest, ObjMapKdResolvesFromTheMeshsFiles) {
    nlohmann::json files = {{"crate.mtl", "newmtl wood\nKd 1 1 1\nmap_Kd ./textures/wood.png\n"},
                            {"textures/wood.png", "data:image/png;base64," + base64(fakePng)}};
    Resolved r = resolveScene({{"m", {{"format", "obj"}, {"data", quadObj}, {"files", files}}}}, embedded());
    ASSERT_TRUE(r.problems.empty()) << r.problems[0].pointer << ": " << r.problems[0].detail;
    ASSERT_NE(r.image("t"), nullptr) << "the source became an image";
    EXPECT_EQ(r.image("t")->bytes, fakePng) << "the bytes of the file map_Kd names";
    EXPECT_TRUE(std::holds_alternative<InlineMesh>(r.scene.meshes.at("m").source));
}

TEST(MeshImportTest, NoFileOnThisMachineIsEverOpened) {
    // An MTL on disk, named by an absolute path: Assimp's own memory reader would open it.
    std::string path = ::testing::TempDir() + "trompe-import-test.mtl";
    {
        std::ofstream mtl(path);
        mtl << "newmtl wood\nmap_Kd wood.png\n";
    }
    std::string obj = "mtllib " + path + "\n" + std::string(quadObj).substr(std::strlen("mtllib crate.mtl\n"));
    Resolved r = resolveScene({{"m", {{"format", "obj"}, {"data", obj}, {"files", {{"wood.png", "data:image/png;base64," + base64(fakePng)}}}}}}, embedded());
    ASSERT_EQ(r.problems.size(), 1u) << "the MTL on disk must not have been read";
    EXPECT_EQ(r.problems[0].pointer, "/textures/t/source/embedded/mesh");
    EXPECT_NE(r.problems[0].detail.find("no material with a base-colour texture"), std::string::npos) << r.problems[0].detail;
    std::remove(path.c_str());

    // A glTF (JSON text) whose buffer is a file on disk: its bytes would become the positions.
    std::string bin = ::testing::TempDir() + "trompe-import-test.bin";
    {
        std::ofstream out(bin, std::ios::binary);
        float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        out.write(reinterpret_cast<const char*>(positions), sizeof positions);
    }
    nlohmann::json gltf = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
        {"buffers", {{{"byteLength", 36}, {"uri", bin}}}}};
    Imported disk = importOne(MeshFileFormat::Gltf, gltf.dump());
    ASSERT_EQ(disk.problems.size(), 1u) << "the buffer on disk must not have been read";
    EXPECT_NE(disk.problems[0].detail.find("could not open referenced file"), std::string::npos) << disk.problems[0].detail;
    EXPECT_EQ(disk.problems[0].detail.find("<trompe mesh>"), std::string::npos) << "our name for the file stays ours";
    // The same in a .glb: buffer 0 is its BIN chunk, buffer 1 the file on disk (Assimp's own
    // memory reader opens it: the hole this importer closes).
    nlohmann::json twoBuffers = gltf;
    twoBuffers["bufferViews"][0]["buffer"] = 1;
    twoBuffers["buffers"] = {{{"byteLength", 4}}, {{"byteLength", 36}, {"uri", bin}}};
    Imported diskGlb = importOne(MeshFileFormat::Gltf, "data:model/gltf-binary;base64," + base64(trompe::testing::glbOf(twoBuffers, std::string(4, '\0'))));
    ASSERT_EQ(diskGlb.problems.size(), 1u) << "the buffer on disk must not have been read";
    EXPECT_NE(diskGlb.problems[0].detail.find("could not open referenced file"), std::string::npos) << diskGlb.problems[0].detail;
    // The same file with its buffer as a data URI is read (as .gltf text).
    std::string bytes = readFile(bin);
    gltf["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bytes);
    Imported embeddedBuffer = importOne(MeshFileFormat::Gltf, gltf.dump());
    ASSERT_TRUE(embeddedBuffer.problems.empty()) << embeddedBuffer.problems[0].detail;
    EXPECT_EQ(embeddedBuffer.mesh.positions.size(), 9u);
    std::remove(bin.c_str());
}

TEST(MeshImportTest, GlbImagesResolveFromTheBinChunk) {
    trompe::testing::GlbTexture texture;
    texture.image = fakePng;
    std::string file = "data:model/gltf-binary;base64," + base64(trompe::testing::glb({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 1, 0, 0, 1}, {0, 1, 2}, &texture));
    Resolved r = resolveScene({{"m", {{"format", "gltf"}, {"data", file}}}}, {{"t", {{"source", {{"embedded", {{"mesh", "m"}, {"material", "skin"}}}}}}}});
    ASSERT_TRUE(r.problems.empty()) << r.problems[0].pointer << ": " << r.problems[0].detail;
    ASSERT_NE(r.image("t"), nullptr);
    EXPECT_EQ(r.image("t")->bytes, fakePng);
}

TEST(MeshImportTest, EmbeddedSourcesThatCannotResolveSayWhy) {
    std::string png = "data:image/png;base64," + base64(fakePng);
    std::string twoMaterials = "newmtl wood\nmap_Kd a.png\nnewmtl iron\nmap_Kd b.png\nnewmtl paint\nKd 1 0 0\n";
    struct Case {
        nlohmann::json mesh, source;
        const char* pointer;
        const char* says;
    };
    trompe::testing::GlbTexture external, secondSet, transformed;
    external.uri = "skin.png";
    secondSet.image = fakePng, secondSet.texCoord = 1;
    transformed.image = fakePng, transformed.textureTransform = {{"scale", {2, 2}}};
    auto glbUri = [](const trompe::testing::GlbTexture& t) {
        return "data:model/gltf-binary;base64," + base64(trompe::testing::glb({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 1, 0, 0, 1}, {0, 1, 2}, &t));
    };
    std::vector<Case> cases = {
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}, {"a.png", png}, {"b.png", png}}}},
         {{"mesh", "m"}},
         "/textures/t/source/embedded",
         "2 textured materials (\"wood\", \"iron\"): name one"},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}}}},
         {{"mesh", "m"}, {"material", "steel"}},
         "/textures/t/source/embedded/material",
         "no material named \"steel\""},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}}}},
         {{"mesh", "m"}, {"material", "paint"}},
         "/textures/t/source/embedded/material",
         "\"paint\" has no base-colour texture"},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}}}},
         {{"mesh", "m"}, {"material", "iron"}},
         "/textures/t/source/embedded",
         "\"b.png\" is not among the mesh's files"},
        {{{"format", "gltf"}, {"data", glbUri(external)}}, {{"mesh", "m"}}, "/textures/t/source/embedded", "\"skin.png\" is not embedded in the .glb"},
        {{{"format", "gltf"}, {"data", glbUri(secondSet)}}, {{"mesh", "m"}}, "/textures/t/source/embedded", "texture coordinate set 1"},
        {{{"format", "gltf"}, {"data", glbUri(transformed)}}, {{"mesh", "m"}}, "/textures/t/source/embedded", "has a uv transform, which are not applied"},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", "newmtl wood\nmap_Kd -s 2 2 1 a.png\n"}, {"a.png", png}}}},
         {{"mesh", "m"}},
         "/textures/t/source/embedded",
         "its map_Kd has options"},
    };
    for (const Case& c : cases) {
        Resolved r = resolveScene({{"m", c.mesh}}, {{"t", {{"source", {{"embedded", c.source}}}}}});
        ASSERT_EQ(r.problems.size(), 1u) << c.says;
        EXPECT_EQ(r.problems[0].pointer, c.pointer) << c.says;
        EXPECT_NE(r.problems[0].detail.find(c.says), std::string::npos) << r.problems[0].detail;
        EXPECT_NE(r.problems[0].detail.find("textures/t: meshes/m"), std::string::npos) << r.problems[0].detail;
    }
}

// PLY is read by assets/PlyReader (Assimp's reader hangs on inputs below).
namespace {

std::string plyHeader(const char* format, int faces = 2) {
    return std::string("ply\nformat ") + format +
           " 1.0\ncomment by hand\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
           "property float nz\nproperty float s\nproperty float t\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face " +
           std::to_string(faces) + "\nproperty list uchar int vertex_indices\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
}

// The four vertices of a unit quad (uvs = corners, colours red, green, blue, yellow), a triangle
// and a quad over them, and an edge, in a binary byte order.
std::string binaryPly(bool little) {
    std::string out = plyHeader(little ? "binary_little_endian" : "binary_big_endian");
    auto put = [&](const void* p, size_t n) {
        const char* c = static_cast<const char*>(p);
        for (size_t i = 0; i < n; ++i) out += little ? c[i] : c[n - 1 - i];
    };
    float v[4][8] = {{-1, -1, 0, 0, 0, 1, 0, 0}, {1, -1, 0, 0, 0, 1, 1, 0}, {1, 1, 0, 0, 0, 1, 1, 1}, {-1, 1, 0, 0, 0, 1, 0, 1}};
    uint8_t rgb[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 0}};
    for (int i = 0; i < 4; ++i) {
        for (float f : v[i]) put(&f, 4);
        out.append(reinterpret_cast<const char*>(rgb[i]), 3);
    }
    for (std::vector<int32_t> face : {std::vector<int32_t>{0, 1, 2}, std::vector<int32_t>{0, 2, 3, 1}}) {
        out += char(face.size());
        for (int32_t i : face) put(&i, 4);
    }
    for (int32_t i : {0, 1}) put(&i, 4);
    return out;
}

} // namespace

TEST(MeshImportTest, PlyAsciiAndBothBinaryByteOrdersReadAlike) {
    std::string ascii = plyHeader("ascii") +
                        "-1 -1 0 0 0 1 0 0 255 0 0\n1 -1 0 0 0 1 1 0 0 255 0\n1 1 0 0 0 1 1 1 0 0 255\n-1 1 0 0 0 1 0 1 255 255 0\n3 0 1 2\n4 0 2 3 1\n0 1\n";
    Imported a = importOne(MeshFileFormat::Ply, ascii);
    ASSERT_TRUE(a.problems.empty()) << a.problems[0].detail;
    EXPECT_EQ(a.mesh.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 1})) << "the quad fan-triangulated; the edge read past";
    EXPECT_EQ(a.mesh.uvs, (std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1}));
    EXPECT_EQ(a.mesh.colors, (std::vector<float>{1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 0, 1}));
    EXPECT_EQ(a.mesh.normals.size(), 12u);
    for (bool little : {true, false}) {
        Imported b = importOne(MeshFileFormat::Ply, "data:application/octet-stream;base64," + base64(binaryPly(little)));
        ASSERT_TRUE(b.problems.empty()) << b.problems[0].detail;
        EXPECT_EQ(b.mesh.positions, a.mesh.positions) << (little ? "little" : "big") << " endian";
        EXPECT_EQ(b.mesh.normals, a.mesh.normals);
        EXPECT_EQ(b.mesh.uvs, a.mesh.uvs);
        EXPECT_EQ(b.mesh.colors, a.mesh.colors);
        EXPECT_EQ(b.mesh.indices, a.mesh.indices);
    }
}

TEST(MeshImportTest, PlyInputsAssimpHangsOnAreRefusedAtOnce) {
    // Found by mutation fuzzing: Assimp 5.2.5 spins forever (or for minutes) on each.
    std::string body = "-1 -1 0 255 60 60\n1 -1 0 60 255 60\n1 1 0 60 60 255\n-1 1 0 255 255 60\n4 0 1 2 3\n";
    std::string head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                       "property uchar green\nproperty uchar blue\nelement face ";
    std::string binaryTail = binaryPly(true).substr(plyHeader("binary_little_endian").size());
    struct Case {
        std::string file;
        const char* says;
    } cases[] = {
        {head + "1\nproperty list uchar int vertex_indices\nend_header0 " + body, "unknown keyword \"end_header0\""},
        {head + "14294967295\nproperty list uchar int vertex_indices\nend_header\n" + body, "declares 14294967299 element instances, more than its 79 bytes"},
        {head + "1\nproperty list uint int vertex_indices\nend_header\n" + body.substr(0, body.rfind('4')) + "4294967295 0 1 2 3\n",
         "a list of 4294967295 items, more than the data can hold"},
        {head + "1\nproperty list uchar iindices\nend_header\n" + body, "header line 11: expected \"property <type> <name>\""},
        {plyHeader("binary_little_endian") + binaryTail.substr(0, 100), "element vertex 2: the data ends early"},
        {plyHeader("ascii") + "-1 -1 0 0 0 1 0 0 255 0 0\n1 -1 0 0 0 1 1 0 0 255 0\n1 1 0 0 0 1 1 1 0 0 255\n-1 1 0 0 0 1 0 1 255 255 0\n3 0 1 2.5\n",
         "\"2.5\" at data byte"},
    };
    for (const Case& c : cases) {
        Imported r = importOne(MeshFileFormat::Ply, c.file);
        ASSERT_EQ(r.problems.size(), 1u) << c.says;
        EXPECT_NE(r.problems[0].detail.find(c.says), std::string::npos) << c.says << " — " << r.problems[0].detail;
    }
}

TEST(MeshImportTest, PlyPropertyAliasesAndFloatColours) {
    Imported r = importOne(MeshFileFormat::Ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                                                "property float texture_u\nproperty float texture_v\nproperty float diffuse_red\nproperty float diffuse_green\n"
                                                "property float diffuse_blue\nelement face 1\nproperty list uint8 int32 vertex_index\nend_header\n"
                                                "0 0 0 0 0 0.5 0.25 1\n1 0 0 1 0 0.5 0.25 1\n0 1 0 0 1 0.5 0.25 1\n3 0 1 2\n");
    ASSERT_TRUE(r.problems.empty()) << r.problems[0].detail;
    EXPECT_EQ(r.mesh.indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(r.mesh.uvs, (std::vector<float>{0, 0, 1, 0, 0, 1}));
    EXPECT_EQ(r.mesh.colors[0], 0.5f) << "float colours as they are";
    EXPECT_EQ(r.mesh.colors[1], 0.25f);
    EXPECT_EQ(r.mesh.colors[3], 1.0f) << "no alpha: opaque";
}

// The import cache: the same file again is not read again and gives the same mesh; a file that
// differs by one byte, or by a file beside it, is read anew; failures are never kept.
TEST(MeshImportTest, TheSameFileIsReadOnceAndAChangedOneAnew) {
    setImportCacheBudget(size_t(64) << 20);
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    ImportCacheStats start = importCacheStats();
    Imported first = importOne(MeshFileFormat::Obj, obj);
    Imported again = importOne(MeshFileFormat::Obj, obj);
    ASSERT_TRUE(first.problems.empty());
    EXPECT_EQ(importCacheStats().misses - start.misses, 1u);
    EXPECT_EQ(importCacheStats().hits - start.hits, 1u);
    EXPECT_EQ(again.mesh.positions, first.mesh.positions);
    EXPECT_EQ(again.mesh.indices, first.mesh.indices);
    Imported changed = importOne(MeshFileFormat::Obj, "v 0 0 0\nv 1 0 0\nv 0 2 0\nf 1 2 3\n");
    EXPECT_EQ(importCacheStats().misses - start.misses, 2u);
    EXPECT_EQ(changed.mesh.positions[7], 2.0) << "the changed file's own vertex";
    // Same bytes as another format: another file.
    Imported asStl = importOne(MeshFileFormat::Stl, obj);
    EXPECT_EQ(importCacheStats().misses - start.misses, 3u);
    EXPECT_FALSE(asStl.problems.empty()) << "OBJ text is no STL: read as STL, not served as the OBJ";
    // A failure is read again each time (and still fails).
    importOne(MeshFileFormat::Obj, "this is no obj");
    Imported bad = importOne(MeshFileFormat::Obj, "this is no obj");
    EXPECT_FALSE(bad.problems.empty());
    EXPECT_EQ(importCacheStats().misses - start.misses, 5u);
    setImportCacheBudget(0);
    EXPECT_EQ(importCacheStats().bytes, 0u);
    importOne(MeshFileFormat::Obj, obj);
    EXPECT_EQ(importCacheStats().hits - start.hits, 1u) << "nothing kept without a budget";
    setImportCacheBudget(size_t(64) << 20);
}

// Hardening: a file that crashes Assimp is that file's 422, not the end of the process that read
// it. Assimp 5.2 dereferences null on an MTL statement before any `newmtl` (here 12 bytes);
// before the importer ran in a child process of its own (codecs/Isolated.h) this test's process
// died by SIGSEGV, as a worker did. The next file is read as before.
TEST(MeshImportTest, AFileThatCrashesTheImporterIsItsProblemAndTheProcessCarriesOn) {
    nlohmann::json files = {{"crate.mtl", "map_Kd t.png"}, {"t.png", "data:image/png;base64," + base64(fakePng)}};
    Resolved crashing = resolveScene({{"m", {{"format", "obj"}, {"data", quadObj}, {"files", files}}}}, embedded());
    ASSERT_EQ(crashing.problems.size(), 1u);
    EXPECT_EQ(crashing.problems[0].pointer, "/meshes/m/data");
    EXPECT_NE(crashing.problems[0].detail.find("the importer (Assimp) crashed on it (SIGSEGV)"), std::string::npos) << crashing.problems[0].detail;

    files["crate.mtl"] = "newmtl wood\nmap_Kd t.png\n";
    Resolved next = resolveScene({{"m", {{"format", "obj"}, {"data", quadObj}, {"files", files}}}}, embedded());
    ASSERT_TRUE(next.problems.empty()) << next.problems[0].detail;
    ASSERT_NE(next.image("t"), nullptr);
    EXPECT_EQ(next.image("t")->bytes, fakePng);
    EXPECT_EQ(std::get<InlineMesh>(next.scene.meshes.at("m").source).indices.size(), 6u) << "the quad, fanned, as read in this process";
}

// Found by fuzz_mesh_import: 123 bytes of PLY text given as glTF send Assimp 5.2 into an endless
// loop. The child's CPU budget (codecs/Isolated.h) ends it; the file gets its problem and the
// process carries on (without the budget this test never returns).
TEST(MeshImportTest, AFileThatLoopsTheImporterForeverIsRefusedWhenItsCpuBudgetIsSpent) {
    setImportCpuBudget(std::chrono::milliseconds(250));
    Scene scene;
    MeshFile file;
    file.format = MeshFileFormat::Gltf;
    file.data = std::string("\x70\x6c\x79\x0a\x66\x6f\x72\x6d\x61\x74\x20\x61\x73\x63\x69\x69\x20\x31\x2e\x30\x0a\x65\x6d\x65\x6e\x65\x6c\x70\x65\x72\x74\x79"
                            "\x20\x66\x6c\x6f\x61\x74\x20\x79\x0a\x70\x72\x6f\x70\x65\x72\x74\x79\x20\x66\x6c\x6f\x61\x74\x73\x74\x20\x75\x63\x68\x61\x72\x20"
                            "\x69\x6e\x74\x20\x76\x65\x72\x74\x65\x78\x5f\x69\x6e\x64\x69\x69\x63\x65\x73\x0a\x65\x6e\x64\x5f\x68\x65\x61\x64\x5c\x00\x65\x72"
                            "\x0a\x30\x20\x30\x20\x30\x0a\x31\x20\x30\x20\x30\xf6\x30\x20\x31\x20\x30\x0a\x33\x20\x30\x20\x31\x20\x32\x0a",
                            123);
    scene.meshes["m"].source = std::move(file);
    std::vector<Problem> problems = importMeshFiles(scene);
    setImportCpuBudget(std::chrono::seconds(20));
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_EQ(problems[0].pointer, "/meshes/m/data");
    EXPECT_NE(problems[0].detail.find("did not finish it within 0.25 s of CPU"), std::string::npos) << problems[0].detail;
}
