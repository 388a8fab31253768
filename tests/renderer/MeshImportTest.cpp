// Mesh files through Assimp: each format, node transforms, fan triangulation, and refusals.
#include "renderer/MeshImport.h"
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
    std::string bytes;
    ASSERT_TRUE(decodeDataUri("data:text/plain;base64,aGVsbG8=", bytes));
    EXPECT_EQ(bytes, "hello");
    ASSERT_TRUE(decodeDataUri("v 0 0 0", bytes));
    EXPECT_EQ(bytes, "v 0 0 0") << "not a data URI: the file's text";
    EXPECT_FALSE(decodeDataUri("data:text/plain,hello", bytes)) << "only base64 data URIs";
    EXPECT_FALSE(decodeDataUri("data:text/plain;base64,a$b", bytes));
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
    out.scene = *parsed.scene;
    out.problems = importMeshFiles(out.scene);
    return out;
}

const char* quadObj = "mtllib crate.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl wood\nf 1/1 2/2 3/3 4/4\n";
const std::string fakePng = "\x89PNG\r\n\x1a\n pretend";

nlohmann::json embedded(const char* mesh = "m") { return {{"t", {{"source", {{"embedded", {{"mesh", mesh}}}}}}}}; }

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
    nlohmann::json gltf = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}, {"nodes", {{{"mesh", 0}}}},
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
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}, {"a.png", png}, {"b.png", png}}}}, {{"mesh", "m"}},
         "/textures/t/source/embedded", "2 textured materials (\"wood\", \"iron\"): name one"},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}}}}, {{"mesh", "m"}, {"material", "steel"}},
         "/textures/t/source/embedded/material", "no material named \"steel\""},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}}}}, {{"mesh", "m"}, {"material", "paint"}},
         "/textures/t/source/embedded/material", "\"paint\" has no base-colour texture"},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", twoMaterials}}}}, {{"mesh", "m"}, {"material", "iron"}},
         "/textures/t/source/embedded", "\"b.png\" is not among the mesh's files"},
        {{{"format", "gltf"}, {"data", glbUri(external)}}, {{"mesh", "m"}}, "/textures/t/source/embedded", "\"skin.png\" is not embedded in the .glb"},
        {{{"format", "gltf"}, {"data", glbUri(secondSet)}}, {{"mesh", "m"}}, "/textures/t/source/embedded", "texture coordinate set 1"},
        {{{"format", "gltf"}, {"data", glbUri(transformed)}}, {{"mesh", "m"}}, "/textures/t/source/embedded", "has a uv transform, which are not applied"},
        {{{"format", "obj"}, {"data", quadObj}, {"files", {{"crate.mtl", "newmtl wood\nmap_Kd -s 2 2 1 a.png\n"}, {"a.png", png}}}}, {{"mesh", "m"}},
         "/textures/t/source/embedded", "its map_Kd has options"},
    };
    for (const Case& c : cases) {
        Resolved r = resolveScene({{"m", c.mesh}}, {{"t", {{"source", {{"embedded", c.source}}}}}});
        ASSERT_EQ(r.problems.size(), 1u) << c.says;
        EXPECT_EQ(r.problems[0].pointer, c.pointer) << c.says;
        EXPECT_NE(r.problems[0].detail.find(c.says), std::string::npos) << r.problems[0].detail;
        EXPECT_NE(r.problems[0].detail.find("textures/t: meshes/m"), std::string::npos) << r.problems[0].detail;
    }
}
