// A .glb built by hand for the tests: one indexed triangle primitive with TEXCOORD_0, optionally
// a material whose baseColorTexture is an image in the BIN chunk (or one named by a uri).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace trompe::testing {

struct GlbTexture {
    std::string material = "skin";
    std::string image; // the image file's bytes, stored in the BIN chunk
    std::string mimeType = "image/png";
    std::string uri;                 // instead of image: an external image by name
    int texCoord = 0;                // the texture's coordinate set (1 adds a TEXCOORD_1 equal to the first)
    nlohmann::json textureTransform; // a KHR_texture_transform on the texture, when not null
};

// A .glb of a glTF document and its BIN chunk.
inline std::string glbOf(const nlohmann::json& doc, std::string bin) {
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    while (bin.size() % 4) bin += '\0';
    auto u32 = [](std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
    std::string out = "glTF";
    u32(out, 2);
    u32(out, uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(out, uint32_t(text.size()));
    u32(out, 0x4E4F534A); // JSON
    out += text;
    u32(out, uint32_t(bin.size()));
    u32(out, 0x004E4942); // BIN
    out += bin;
    return out;
}

inline std::string glb(const std::vector<float>& positions, const std::vector<float>& uvs, const std::vector<uint16_t>& indices,
                       const GlbTexture* texture = nullptr) {
    using nlohmann::json;
    std::string bin;
    json views = json::array();
    auto append = [&](const void* data, size_t size) {
        views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}});
        bin.append(static_cast<const char*>(data), size);
        while (bin.size() % 4) bin += '\0';
        return views.size() - 1;
    };
    size_t vertices = positions.size() / 3;
    std::vector<float> lo(3, 1e30f), hi(3, -1e30f);
    for (size_t i = 0; i < positions.size(); ++i) lo[i % 3] = std::min(lo[i % 3], positions[i]), hi[i % 3] = std::max(hi[i % 3], positions[i]);
    json accessors = json::array();
    accessors.push_back({{"bufferView", append(positions.data(), positions.size() * 4)},
                         {"componentType", 5126},
                         {"count", vertices},
                         {"type", "VEC3"},
                         {"min", lo},
                         {"max", hi}});
    accessors.push_back({{"bufferView", append(uvs.data(), uvs.size() * 4)}, {"componentType", 5126}, {"count", vertices}, {"type", "VEC2"}});
    accessors.push_back({{"bufferView", append(indices.data(), indices.size() * 2)}, {"componentType", 5123}, {"count", indices.size()}, {"type", "SCALAR"}});
    json primitive = {{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}}, {"indices", 2}};
    json doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}, {"nodes", {{{"mesh", 0}}}}};
    if (texture) {
        if (texture->texCoord == 1) primitive["attributes"]["TEXCOORD_1"] = 1;
        primitive["material"] = 0;
        doc["materials"] = {{{"name", texture->material}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", texture->texCoord}}}}}}};
        if (!texture->textureTransform.is_null()) {
            doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {{"KHR_texture_transform", texture->textureTransform}};
            doc["extensionsUsed"] = {"KHR_texture_transform"};
        }
        doc["textures"] = {{{"source", 0}}};
        if (texture->uri.empty())
            doc["images"] = {{{"bufferView", append(texture->image.data(), texture->image.size())}, {"mimeType", texture->mimeType}}};
        else
            doc["images"] = {{{"uri", texture->uri}}};
    }
    doc["meshes"] = {{{"primitives", {primitive}}}};
    doc["accessors"] = accessors;
    doc["bufferViews"] = views;
    doc["buffers"] = {{{"byteLength", bin.size()}}};
    return glbOf(doc, bin);
}

} // namespace trompe::testing
