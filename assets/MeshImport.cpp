#include "MeshImport.h"

#include "Base64.h"

#include "PlyReader.h"
#include "codecs/Codecs.h"
#include "codecs/Isolated.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

namespace trompe {

namespace {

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
Expected<void> glbChecked(std::string_view b) {
    auto u32 = [&](size_t at) {
        uint32_t v = 0;
        std::memcpy(&v, b.data() + at, 4);
        return v;
    };
    if (b.size() < 20) return unexpected("the .glb is shorter than its 12-byte header and a chunk header");
    if (u32(4) != 2) return unexpected("the .glb is glTF version " + std::to_string(u32(4)) + "; only 2 is read");
    if (u32(8) > b.size()) return unexpected("the .glb declares " + std::to_string(u32(8)) + " bytes but has " + std::to_string(b.size()));
    size_t end = u32(8);
    for (size_t at = 12; at + 8 <= end;) {
        uint64_t length = u32(at);
        if (at + 8 + length > end)
            return unexpected("a .glb chunk at byte " + std::to_string(at) + " declares " + std::to_string(length) + " bytes, past the file's end");
        at += 8 + length;
    }
    return {};
}

using codecs::FileMaterial;
using codecs::ImportedFile;

Expected<ImportedFile> checked(ImportedFile imported);

} // namespace

Expected<MeshFileBytes> meshFileBytes(const MeshFile& file) {
    // The file itself and the files beside it, decoded, under the names the file uses.
    MeshFileBytes out;
    for (const auto& [name, data] : file.files) {
        Expected<std::string> decoded = decodeDataUri(data);
        if (!decoded) return unexpected("files/" + name + " is not a valid base64 data URI");
        out.files[name] = std::move(decoded).value();
    }
    Expected<std::string> data = decodeDataUri(file.data);
    if (!data) return unexpected("data is not a valid base64 data URI");
    std::string bytes = std::move(data).value();
    if (bytes.empty()) return unexpected("the file is empty");
    // A glTF given as its JSON text (buffers as data URIs) is read as .gltf, a binary one as .glb.
    size_t first = bytes.find_first_not_of(" \t\r\n");
    bool gltfText = file.format == MeshFileFormat::Gltf && first != std::string::npos && bytes[first] == '{';
    out.mainName = std::string("<trompe mesh>.") + (gltfText ? "gltf" : extensionOf(file.format));
    if (file.format == MeshFileFormat::Gltf && bytes.rfind("glTF", 0) == 0)
        if (Expected<void> glb = glbChecked(bytes); !glb) return unexpected(glb.error());
    out.files[out.mainName] = std::move(bytes);
    return out;
}

namespace {

// Flattens the file's node hierarchy into one triangle list (polygons fan-triangulated), in the
// file's object space with node transforms applied.
Expected<ImportedFile> import(const MeshFile& file, bool wantMaterials) {
    Expected<MeshFileBytes> bytes = meshFileBytes(file);
    if (!bytes) return unexpected(bytes.error());
    const auto& [files, mainName] = *bytes;
    ImportedFile imported;
    if (file.format == MeshFileFormat::Ply) {
        // Ours, not Assimp's: see PlyReader.h.
        Expected<InlineMesh> ply = readPly(files.at(mainName));
        if (!ply) return unexpected(ply.error());
        imported.mesh = std::move(ply).value();
        return checked(std::move(imported));
    }
    Expected<const codecs::Module*> codecs = codecs::module();
    if (!codecs) return unexpected(codecs.error());
    // In a child process: what Assimp does on a hostile file stays there (codecs/Isolated.h).
    Expected<ImportedFile> read = codecs::readMeshFileIsolated(**codecs, files, mainName, file.format, wantMaterials);
    if (!read) return unexpected(read.error());
    return checked(std::move(read).value());
}

// What every file's mesh must be: triangles, finite positions and uvs, indices in range; unusable
// normals are dropped (computed later), colours clamped.
Expected<ImportedFile> checked(ImportedFile imported) {
    InlineMesh& out = imported.mesh;
    if (out.indices.empty()) return unexpected("the file has no triangles");
    if (out.positions.size() / 3 > Limits::maxVertices || out.indices.size() > Limits::maxIndices)
        return unexpected(std::string("the file has " + std::to_string(out.positions.size() / 3) + " vertices and " + std::to_string(out.indices.size() / 3) +
                                      " triangles, more than a mesh may have"));
    size_t count = out.positions.size() / 3;
    for (size_t i = 0; i < out.positions.size(); ++i)
        if (!std::isfinite(out.positions[i])) return unexpected("vertex " + std::to_string(i / 3) + " has a non-finite position");
    for (size_t i = 0; i < out.indices.size(); ++i)
        if (out.indices[i] >= count)
            return unexpected("index " + std::to_string(out.indices[i]) + " out of range (vertex count " + std::to_string(count) + ")");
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
        if (!std::isfinite(u)) return unexpected("the file has a non-finite texture coordinate");
    for (float& c : out.colors) c = std::isfinite(c) ? std::clamp(c, 0.0f, 1.0f) : 1.0f;
    return imported;
}

// The embedded source's image, chosen among the file's materials, or a problem.
Expected<ImageSource, Problem> resolve(const std::string& textureName, const EmbeddedSource& source, const std::vector<FileMaterial>& materials) {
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
        if (!chosen) return unexpected(Problem{at + "/material", where + " has no material named \"" + *source.material + "\" (it has " + names + ")"});
        if (!chosen->textured)
            return unexpected(
                Problem{at + "/material", where + ": material \"" + chosen->name + "\" has no base-colour texture (glTF baseColorTexture, MTL map_Kd)"});
    } else if (textured.empty()) {
        return unexpected(Problem{at + "/mesh", where + " has no material with a base-colour texture (glTF baseColorTexture, MTL map_Kd)"});
    } else if (textured.size() > 1) {
        std::string list;
        for (const FileMaterial* m : textured) list += (list.empty() ? "\"" : ", \"") + m->name + "\"";
        return unexpected(Problem{at, where + " has " + std::to_string(textured.size()) + " textured materials (" + list + "): name one in \"material\""});
    } else {
        chosen = textured.front();
    }
    if (!chosen->problem.empty()) return unexpected(Problem{at, where + ": material \"" + chosen->name + "\": " + chosen->problem});
    return ImageSource{"", chosen->image};
}

} // namespace

