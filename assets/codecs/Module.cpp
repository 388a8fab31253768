// libtrompe-codecs.so: the calls into Assimp, opened by Loader.cpp on first use.
#include "Codecs.h"

#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/MemoryIOWrapper.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>
#include <string_view>

namespace trompe::codecs {

namespace {

// Serves Assimp the mesh file itself and the files the scene gives beside it, nothing else: no
// path on this machine is ever opened (Assimp's own memory reader falls back to the file system,
// so an OBJ's `mtllib /etc/passwd` would be read). Names are matched as the file writes them,
// less a leading "./".
class EmbeddedFiles final : public Assimp::IOSystem {
public:
    explicit EmbeddedFiles(const std::map<std::string, std::string>& files) : files_(files) {}

    const std::string* find(std::string_view name) const {
        while (name.rfind("./", 0) == 0) name.remove_prefix(2);
        auto it = files_.find(std::string(name));
        return it == files_.end() ? nullptr : &it->second;
    }
    bool Exists(const char* name) const override { return find(name) != nullptr; }
    char getOsSeparator() const override { return '/'; }
    Assimp::IOStream* Open(const char* name, const char* mode) override {
        const std::string* bytes = find(name);
        if (!bytes || std::strpbrk(mode, "wa+")) return nullptr;
        opened.push_back(bytes);
        return new Assimp::MemoryIOStream(reinterpret_cast<const uint8_t*>(bytes->data()), bytes->size());
    }
    void Close(Assimp::IOStream* stream) override { delete stream; }

    std::vector<const std::string*> opened; // the files the importer read

private:
    const std::map<std::string, std::string>& files_;
};

// The materials of MTL text whose map_Kd has options (-s, -o, -clamp, ...): Assimp drops most of
// them, so an image drawn without them would be silently wrong.
std::set<std::string> materialsWithMapKdOptions(const std::vector<const std::string*>& files) {
    std::set<std::string> out;
    for (const std::string* text : files) {
        std::istringstream in(*text);
        std::string line, material;
        while (std::getline(in, line)) {
            std::istringstream words(line);
            std::string key, word;
            words >> key;
            std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return char(std::tolower(c)); });
            if (key == "newmtl") {
                std::getline(words >> std::ws, material);
                while (!material.empty() && std::isspace(static_cast<unsigned char>(material.back()))) material.pop_back();
            } else if (key == "map_kd") {
                while (words >> word)
                    if (word.size() > 1 && word[0] == '-' && !std::isdigit(static_cast<unsigned char>(word[1]))) out.insert(material);
            }
        }
    }
    return out;
}

std::vector<FileMaterial> materialsOf(const aiScene& s, MeshFileFormat format, const EmbeddedFiles& files) {
    std::vector<FileMaterial> out;
    std::set<std::string> withOptions = format == MeshFileFormat::Obj ? materialsWithMapKdOptions(files.opened) : std::set<std::string>{};
    for (unsigned m = 0; m < s.mNumMaterials; ++m) {
        const aiMaterial& material = *s.mMaterials[m];
        FileMaterial fm;
        fm.name = material.GetName().C_Str();
        aiTextureType type = material.GetTextureCount(aiTextureType_DIFFUSE) > 0 ? aiTextureType_DIFFUSE : aiTextureType_BASE_COLOR;
        aiString path;
        unsigned uvIndex = 0;
        if (material.GetTextureCount(type) == 0 || material.GetTexture(type, 0, &path, nullptr, &uvIndex) != aiReturn_SUCCESS) {
            out.push_back(fm);
            continue;
        }
        fm.textured = true;
        std::string name = path.C_Str();
        aiUVTransform transform;
        bool transformed = material.Get(AI_MATKEY_UVTRANSFORM(type, 0), transform) == aiReturn_SUCCESS &&
                           (transform.mTranslation != aiVector2D(0, 0) || transform.mScaling != aiVector2D(1, 1) || transform.mRotation != 0);
        if (uvIndex != 0) {
            fm.problem = "its texture uses texture coordinate set " + std::to_string(uvIndex) + "; only the first set is imported";
        } else if (transformed || withOptions.count(fm.name)) {
            fm.problem = std::string(transformed ? "its texture has a uv transform" : "its map_Kd has options (-s, -o, -clamp, ...)") +
                         ", which are not applied: give scale and offset in the object's uv_mapping, wrap on the texture";
        } else if (format == MeshFileFormat::Gltf) {
            const aiTexture* embedded = name.rfind('*', 0) == 0 ? s.GetEmbeddedTexture(name.c_str()) : nullptr;
            if (!embedded)
                fm.problem = "its texture image \"" + name + "\" is not embedded in the .glb (no file or URL is fetched)";
            else if (embedded->mHeight != 0)
                fm.problem = "its embedded texture is not a PNG or JPEG file";
            else
                fm.image.assign(reinterpret_cast<const char*>(embedded->pcData), embedded->mWidth);
        } else if (const std::string* bytes = files.find(name)) {
            fm.image = *bytes;
        } else {
            fm.problem = "its map_Kd image \"" + name + "\" is not among the mesh's files (no file or URL is fetched)";
        }
        out.push_back(fm);
    }
    return out;
}

