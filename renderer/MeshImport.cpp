#include "MeshImport.h"

#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <string_view>

namespace trompe {

namespace {

int base64Value(unsigned char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
}

const char* hintOf(MeshFileFormat format) {
    switch (format) {
    case MeshFileFormat::Obj:
        return "obj";
    case MeshFileFormat::Gltf:
        return "glb";
    case MeshFileFormat::Ply:
        return "ply";
    case MeshFileFormat::Stl:
        return "stl";
    }
    return "";
}

struct ImportError {
    std::string reason;
};

// Flattens the file's node hierarchy into one triangle list (polygons fan-triangulated), in the
// file's object space with node transforms applied.
std::variant<InlineMesh, ImportError> import(const MeshFile& file) {
    std::string bytes;
    if (!decodeDataUri(file.data, bytes)) return ImportError{"data is not a valid base64 data URI"};
    if (bytes.empty()) return ImportError{"the file is empty"};
    // Assimp 5.2.5's PLY reader never returns on a header without end_header (it spins at 100%
    // CPU): refuse those before it sees them. MeshImportTest.PlyHeaderWithoutEndIsRefused pins it.
    if (file.format == MeshFileFormat::Ply) {
        std::string_view head(bytes.data(), std::min<size_t>(bytes.size(), 1 << 16));
        if (head.rfind("ply", 0) != 0) return ImportError{"not a PLY file: it does not start with \"ply\""};
        if (head.find("end_header") == std::string_view::npos) return ImportError{"the PLY header has no end_header (in its first 64 KiB)"};
    }
    Assimp::Importer importer;
    // Only what the format page asks for; no triangulation (we fan ourselves, as the page says),
    // no vertex joining (indices stay the file's), no normal generation (ours never gives NaN).
    const aiScene* s = importer.ReadFileFromMemory(bytes.data(), bytes.size(), aiProcess_ValidateDataStructure, hintOf(file.format));
    if (!s || !s->mRootNode) return ImportError{std::string("the file could not be read: ") + importer.GetErrorString()};
    if (s->mFlags & AI_SCENE_FLAGS_INCOMPLETE) return ImportError{std::string("the file is incomplete: ") + importer.GetErrorString()};

    InlineMesh out;
    bool allNormals = true, allUvs = true, anyColors = false;
    std::function<void(const aiNode*)> countAttributes = [&](const aiNode* node) {
        for (unsigned m = 0; m < node->mNumMeshes; ++m) {
            const aiMesh* mesh = s->mMeshes[node->mMeshes[m]];
            if (!(mesh->mPrimitiveTypes & (aiPrimitiveType_TRIANGLE | aiPrimitiveType_POLYGON))) continue;
            allNormals &= mesh->HasNormals();
            allUvs &= mesh->HasTextureCoords(0);
            anyColors |= mesh->HasVertexColors(0);
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) countAttributes(node->mChildren[c]);
    };
    countAttributes(s->mRootNode);

    std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node, const aiMatrix4x4& parent) {
        aiMatrix4x4 transform = parent * node->mTransformation;
        aiMatrix3x3 normalMatrix = aiMatrix3x3(transform);
        normalMatrix.Inverse().Transpose();
        for (unsigned m = 0; m < node->mNumMeshes; ++m) {
            const aiMesh* mesh = s->mMeshes[node->mMeshes[m]];
            if (!(mesh->mPrimitiveTypes & (aiPrimitiveType_TRIANGLE | aiPrimitiveType_POLYGON))) continue; // points, lines
            uint32_t base = uint32_t(out.positions.size() / 3);
            for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
                aiVector3D p = transform * mesh->mVertices[v];
                out.positions.insert(out.positions.end(), {double(p.x), double(p.y), double(p.z)});
                if (allNormals) {
                    aiVector3D n = normalMatrix * mesh->mNormals[v];
                    out.normals.insert(out.normals.end(), {n.x, n.y, n.z});
                }
                if (allUvs) {
                    aiVector3D t = mesh->mTextureCoords[0][v];
                    out.uvs.insert(out.uvs.end(), {t.x, t.y});
                }
                if (anyColors) {
                    aiColor4D c = mesh->HasVertexColors(0) ? mesh->mColors[0][v] : aiColor4D(1, 1, 1, 1);
                    out.colors.insert(out.colors.end(), {c.r, c.g, c.b, c.a});
                }
            }
            for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
                const aiFace& face = mesh->mFaces[f];
                for (unsigned k = 1; k + 1 < face.mNumIndices; ++k)
                    out.indices.insert(out.indices.end(), {base + face.mIndices[0], base + face.mIndices[k], base + face.mIndices[k + 1]});
            }
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], transform);
    };
    visit(s->mRootNode, aiMatrix4x4());

    if (out.indices.empty()) return ImportError{"the file has no triangles"};
    if (out.positions.size() / 3 > Limits::maxVertices || out.indices.size() > Limits::maxIndices)
        return ImportError{"the file has " + std::to_string(out.positions.size() / 3) + " vertices and " + std::to_string(out.indices.size() / 3) +
                           " triangles, more than a mesh may have"};
    size_t count = out.positions.size() / 3;
    for (size_t i = 0; i < out.positions.size(); ++i)
        if (!std::isfinite(out.positions[i])) return ImportError{"vertex " + std::to_string(i / 3) + " has a non-finite position"};
    for (size_t i = 0; i < out.indices.size(); ++i)
        if (out.indices[i] >= count)
            return ImportError{"index " + std::to_string(out.indices[i]) + " out of range (vertex count " + std::to_string(count) + ")"};
    // Normals the file gives must be usable; if any is not, compute all (compute_normals' default).
    for (size_t i = 0; i < out.normals.size(); i += 3) {
        float l = std::sqrt(out.normals[i] * out.normals[i] + out.normals[i + 1] * out.normals[i + 1] + out.normals[i + 2] * out.normals[i + 2]);
        if (!(l > 1e-30f) || !std::isfinite(l)) {
            out.normals.clear();
            break;
        }
        for (int k = 0; k < 3; ++k) out.normals[i + k] /= l;
    }
    for (float& u : out.uvs)
        if (!std::isfinite(u)) return ImportError{"the file has a non-finite texture coordinate"};
    for (float& c : out.colors) c = std::isfinite(c) ? std::clamp(c, 0.0f, 1.0f) : 1.0f;
    return out;
}

} // namespace