namespace {

// Files read before, by their full content (format, bytes, the files beside them, whether the
// materials were wanted): a worker asked for the same mesh file again (another camera, another
// material) skips Assimp. Least recently used out past the budget; successes only.
class ImportCache {
public:
    static ImportCache& instance() {
        static ImportCache cache;
        return cache;
    }
    std::optional<ImportedFile> find(const std::string& key) {
        std::lock_guard lock(mutex_);
        auto it = index_.find(key);
        if (it == index_.end()) return ++misses_, std::nullopt;
        ++hits_;
        lru_.splice(lru_.begin(), lru_, it->second);
        return it->second->file;
    }
    void insert(std::string key, const ImportedFile& file) {
        size_t cost = key.size() + 256 + (file.mesh.positions.size() * 8) +
                      (file.mesh.normals.size() + file.mesh.uvs.size() + file.mesh.colors.size() + file.mesh.indices.size()) * 4;
        for (const FileMaterial& m : file.materials) cost += m.name.size() + m.image.size() + m.problem.size() + 64;
        std::lock_guard lock(mutex_);
        if (cost > budget_ || index_.count(key)) return;
        lru_.push_front({std::move(key), file, cost});
        index_[lru_.front().key] = lru_.begin();
        bytes_ += cost;
        while (bytes_ > budget_) {
            bytes_ -= lru_.back().cost;
            index_.erase(lru_.back().key);
            lru_.pop_back();
        }
    }
    void setBudget(size_t bytes) {
        std::lock_guard lock(mutex_);
        budget_ = bytes;
        while (bytes_ > budget_ && !lru_.empty()) {
            bytes_ -= lru_.back().cost;
            index_.erase(lru_.back().key);
            lru_.pop_back();
        }
    }
    ImportCacheStats stats() {
        std::lock_guard lock(mutex_);
        return {hits_, misses_, bytes_};
    }

private:
    struct Entry {
        std::string key;
        ImportedFile file;
        size_t cost;
    };
    std::mutex mutex_;
    std::list<Entry> lru_;
    std::unordered_map<std::string_view, std::list<Entry>::iterator> index_;
    size_t budget_ = size_t(64) << 20, bytes_ = 0;
    uint64_t hits_ = 0, misses_ = 0;
};

std::string importKey(const MeshFile& file, bool wantMaterials) {
    std::string key;
    auto put = [&](const std::string& s) {
        size_t n = s.size();
        key.append(reinterpret_cast<const char*>(&n), sizeof n);
        key += s;
    };
    key += char('0' + int(file.format));
    key += wantMaterials ? 'm' : '-';
    put(file.data);
    for (const auto& [name, data] : file.files) put(name), put(data);
    return key;
}

} // namespace

void setImportCacheBudget(size_t bytes) {
    ImportCache::instance().setBudget(bytes);
}

ImportCacheStats importCacheStats() {
    return ImportCache::instance().stats();
}

std::vector<Problem> importMeshFiles(Scene& scene) {
    std::vector<Problem> problems;
    std::set<std::string> texturing; // meshes whose materials a texture asks for
    for (const auto& [_, texture] : scene.textures)
        if (auto* embedded = std::get_if<EmbeddedSource>(&texture.source)) texturing.insert(embedded->mesh);
    for (auto& [name, mesh] : scene.meshes) {
        auto* file = std::get_if<MeshFile>(&mesh.source);
        if (!file) continue;
        bool wantMaterials = texturing.count(name) > 0;
        std::string key = importKey(*file, wantMaterials);
        std::optional<ImportedFile> cached = ImportCache::instance().find(key);
        Expected<ImportedFile> result = cached ? Expected<ImportedFile>(std::move(*cached)) : import(*file, wantMaterials);
        if (!result) {
            problems.push_back({"/meshes/" + escapePointerToken(name) + "/data", "meshes/" + name + ": " + result.error()});
            continue;
        }
        if (!cached) ImportCache::instance().insert(std::move(key), *result);
        ImportedFile& imported = *result;
        for (auto& [textureName, texture] : scene.textures) {
            auto* embedded = std::get_if<EmbeddedSource>(&texture.source);
            if (!embedded || embedded->mesh != name) continue;
            Expected<ImageSource, Problem> image = resolve(textureName, *embedded, imported.materials);
            if (image)
                texture.source = std::move(image).value();
            else
                problems.push_back(image.error());
        }
        mesh.source = std::move(imported.mesh);
    }
    return problems;
}

void setImportCpuBudget(std::chrono::milliseconds budget) {
    codecs::setImportCpuBudget(budget);
}

} // namespace trompe