Expected<ImportedFile> readMeshFile(const std::map<std::string, std::string>& files, const std::string& mainName, MeshFileFormat format, bool wantMaterials) {
    ImportedFile out;
    // Assimp's messages name the file by our name for it: say "the file".
    auto reason = [&](const char* what, std::string message) {
        for (size_t at; (at = message.find(mainName)) != std::string::npos;) message.replace(at, mainName.size(), "the file");
        return what + message;
    };
    Assimp::Importer importer;
    auto* io = new EmbeddedFiles(files); // the importer owns it
    importer.SetIOHandler(io);
    // Only what the format page asks for; no triangulation (we fan ourselves, as the page says),
    // no vertex joining (indices stay the file's), no normal generation (ours never gives NaN).
    const aiScene* s = importer.ReadFile(mainName, aiProcess_ValidateDataStructure);
    if (!s || !s->mRootNode) return unexpected(reason("the file could not be read: ", importer.GetErrorString()));
    if (s->mFlags & AI_SCENE_FLAGS_INCOMPLETE) return unexpected(reason("the file is incomplete: ", importer.GetErrorString()));

    if (wantMaterials) out.materials = materialsOf(*s, format, *io);
    InlineMesh& target = out.mesh;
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
            uint32_t base = uint32_t(target.positions.size() / 3);
            for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
                aiVector3D p = transform * mesh->mVertices[v];
                target.positions.insert(target.positions.end(), {double(p.x), double(p.y), double(p.z)});
                if (allNormals) {
                    aiVector3D n = normalMatrix * mesh->mNormals[v];
                    target.normals.insert(target.normals.end(), {n.x, n.y, n.z});
                }
                if (allUvs) {
                    aiVector3D t = mesh->mTextureCoords[0][v];
                    target.uvs.insert(target.uvs.end(), {t.x, t.y});
                }
                if (anyColors) {
                    aiColor4D c = mesh->HasVertexColors(0) ? mesh->mColors[0][v] : aiColor4D(1, 1, 1, 1);
                    target.colors.insert(target.colors.end(), {c.r, c.g, c.b, c.a});
                }
            }
            for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
                const aiFace& face = mesh->mFaces[f];
                for (unsigned k = 1; k + 1 < face.mNumIndices; ++k)
                    target.indices.insert(target.indices.end(), {base + face.mIndices[0], base + face.mIndices[k], base + face.mIndices[k + 1]});
            }
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], transform);
    };
    visit(s->mRootNode, aiMatrix4x4());
    return out;
}

const Module theModule{readMeshFile};

} // namespace

} // namespace trompe::codecs

extern "C" __attribute__((visibility("default"))) const trompe::codecs::Module* trompeCodecs() {
    return &trompe::codecs::theModule;
}