bool decodeDataUri(const std::string& data, std::string& bytes) {
    if (data.rfind("data:", 0) != 0) {
        bytes = data;
        return true;
    }
    size_t comma = data.find(',');
    if (comma == std::string::npos || data.substr(0, comma).find(";base64") == std::string::npos) return false;
    bytes.clear();
    bytes.reserve((data.size() - comma) * 3 / 4);
    uint32_t buffer = 0;
    int bits = 0;
    for (size_t i = comma + 1; i < data.size(); ++i) {
        unsigned char c = static_cast<unsigned char>(data[i]);
        if (c == '=') break;
        if (c == '\n' || c == '\r' || c == ' ') continue;
        int v = base64Value(c);
        if (v < 0) return false;
        buffer = (buffer << 6) | uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            bytes += char((buffer >> bits) & 0xff);
        }
    }
    return true;
}

std::vector<Problem> importMeshFiles(Scene& scene) {
    std::vector<Problem> problems;
    for (auto& [name, mesh] : scene.meshes) {
        auto* file = std::get_if<MeshFile>(&mesh.source);
        if (!file) continue;
        auto result = import(*file);
        if (auto* error = std::get_if<ImportError>(&result)) {
            problems.push_back({"/meshes/" + escapePointerToken(name) + "/data", "meshes/" + name + ": " + error->reason});
            continue;
        }
        mesh.source = std::move(std::get<InlineMesh>(result));
    }
    return problems;
}

} // namespace trompe
