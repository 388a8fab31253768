#include "MeshImport.h"

#include "PlyReader.h"

#include <assimp/DefaultLogger.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/MemoryIOWrapper.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <sstream>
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

const char* extensionOf(MeshFileFormat format) {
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

// A .glb's header and chunk lengths must fit in the file: Assimp 5.2.5 allocates what a chunk
// header declares (3.9 GB for a mutated 23-byte file) and can spend minutes on it.
std::string glbProblem(std::string_view b) {
    auto u32 = [&](size_t at) {
        uint32_t v = 0;
        std::memcpy(&v, b.data() + at, 4);
        return v;
    };
    if (b.size() < 20) return "the .glb is shorter than its 12-byte header and a chunk header";
    if (u32(4) != 2) return "the .glb is glTF version " + std::to_string(u32(4)) + "; only 2 is read";
    if (u32(8) > b.size()) return "the .glb declares " + std::to_string(u32(8)) + " bytes but has " + std::to_string(b.size());
    size_t end = u32(8);
    for (size_t at = 12; at + 8 <= end;) {
        uint64_t length = u32(at);
        if (at + 8 + length > end) return "a .glb chunk at byte " + std::to_string(at) + " declares " + std::to_string(length) + " bytes, past the file's end";
        at += 8 + length;
    }
    return {};
}

struct ImportError {
    std::string reason;
};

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

// A material of the file and its base-colour texture's bytes, or why there are none.
struct FileMaterial {
    std::string name;
    bool textured = false;
    std::string image;   // the image file's bytes
    std::string problem; // textured but unusable: why
};

struct ImportedFile {
    InlineMesh mesh;
    std::vector<FileMaterial> materials; // only when asked for
};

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

std::variant<ImportedFile, ImportError> checked(ImportedFile imported);

// Flattens the file's node hierarchy into one triangle list (polygons fan-triangulated), in the
// file's object space with node transforms applied.
std::variant<ImportedFile, ImportError> import(const MeshFile& file, bool wantMaterials) {
    // The file itself and the files beside it, decoded, under the names the file uses.
    std::map<std::string, std::string> files;
    for (const auto& [name, data] : file.files)
        if (!decodeDataUri(data, files[name])) return ImportError{"files/" + name + " is not a valid base64 data URI"};
    std::string bytes;
    if (!decodeDataUri(file.data, bytes)) return ImportError{"data is not a valid base64 data URI"};
    if (bytes.empty()) return ImportError{"the file is empty"};
    // A glTF given as its JSON text (buffers as data URIs) is read as .gltf, a binary one as .glb.
    size_t first = bytes.find_first_not_of(" \t\r\n");
    bool gltfText = file.format == MeshFileFormat::Gltf && first != std::string::npos && bytes[first] == '{';
    const std::string mainName = std::string("<trompe mesh>.") + (gltfText ? "gltf" : extensionOf(file.format));
    if (file.format == MeshFileFormat::Gltf && bytes.rfind("glTF", 0) == 0)
        if (std::string problem = glbProblem(bytes); !problem.empty()) return ImportError{problem};
    ImportedFile imported;
    if (file.format == MeshFileFormat::Ply) {
        // Ours, not Assimp's: see PlyReader.h.
        auto ply = readPly(bytes);
        if (auto* error = std::get_if<std::string>(&ply)) return ImportError{*error};
        imported.mesh = std::move(std::get<InlineMesh>(ply));
        return checked(std::move(imported));
    }
    files[mainName] = std::move(bytes);
    // Assimp's messages name the file by our name for it: say "the file".
    auto reason = [&](const char* what, std::string message) {
        for (size_t at; (at = message.find(mainName)) != std::string::npos;) message.replace(at, mainName.size(), "the file");
        return ImportError{what + message};
    };
    Assimp::Importer importer;
    auto* io = new EmbeddedFiles(files); // the importer owns it
    importer.SetIOHandler(io);
    // Only what the format page asks for; no triangulation (we fan ourselves, as the page says),
    // no vertex joining (indices stay the file's), no normal generation (ours never gives NaN).
    const aiScene* s = importer.ReadFile(mainName, aiProcess_ValidateDataStructure);
    if (!s || !s->mRootNode) return reason("the file could not be read: ", importer.GetErrorString());
    if (s->mFlags & AI_SCENE_FLAGS_INCOMPLETE) return reason("the file is incomplete: ", importer.GetErrorString());

    if (wantMaterials) imported.materials = materialsOf(*s, file.format, *io);
    InlineMesh& out = imported.mesh;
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
    return checked(std::move(imported));
}

// What every file's mesh must be: triangles, finite positions and uvs, indices in range; unusable
// normals are dropped (computed later), colours clamped.
std::variant<ImportedFile, ImportError> checked(ImportedFile imported) {
    InlineMesh& out = imported.mesh;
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
    return imported;
}

// The embedded source's image, chosen among the file's materials, or a problem.
std::optional<Problem> resolve(const std::string& textureName, const EmbeddedSource& source, const std::vector<FileMaterial>& materials, ImageSource& image) {
    std::string at = "/textures/" + escapePointerToken(textureName) + "/source/embedded";
    std::string where = "textures/" + textureName + ": meshes/" + source.mesh;
    std::vector<const FileMaterial*> textured;
    std::string names;
    for (const FileMaterial& m : materials) {
        if (m.textured) textured.push_back(&m);
        names += (names.empty() ? "\"" : ", \"") + m.name + "\"";
    }
    const FileMaterial* chosen = nullptr;
    if (source.material) {
        for (const FileMaterial& m : materials)
            if (m.name == *source.material) chosen = &m;
        if (!chosen) return Problem{at + "/material", where + " has no material named \"" + *source.material + "\" (it has " + names + ")"};
        if (!chosen->textured)
            return Problem{at + "/material", where + ": material \"" + chosen->name + "\" has no base-colour texture (glTF baseColorTexture, MTL map_Kd)"};
    } else if (textured.empty()) {
        return Problem{at + "/mesh", where + " has no material with a base-colour texture (glTF baseColorTexture, MTL map_Kd)"};
    } else if (textured.size() > 1) {
        std::string list;
        for (const FileMaterial* m : textured) list += (list.empty() ? "\"" : ", \"") + m->name + "\"";
        return Problem{at, where + " has " + std::to_string(textured.size()) + " textured materials (" + list + "): name one in \"material\""};
    } else {
        chosen = textured.front();
    }
    if (!chosen->problem.empty()) return Problem{at, where + ": material \"" + chosen->name + "\": " + chosen->problem};
    image = ImageSource{"", chosen->image};
    return std::nullopt;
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
    std::set<std::string> texturing; // meshes whose materials a texture asks for
    for (const auto& [_, texture] : scene.textures)
        if (auto* embedded = std::get_if<EmbeddedSource>(&texture.source)) texturing.insert(embedded->mesh);
    for (auto& [name, mesh] : scene.meshes) {
        auto* file = std::get_if<MeshFile>(&mesh.source);
        if (!file) continue;
        auto result = import(*file, texturing.count(name) > 0);
        if (auto* error = std::get_if<ImportError>(&result)) {
            problems.push_back({"/meshes/" + escapePointerToken(name) + "/data", "meshes/" + name + ": " + error->reason});
            continue;
        }
        auto& imported = std::get<ImportedFile>(result);
        for (auto& [textureName, texture] : scene.textures) {
            auto* embedded = std::get_if<EmbeddedSource>(&texture.source);
            if (!embedded || embedded->mesh != name) continue;
            ImageSource image;
            if (auto problem = resolve(textureName, *embedded, imported.materials, image))
                problems.push_back(std::move(*problem));
            else
                texture.source = std::move(image);
        }
        mesh.source = std::move(imported.mesh);
    }
    return problems;
}

} // namespace trompe
