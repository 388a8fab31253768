#include "GlRenderer.h"

#include "FramePlan.h"
#include "Outline.h"
#include "ShaderSources.h"
#include "UvMapping.h"
#include "assets/TextureImage.h"
#include "protocol/Problem.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <list>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace trompe {

struct GlRenderer::Program {
    gl::Program program;
    GLint modelFromEye, normalMatrix, viewProjection, viewRotation, viewDirection;
    GLint ambientLight, shininess, kd, ka, ks, emission;
    GLint lightPosition, lightDirection, lightColor, lightAmbient, lightAttenuation, lightSpot;
    GLint toonThreshold, toonHighlightThreshold, toonHighlight, toonShadow, object;
    GLint uvScale, uvOffset, blendColor, mappingCenter, mappingSize;
};

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

gl::Shader compile(GLenum stage, const std::string& source) {
    gl::Shader shader(glCreateShader(stage));
    const char* text = source.c_str();
    glShaderSource(shader.get(), 1, &text, nullptr);
    glCompileShader(shader.get());
    GLint ok = 0;
    glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(shader.get(), sizeof log, nullptr, log);
        throw std::logic_error(std::string("shader compile failed: ") + log);
    }
    return shader;
}

// Geometry on the GPU for one mesh in one layout (indexed, or de-indexed with face attributes for flat).
struct GpuMesh {
    gl::VertexArray vao;
    gl::Buffer vertices;
    gl::Buffer indices;
    GLsizei count = 0;
    bool indexed = false;
    bool hasColors = false;
};

// How an object is textured: which mapping, evaluated where, and which vertex layout that needs.
struct Texturing {
    bool textured = false;
    UvMapping mapping;           // effective (defaults applied)
    bool fragment = false;       // mapping evaluated per fragment
    bool faceAttributes = false; // de-indexed layout with per-triangle face normal and centroid
    std::string uvKey = "none";  // which uvs the GPU mesh carries
};

Texturing texturingOf(const Scene& scene, const PlannedObject& o) {
    const Object& object = scene.objects[o.index];
    const Material& material = scene.materialOf(object);
    Texturing t;
    ShadingMode mode = scene.shadingOf(object);
    t.textured = material.texture.has_value() && mode != ShadingMode::Normals;
    if (object.uvMapping) t.mapping = *object.uvMapping;
    t.mapping.type = t.mapping.typeFor(!o.mesh->uvs.empty());
    bool given = t.mapping.type == UvMappingType::Given;
    bool needsFace = t.mapping.type == UvMappingType::Box || t.mapping.type == UvMappingType::Cylindrical;
    if (t.textured) {
        t.fragment = !given && !t.mapping.perVertex;
        if (given) t.uvKey = "given";
        if (!given && t.mapping.perVertex) {
            t.uvKey = "vertex " + std::to_string(int(t.mapping.type)) + " " + std::to_string(int(t.mapping.axis)) + " " + std::to_string(int(t.mapping.center));
            for (double c : t.mapping.centerPoint) t.uvKey += " " + std::to_string(c);
        }
    }
    t.faceAttributes = mode == ShadingMode::Flat || (t.textured && !given && (needsFace || t.mapping.perVertex));
    return t;
}

// Interleaved: position, normal, colour, [face normal, centroid,] uv.
GpuMesh upload(const MeshData& mesh, const Texturing& texturing) {
    GpuMesh gpu;
    const bool face = texturing.faceAttributes;
    gpu.vao = gl::createVertexArray();
    gpu.vertices = gl::createBuffer();
    gpu.hasColors = !mesh.colors.empty(); // read by the shaders only under HAS_VERTEX_COLORS
    const int stride = face ? 18 : 12;
    const bool givenUvs = texturing.uvKey == "given" && !mesh.uvs.empty();
    const bool cornerUvs = texturing.uvKey.rfind("vertex", 0) == 0;
    MappingFrame frame = mappingFrameOf(texturing.mapping, mesh);
    std::vector<float> data;
    auto put = [&](size_t v) {
        data.insert(data.end(), mesh.positions.begin() + 3 * v, mesh.positions.begin() + 3 * v + 3);
        data.insert(data.end(), mesh.normals.begin() + 3 * v, mesh.normals.begin() + 3 * v + 3);
        if (gpu.hasColors)
            data.insert(data.end(), mesh.colors.begin() + 4 * v, mesh.colors.begin() + 4 * v + 4);
        else
            data.insert(data.end(), {1.0f, 1.0f, 1.0f, 1.0f});
    };
    auto putUv = [&](size_t v, const glm::dvec3& n) {
        if (givenUvs) {
            data.insert(data.end(), {mesh.uvs[2 * v], mesh.uvs[2 * v + 1]});
        } else if (cornerUvs) {
            // The mapping at this corner, computed here in double: the classic per-vertex result.
            std::array<double, 3> p{mesh.positions[3 * v] + mesh.origin[0], mesh.positions[3 * v + 1] + mesh.origin[1],
                                    mesh.positions[3 * v + 2] + mesh.origin[2]};
            auto uv = mapUv(texturing.mapping, frame, p, {n.x, n.y, n.z});
            data.insert(data.end(), {float(uv[0]), float(uv[1])});
        } else {
            data.insert(data.end(), {0.0f, 0.0f});
        }
    };
    if (face) {
        data.reserve(mesh.indices.size() * stride);
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            glm::dvec3 p[3];
            for (int c = 0; c < 3; ++c) {
                size_t v = mesh.indices[t + c];
                p[c] = {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
            }
            glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
            double l = glm::length(n);
            n = l > 0 ? n / l : glm::dvec3(0, 0, 1); // zero-area triangles cover no pixel
            glm::dvec3 centroid = (p[0] + p[1] + p[2]) / 3.0;
            for (int c = 0; c < 3; ++c) {
                put(mesh.indices[t + c]);
                data.insert(data.end(), {float(n.x), float(n.y), float(n.z), float(centroid.x), float(centroid.y), float(centroid.z)});
                putUv(mesh.indices[t + c], n);
            }
        }
        gpu.count = GLsizei(mesh.indices.size());
    } else {
        data.reserve(mesh.vertexCount() * stride);
        for (uint32_t v = 0; v < mesh.vertexCount(); ++v) put(v), putUv(v, glm::dvec3(0.0));
        gpu.indices = gl::createBuffer();
        glNamedBufferStorage(gpu.indices.get(), GLsizeiptr(mesh.indices.size() * sizeof(uint32_t)), mesh.indices.data(), 0);
        glVertexArrayElementBuffer(gpu.vao.get(), gpu.indices.get());
        gpu.count = GLsizei(mesh.indices.size());
        gpu.indexed = true;
    }
    glNamedBufferStorage(gpu.vertices.get(), GLsizeiptr(data.size() * sizeof(float)), data.data(), 0);
    GLuint vao = gpu.vao.get();
    glVertexArrayVertexBuffer(vao, 0, gpu.vertices.get(), 0, stride * sizeof(float));
    struct Attribute {
        GLuint location;
        GLint size;
    };
    std::vector<Attribute> attributes = {{0, 3}, {1, 3}, {2, 4}};
    if (face) attributes.insert(attributes.end(), {{3, 3}, {4, 3}});
    attributes.push_back({5, 2});
    GLuint offset = 0;
    for (const Attribute& a : attributes) {
        glEnableVertexArrayAttrib(vao, a.location);
        glVertexArrayAttribFormat(vao, a.location, a.size, GL_FLOAT, GL_FALSE, offset * sizeof(float));
        glVertexArrayAttribBinding(vao, a.location, 0);
        offset += GLuint(a.size);
    }
    return gpu;
}

// Whether any triangle of an object textured with `name` covers more texels than pixels, i.e. the
// texture is minified there (conservative: triangles crossing the eye plane count as minified).
bool isMinified(const Scene& scene, const FramePlan& plan, const std::string& name, const TextureTexels& texels, int width, int height) {
    glm::dmat4 viewProjection = plan.projection * plan.viewRotation;
    for (const PlannedObject& o : plan.objects) {
        const Object& object = scene.objects[o.index];
        if (scene.materialOf(object).texture != name) continue;
        Texturing t = texturingOf(scene, o);
        if (!t.textured) continue;
        const MeshData& mesh = *o.mesh;
        MappingFrame frame = mappingFrameOf(t.mapping, mesh);
        glm::dmat4 toClip = viewProjection * o.modelFromEye;
        double texelScale = texels.width * std::fabs(t.mapping.scale[0]) * texels.height * std::fabs(t.mapping.scale[1]);
        for (size_t tri = 0; tri < mesh.triangleCount(); ++tri) {
            glm::dvec2 screen[3], uv[3];
            glm::dvec3 p[3];
            for (int c = 0; c < 3; ++c) {
                size_t v = mesh.indices[3 * tri + c];
                p[c] = {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
            }
            glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
            for (int c = 0; c < 3; ++c) {
                glm::dvec4 clip = toClip * glm::dvec4(p[c], 1.0);
                if (clip.w <= 1e-12) return true;
                screen[c] = {(clip.x / clip.w + 1) * width / 2, (clip.y / clip.w + 1) * height / 2};
                size_t v = mesh.indices[3 * tri + c];
                if (t.mapping.type == UvMappingType::Given) {
                    uv[c] = {mesh.uvs[2 * v], mesh.uvs[2 * v + 1]};
                } else {
                    auto m = mapUv(t.mapping, frame, {p[c].x + mesh.origin[0], p[c].y + mesh.origin[1], p[c].z + mesh.origin[2]}, {n.x, n.y, n.z});
                    uv[c] = {m[0], m[1]};
                }
            }
            auto area = [](const glm::dvec2* q) { return std::fabs((q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[2].x - q[0].x) * (q[1].y - q[0].y)) / 2; };
            if (area(uv) * texelScale > area(screen)) return true;
        }
    }
    return false;
}

GLenum wrapOf(Wrap w) {
    switch (w) {
    case Wrap::Repeat:
        return GL_REPEAT;
    case Wrap::MirroredRepeat:
        return GL_MIRRORED_REPEAT;
    case Wrap::Clamp:
        return GL_CLAMP_TO_EDGE;
    case Wrap::ClampToBorder:
        return GL_CLAMP_TO_BORDER;
    }
    return GL_REPEAT;
}

// A texture on the GPU: texels as stored (sRGB-decoded by GL in "srgb" output), its sampling state.
gl::Texture uploadTexture(const Texture& texture, const TextureTexels& texels, bool srgbOutput, bool minified) {
    GLuint name = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &name);
    gl::Texture tex(name);
    // Mipmaps only where the texture is minified somewhere; otherwise every lookup is a
    // magnification (λ ≤ 0), for which trilinear is the linear filter on level 0 anyway.
    bool mips = texture.filter == Filter::Trilinear && minified;
    GLsizei levels = mips ? GLsizei(std::floor(std::log2(std::max(texels.width, texels.height)))) + 1 : 1;
    // Filtering must be exact (SCENE-FORMAT.md, Conformance): llvmpipe filters RGBA8 in 8-bit fixed
    // point, rounding the filtered value to 8 bits before it is lit, so filtered 8-bit texels are
    // stored as RGBA16 (v·257, exact) and filtered in float; nearest lookups stay RGBA8. sRGB
    // texels are decoded to float by GL before filtering, so SRGB8_ALPHA8 is already exact.
    GLenum format = !texels.encoded() ? GL_RGBA16F : srgbOutput ? GL_SRGB8_ALPHA8 : texture.filter == Filter::Nearest ? GL_RGBA8 : GL_RGBA16;
    glTextureStorage2D(name, levels, format, texels.width, texels.height);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Row 0 is t = 0, as GL's first row.
    if (texels.encoded())
        glTextureSubImage2D(name, 0, 0, 0, texels.width, texels.height, GL_RGBA, GL_UNSIGNED_BYTE, texels.rgba8.data());
    else
        glTextureSubImage2D(name, 0, 0, 0, texels.width, texels.height, GL_RGBA, GL_FLOAT, texels.rgba.data());
    if (mips) glGenerateTextureMipmap(name); // 2×2 box levels, sizes floored
    glTextureParameteri(name, GL_TEXTURE_WRAP_S, GLint(wrapOf(texture.wrapS)));
    glTextureParameteri(name, GL_TEXTURE_WRAP_T, GLint(wrapOf(texture.wrapT)));
    const float border[4] = {float(texture.borderColor[0]), float(texture.borderColor[1]), float(texture.borderColor[2]), float(texture.borderColor[3])};
    glTextureParameterfv(name, GL_TEXTURE_BORDER_COLOR, border);
    GLint minFilter = texture.filter == Filter::Nearest ? GL_NEAREST : mips ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR;
    glTextureParameteri(name, GL_TEXTURE_MIN_FILTER, minFilter);
    glTextureParameteri(name, GL_TEXTURE_MAG_FILTER, texture.filter == Filter::Nearest ? GL_NEAREST : GL_LINEAR);
    if (texture.anisotropy > 1) glTextureParameterf(name, 0x84FE /* GL_TEXTURE_MAX_ANISOTROPY */, float(texture.anisotropy));
    return tex;
}

// One object's draw call, with its winding and culling.
void draw(const GpuMesh& gpu, Cull cull, bool mirrored) {
    // A mirroring transform turns the outside's counter-clockwise into clockwise.
    glFrontFace(mirrored ? GL_CW : GL_CCW);
    if (cull == Cull::None) {
        glDisable(GL_CULL_FACE);
    } else {
        glEnable(GL_CULL_FACE);
        glCullFace(cull == Cull::Back ? GL_BACK : GL_FRONT);
    }
    glBindVertexArray(gpu.vao.get());
    if (gpu.indexed)
        glDrawElements(GL_TRIANGLES, gpu.count, GL_UNSIGNED_INT, nullptr);
    else
        glDrawArrays(GL_TRIANGLES, 0, gpu.count);
}

bool isZero(const Vec3& v) {
    return v[0] == 0 && v[1] == 0 && v[2] == 0;
}

const char* shadingDefine(ShadingMode mode) {
    switch (mode) {
    case ShadingMode::Flat:
        return "SHADING_FLAT";
    case ShadingMode::Gouraud:
        return "SHADING_GOURAUD";
    case ShadingMode::Phong:
        return "SHADING_PHONG";
    case ShadingMode::Unlit:
        return "SHADING_UNLIT";
    case ShadingMode::Normals:
        return "SHADING_NORMALS";
    case ShadingMode::Toon:
        return "SHADING_TOON";
    }
    return "SHADING_UNLIT";
}

// The defines that specialise the shaders for one object: code runs only for what it uses.
std::string definesFor(const Scene& scene, const FramePlan& plan, const PlannedObject& planned) {
    const Object& object = scene.objects[planned.index];
    ShadingMode mode = scene.shadingOf(object);
    const Material& material = scene.materialOf(object);
    bool lit = mode == ShadingMode::Flat || mode == ShadingMode::Gouraud || mode == ShadingMode::Phong || mode == ShadingMode::Toon;
    std::string d = std::string("#define ") + shadingDefine(mode) + "\n";
    size_t lights = lit ? plan.lights.size() : 0;
    d += "#define NUM_LIGHTS " + std::to_string(lights) + "\n";
    if (lights > 0 && !isZero(material.specular) && mode != ShadingMode::Toon) d += "#define HAS_SPECULAR\n";
    if (scene.specularModel == SpecularModel::Blinn) d += "#define SPECULAR_BLINN\n";
    if (plan.orthographic) d += "#define ORTHOGRAPHIC\n";
    auto any = [&](auto predicate) { return std::any_of(plan.lights.begin(), plan.lights.end(), predicate); };
    auto all = [&](auto predicate) { return std::all_of(plan.lights.begin(), plan.lights.end(), predicate); };
    auto directional = [](const PlannedLight& l) { return l.type == LightType::Directional; };
    // Light code only for what the scene's lights use: one unattenuated point light runs no
    // attenuation, spot or directional code.
    if (any([](const PlannedLight& l) { return l.ambient != glm::dvec3(0.0); })) d += "#define HAS_LIGHT_AMBIENT\n";
    if (any([](const PlannedLight& l) { return l.type == LightType::Spot; })) d += "#define HAS_SPOT_LIGHTS\n";
    if (any([](const PlannedLight& l) { return l.type != LightType::Directional && l.attenuation != glm::dvec3(1, 0, 0); })) d += "#define HAS_ATTENUATION\n";
    if (all(directional)) d += "#define ALL_DIRECTIONAL\n";
    if (all([&](const PlannedLight& l) { return !directional(l); })) d += "#define ALL_POSITIONAL\n";
    if (scene.output.colorSpace == ColorSpace::Srgb) d += "#define SRGB_OUTPUT\n";
    if (!planned.mesh->colors.empty() && material.vertexColors == VertexColors::Multiply) d += "#define HAS_VERTEX_COLORS\n";
    Texturing t = texturingOf(scene, planned);
    if (t.faceAttributes) d += "#define FACE_ATTRIBUTES\n";
    if (t.textured) {
        d += "#define HAS_TEXTURE\n";
        const char* combine[] = {"COMBINE_MODULATE", "COMBINE_REPLACE", "COMBINE_BLEND", "COMBINE_DECAL"};
        d += std::string("#define ") + combine[int(material.combine)] + "\n";
        if (scene.separateSpecular) d += "#define SEPARATE_SPECULAR\n";
        if (t.fragment) {
            const char* type[] = {"MAPPING_GIVEN", "MAPPING_PLANAR", "MAPPING_CYLINDRICAL", "MAPPING_SPHERICAL", "MAPPING_BOX"};
            d += std::string("#define MAPPING_FRAGMENT\n#define ") + type[int(t.mapping.type)] + "\n";
            d += "#define MAPPING_AXIS " + std::to_string(t.mapping.axis == Axis::X ? 0 : t.mapping.axis == Axis::Y ? 1 : 2) + "\n";
        }
    }
    return d;
}

void setVec3(GLuint program, GLint location, const glm::dvec3& v) {
    if (location >= 0) glProgramUniform3f(program, location, float(v.x), float(v.y), float(v.z));
}

void setVec3(GLuint program, GLint location, const Vec3& v) {
    setVec3(program, location, glm::dvec3(v[0], v[1], v[2]));
}

// IEC 61966-2-1 encode of a linear value in [0, 1].
double srgbEncode(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

uint8_t quantize(double c) {
    return uint8_t(std::floor(255.0 * std::clamp(c, 0.0, 1.0) + 0.5));
}

double halfToDouble(uint16_t h) {
    int exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
    double magnitude = exponent == 0 ? std::ldexp(mantissa, -24) : exponent == 31 ? (mantissa ? NAN : HUGE_VAL) : std::ldexp(1024 + mantissa, exponent - 25);
    return h & 0x8000 ? -magnitude : magnitude;
}

// The output level of every half-float value c of an opaque pixel, in both colour spaces:
// quantize(c) and quantize(srgbEncode(c)) over c clamped to [0, 1], as the per-pixel code
// computes them, so a lookup gives the same bytes. 256 marks a NaN.
struct HalfLevels {
    uint16_t linear[65536], srgb[65536];
    HalfLevels() {
        for (uint32_t h = 0; h < 65536; ++h) {
            double c = halfToDouble(uint16_t(h));
            bool nan = std::isnan(c);
            c = std::clamp(nan ? 0.0 : c, 0.0, 1.0);
            linear[h] = nan ? 256 : quantize(c);
            srgb[h] = nan ? 256 : quantize(srgbEncode(c));
        }
    }
};

} // namespace

struct GlRenderer::Target {
    int width = 0, height = 0, samples = 1;
    GLenum format = 0;
    gl::Framebuffer fbo, resolved;
    gl::Renderbuffer color, depth, resolvedColor;

    size_t bytes() const {
        size_t pixels = size_t(width) * height, texel = format == GL_RGBA8 ? 4 : 8;
        return pixels * samples * (texel + 4) + (samples > 1 ? pixels * texel : 0);
    }
};

// What GlRenderer keeps across renders (setCacheBudget). Keys are the full content: a mesh's
// definition (its primitive parameters, or its arrays' bytes), a texture's source and sampling.
struct GlRenderer::Caches {
    struct Entry {
        std::shared_ptr<const MeshData> mesh; // mesh entries, and the mesh a GPU mesh was made from (kept alive: its address is in the key)
        std::optional<GpuMesh> gpu;           // GPU mesh entries
        std::optional<gl::Texture> texture;   // texture entries
        int width = 0, height = 0;            // texture entries: the texels' size
        size_t bytes = 0;
    };
    size_t budget = size_t(128) << 20, bytes = 0;
    std::list<std::pair<std::string, Entry>> lru;                        // most recent first
    std::unordered_map<std::string_view, decltype(lru)::iterator> index; // views the keys in `lru`
    CacheStats stats;

    Entry* find(const std::string& key) {
        auto it = index.find(key);
        if (it == index.end()) return nullptr;
        lru.splice(lru.begin(), lru, it->second);
        return &it->second->second;
    }
    Entry& insert(std::string key, Entry entry) {
        if (auto it = index.find(key); it != index.end()) { // replaced: one entry per key
            bytes -= it->second->second.bytes;
            auto old = it->second;
            index.erase(it);
            lru.erase(old);
        }
        entry.bytes += key.size() + 128;
        bytes += entry.bytes;
        lru.emplace_front(std::move(key), std::move(entry));
        index[lru.front().first] = lru.begin();
        return lru.front().second;
    }
    // After a frame: what the frame used stays if it fits, oldest out first.
    void trim() {
        while (bytes > budget && !lru.empty()) {
            bytes -= lru.back().second.bytes;
            index.erase(std::string_view(lru.back().first));
            lru.pop_back();
            ++stats.evictions;
        }
    }
};

namespace {

template <class T> void appendBytes(std::string& key, const std::vector<T>& v) {
    size_t n = v.size();
    key.append(reinterpret_cast<const char*>(&n), sizeof n);
    key.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

template <class T> void appendValue(std::string& key, const T& value) {
    key.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// A mesh's definition as bytes; empty for a mesh file (read before rendering, never here).
std::string meshKey(const Mesh& mesh) {
    std::string key;
    appendValue(key, mesh.computeNormals.has_value() ? int(*mesh.computeNormals) : -1);
    appendValue(key, mesh.normalWeighting);
    appendValue(key, mesh.creaseAngle);
    if (auto* p = std::get_if<Primitive>(&mesh.source)) {
        key += "primitive";
        appendValue(key, p->kind);
        for (double v : {p->radius, p->height, p->size, p->tube}) appendValue(key, v);
        for (int v : {p->slices, p->stacks, p->subdivisions, int(p->caps)}) appendValue(key, v);
    } else if (auto* m = std::get_if<InlineMesh>(&mesh.source)) {
        key += "inline";
        appendBytes(key, m->positions);
        appendBytes(key, m->indices);
        appendBytes(key, m->normals);
        appendBytes(key, m->uvs);
        appendBytes(key, m->colors);
    } else {
        return {};
    }
    return key;
}

// A texture's source and sampling as bytes, for one output colour space.
std::string textureKey(const Texture& texture, bool srgbOutput) {
    std::string key = "texture";
    appendValue(key, texture.source.index());
    if (auto* image = std::get_if<ImageSource>(&texture.source)) {
        appendValue(key, image->dataUri.size());
        key += image->dataUri;
        key += image->bytes;
    } else if (auto* texels = std::get_if<TexelSource>(&texture.source)) {
        appendValue(key, texels->width), appendValue(key, texels->height);
        appendBytes(key, texels->rgba8);
    } else if (auto* checker = std::get_if<CheckerSource>(&texture.source)) {
        for (int v : {checker->width, checker->height, checker->cellsX, checker->cellsY}) appendValue(key, v);
        appendValue(key, checker->color0), appendValue(key, checker->color1);
    } else if (auto* grid = std::get_if<UvGridSource>(&texture.source)) {
        appendValue(key, grid->width), appendValue(key, grid->height);
    } else {
        return {};
    }
    appendValue(key, texture.wrapS), appendValue(key, texture.wrapT), appendValue(key, texture.borderColor);
    appendValue(key, texture.filter), appendValue(key, texture.anisotropy), appendValue(key, srgbOutput);
    return key;
}

size_t meshBytes(const MeshData& m) {
    return (m.positions.size() + m.normals.size() + m.uvs.size() + m.colors.size()) * sizeof(float) + m.indices.size() * sizeof(uint32_t);
}

} // namespace

GlRenderer::GlRenderer() : caches_(std::make_unique<Caches>()) {}
GlRenderer::~GlRenderer() = default;

void GlRenderer::setCacheBudget(size_t bytes) {
    caches_->budget = bytes;
    caches_->trim();
}

GlRenderer::CacheStats GlRenderer::cacheStats() const {
    CacheStats s = caches_->stats;
    s.bytes = caches_->bytes;
    s.budget = caches_->budget;
    return s;
}

GlRenderer::Target* GlRenderer::target(int width, int height, int samples, unsigned format) {
    if (target_ && target_->width == width && target_->height == height && target_->samples == samples && target_->format == format) return target_.get();
    target_.reset(); // free the old one first: both at once may not fit
    auto t = std::make_unique<Target>();
    t->width = width, t->height = height, t->samples = samples, t->format = format;
    const bool msaa = samples > 1;
    t->fbo = gl::createFramebuffer();
    t->color = gl::createRenderbuffer(), t->depth = gl::createRenderbuffer();
    glNamedRenderbufferStorageMultisample(t->color.get(), msaa ? samples : 0, format, width, height);
    glNamedRenderbufferStorageMultisample(t->depth.get(), msaa ? samples : 0, GL_DEPTH_COMPONENT32F, width, height);
    glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->color.get());
    glNamedFramebufferRenderbuffer(t->fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->depth.get());
    if (msaa) {
        t->resolved = gl::createFramebuffer();
        t->resolvedColor = gl::createRenderbuffer();
        glNamedRenderbufferStorage(t->resolvedColor.get(), format, width, height);
        glNamedFramebufferRenderbuffer(t->resolved.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->resolvedColor.get());
    }
    if (glGetError() == GL_OUT_OF_MEMORY || glCheckNamedFramebufferStatus(t->fbo.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE ||
        (msaa && glCheckNamedFramebufferStatus(t->resolved.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE))
        return nullptr;
    target_ = std::move(t);
    return target_.get();
}

std::string GlRenderer::description() const {
    return context_.renderer() + " via EGL " + context_.platform();
}

const GlRenderer::Program& GlRenderer::program(const std::string& defines, bool objectDepth) {
    assert(context_.onOwningThread() && "GL called off the thread that owns the context");
    std::string key = (objectDepth ? "// object depth\n" : "") + defines;
    auto it = programs_.find(key);
    if (it != programs_.end()) return *it->second;
    std::string header = "#version 450 core\n" + defines + "#line 1\n";
    gl::Shader vs = compile(GL_VERTEX_SHADER, objectDepth ? header + shaders::objectDepthVert : header + shaders::lighting + shaders::sceneVert);
    gl::Shader fs =
        compile(GL_FRAGMENT_SHADER, objectDepth ? header + shaders::objectDepthFrag : header + shaders::lighting + shaders::mapping + shaders::sceneFrag);
    auto p = std::make_unique<Program>();
    p->program = gl::Program(glCreateProgram());
    GLuint id = p->program.get();
    glAttachShader(id, vs.get());
    glAttachShader(id, fs.get());
    glLinkProgram(id);
    GLint ok = 0;
    glGetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(id, sizeof log, nullptr, log);
        throw std::logic_error(std::string("program link failed: ") + log);
    }
    auto loc = [&](const char* name) { return glGetUniformLocation(id, name); };
    p->modelFromEye = loc("uModelFromEye");
    p->normalMatrix = loc("uNormalMatrix");
    p->viewProjection = loc("uViewProjection");
    p->viewRotation = loc("uViewRotation");
    p->viewDirection = loc("uViewDirection");
    p->ambientLight = loc("uAmbientLight");
    p->shininess = loc("uShininess");
    p->kd = loc("uKd");
    p->ka = loc("uKa");
    p->ks = loc("uKs");
    p->emission = loc("uEmission");
    p->lightPosition = loc("uLightPosition");
    p->lightDirection = loc("uLightDirection");
    p->lightColor = loc("uLightColor");
    p->lightAmbient = loc("uLightAmbient");
    p->lightAttenuation = loc("uLightAttenuation");
    p->lightSpot = loc("uLightSpot");
    p->toonThreshold = loc("uToonThreshold");
    p->toonHighlightThreshold = loc("uToonHighlightThreshold");
    p->toonHighlight = loc("uToonHighlight");
    p->toonShadow = loc("uToonShadow");
    p->object = loc("uObject");
    p->uvScale = loc("uUvScale");
    p->uvOffset = loc("uUvOffset");
    p->blendColor = loc("uBlendColor");
    p->mappingCenter = loc("uMappingCenter");
    p->mappingSize = loc("uMappingSize");
    return *programs_.emplace(key, std::move(p)).first->second;
}

// What one render shares among its views: the scene's GPU meshes and textures, prepared once.
struct GlRenderer::Frame {
    const Scene& scene;
    bool autoCull = true;
    GLuint fbo = 0; // the colour target's, when colour is asked for
    Target* target = nullptr;
    bool eightBit = true, msaa = false;
    using MeshKey = std::tuple<const MeshData*, bool, std::string>;
    std::map<MeshKey, const GpuMesh*> gpuMeshes; // one per (mesh, layout, uvs) the visible objects use
    std::map<std::string, GLuint> textures;      // the visible objects' textures, uploaded

    // The object's own culling, or back faces where that provably changes no pixel (FramePlan.h).
    Cull cullOf(const PlannedObject& o) const { return autoCull && o.autoCull ? Cull::Back : scene.objects[o.index].cull; }
    const GpuMesh& gpuOf(const PlannedObject& o) const {
        Texturing t = texturingOf(scene, o);
        return *gpuMeshes.at(MeshKey{o.mesh, t.faceAttributes, t.uvKey});
    }
};

// The single-sample pass's framebuffer: view depth (R32F), object (R32I), depth, and the normal
// buffer's value (RGBA16: 0.5 + 0.5·N, quantised as the format says by GL's unorm conversion)
// when a frame asked for it.
struct GlRenderer::IdTarget {
    int width = 0, height = 0;
    bool normals = false;
    gl::Framebuffer fbo;
    gl::Renderbuffer depthColor, idColor, depth, normalColor;
};

// The single-sample pass's output, top row first: view depth and object number (plan index + 1)
// per pixel, and the normal buffer's levels (RGBA16) when asked. Depth and normal hold something
// only where the object is not 0 (they are not cleared: nothing reads them elsewhere).
struct GlRenderer::PixelIds {
    std::vector<float> viewDepth;
    std::vector<int32_t> object;
    std::vector<uint16_t> normal;
    bool bottomFirst = false; // rows as glReadPixels gives them (bufferImage reads them so); outlines flip them
    void flip(int width, int height);
};

RenderResult GlRenderer::render(const Scene& scene) {
    assert(context_.onOwningThread() && "GL called off the thread that owns the context");
    RenderResult result;
    const Output& output = scene.output;
    const int width = output.width, height = output.height;
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
    if (width > maxSize || height > maxSize) {
        result.error =
            "output is " + std::to_string(width) + "×" + std::to_string(height) + ", this GL allows at most " + std::to_string(maxSize) + " per side";
        return result;
    }

    auto start = Clock::now();
    Caches& cache = *caches_;
    struct TrimAfter { // whatever this frame returns, the cache is brought back under its budget
        Caches& cache;
        ~TrimAfter() { cache.trim(); }
    } trimAfter{cache};
    MeshCache meshes = buildMeshes(scene, [&](const Mesh& mesh) {
        std::string key = meshKey(mesh);
        if (key.empty() || cache.budget == 0) return buildMeshData(mesh);
        key.insert(0, "mesh ");
        if (Caches::Entry* hit = cache.find(key)) {
            ++cache.stats.meshHits;
            return hit->mesh;
        }
        ++cache.stats.meshMisses;
        std::shared_ptr<const MeshData> built = buildMeshData(mesh);
        Caches::Entry entry;
        entry.mesh = built;
        entry.bytes = meshBytes(*built);
        cache.insert(std::move(key), std::move(entry));
        return built;
    });
    std::map<const MeshData*, std::shared_ptr<const MeshData>> owners;
    for (const auto& [name, data] : meshes) owners[data.get()] = data;
    // One plan per view (format 1.1); everything below the plans is prepared once for all of them.
    const std::vector<View> views = scene.renderedViews();
    std::vector<FramePlan> plans;
    plans.reserve(views.size());
    for (const View& view : views) plans.push_back(planFrame(scene, meshes, view.camera));
    const bool drawAny = std::any_of(plans.begin(), plans.end(), [](const FramePlan& p) { return !p.drawNothing; });
    // The visible objects are the same in every view; only the camera differs.
    const std::vector<PlannedObject>& visible = plans.front().objects;

    Frame f{scene, autoCull_};
    // 8-bit colour is exact where no unpremultiply or colour-space encode follows the resolve;
    // otherwise half floats keep the precision for them (SCENE-FORMAT.md, Output).
    const Vec4& bg = output.background;
    f.eightBit = output.colorSpace == ColorSpace::Linear && bg[3] == 1.0;
    f.msaa = output.samples > 1;
    const bool wantColor = output.wants(Buffer::Color);
    if (wantColor) {
        f.target = target(width, height, output.samples, f.eightBit ? GL_RGBA8 : GL_RGBA16F);
        if (!f.target) {
            result.error = "could not allocate a " + std::to_string(width) + "×" + std::to_string(height) + " framebuffer; the scene is valid, retry later";
            result.errorStatus = 503;
            return result;
        }
        f.fbo = f.target->fbo.get();
    }
    // A large target is not kept for the next frame: the worker would hold its memory while idle.
    struct Release {
        std::unique_ptr<Target>& target;
        ~Release() {
            if (target && target->bytes() > (size_t(64) << 20)) target.reset();
        }
    } release{target_};

    std::vector<GpuMesh> uncachedMeshes; // with no cache: this frame's only
    uncachedMeshes.reserve(visible.size());
    std::vector<gl::Texture> uncachedTextures; // with no cache: this frame's only
    if (drawAny)
        for (const PlannedObject& o : visible) {
            const Object& object = scene.objects[o.index];
            Texturing t = texturingOf(scene, o);
            if (t.textured && t.mapping.type == UvMappingType::Given && o.mesh->uvs.empty()) {
                result.error = "objects/" + std::to_string(o.index) + ": uv_mapping \"given\", but mesh \"" + object.mesh + "\" has no uvs";
                result.errorPointer = "/objects/" + std::to_string(o.index) + (object.uvMapping ? "/uv_mapping/type" : "/mesh");
                return result;
            }
            const std::optional<std::string>& name = scene.materialOf(object).texture;
            if (wantColor && t.textured && !f.textures.count(*name)) {
                const Texture& texture = scene.textures.at(*name);
                const bool srgbOutput = output.colorSpace == ColorSpace::Srgb;
                // Cached by source and sampling; the mip decision needs only the texels' size,
                // which the cache keeps beside them. Mipmaps where any view minifies the texture.
                std::string key = cache.budget ? textureKey(texture, srgbOutput) : std::string();
                auto minifiedAt = [&](int w, int h) {
                    TextureTexels size;
                    size.width = w, size.height = h;
                    return texture.filter == Filter::Trilinear && std::any_of(plans.begin(), plans.end(), [&](const FramePlan& plan) {
                               return !plan.drawNothing && isMinified(scene, plan, *name, size, width, height);
                           });
                };
                if (!key.empty())
                    if (Caches::Entry* size = cache.find("size " + key)) {
                        bool minified = minifiedAt(size->width, size->height);
                        if (Caches::Entry* hit = cache.find(std::string("texture ") + (minified ? "mipmapped " : "single ") + key)) {
                            ++cache.stats.textureHits;
                            result.mipmappedTextures += minified;
                            f.textures.emplace(*name, hit->texture->get());
                        }
                    }
                if (!f.textures.count(*name)) {
                    if (!key.empty()) ++cache.stats.textureMisses;
                    auto decoded = decodeTexture(texture);
                    if (auto* problem = std::get_if<std::string>(&decoded)) {
                        result.error = "textures/" + *name + ": " + *problem;
                        result.errorPointer = "/textures/" + escapePointerToken(*name) + "/source";
                        return result;
                    }
                    const TextureTexels& texels = std::get<TextureTexels>(decoded);
                    bool minified = minifiedAt(texels.width, texels.height);
                    result.mipmappedTextures += minified;
                    gl::Texture uploaded = uploadTexture(texture, texels, srgbOutput, minified);
                    if (key.empty()) {
                        f.textures.emplace(*name, uploaded.get());
                        uncachedTextures.push_back(std::move(uploaded));
                    } else {
                        Caches::Entry size;
                        size.width = texels.width, size.height = texels.height;
                        cache.insert("size " + key, std::move(size));
                        Caches::Entry entry;
                        size_t texel = texels.encoded() && (srgbOutput || texture.filter == Filter::Nearest) ? 4 : 8;
                        entry.bytes = size_t(texels.width) * texels.height * texel * (minified ? 4 : 3) / 3;
                        entry.texture = std::move(uploaded);
                        f.textures.emplace(*name, entry.texture->get());
                        cache.insert(std::string("texture ") + (minified ? "mipmapped " : "single ") + key, std::move(entry));
                    }
                }
            }
            Frame::MeshKey key{o.mesh, t.faceAttributes, t.uvKey};
            if (f.gpuMeshes.count(key)) continue;
            if (cache.budget == 0) {
                uncachedMeshes.push_back(upload(*o.mesh, t));
                f.gpuMeshes.emplace(key, &uncachedMeshes.back());
                continue;
            }
            // The mesh's address is part of the key: the entry keeps the mesh alive, so no other can take it.
            std::string gpuKey = "gpu " + std::to_string(reinterpret_cast<uintptr_t>(o.mesh)) + " " + std::to_string(t.faceAttributes) + " " + t.uvKey;
            Caches::Entry* entry = cache.find(gpuKey);
            if (!entry) {
                Caches::Entry fresh;
                fresh.mesh = owners.at(o.mesh);
                fresh.gpu = upload(*o.mesh, t);
                fresh.bytes = meshBytes(*o.mesh) * (t.faceAttributes ? 3 : 1);
                entry = &cache.insert(std::move(gpuKey), std::move(fresh));
            }
            f.gpuMeshes.emplace(key, &*entry->gpu);
        }
    glFinish();
    result.timings.uploadMs = msSince(start);

    const bool extraBuffers = output.wants(Buffer::Depth) || output.wants(Buffer::Normal) || output.wants(Buffer::ObjectId);
    for (size_t v = 0; v < views.size(); ++v) {
        const FramePlan& plan = plans[v];
        start = Clock::now();
        // Toon outlines need the single-sample view depth and object of every pixel, as the extra
        // buffers do. A single-sample colour pass writes them itself, beside the colour (the
        // same triangles, positions and depth test: the same pixels); with MSAA, or without
        // colour, one more pass writes all of them at once. Either only when asked for.
        std::vector<int> outlineWidthOf(plan.objects.size() + 1, 0);
        bool outlines = false;
        for (size_t k = 0; k < plan.objects.size() && !plan.drawNothing && wantColor; ++k) {
            const Object& object = scene.objects[plan.objects[k].index];
            if (scene.shadingOf(object) != ShadingMode::Toon) continue;
            outlineWidthOf[k + 1] = scene.materialOf(object).toon.outlineWidth;
            outlines |= outlineWidthOf[k + 1] > 0;
        }
        const bool normals = output.wants(Buffer::Normal);
        const bool idsInColourPass = wantColor && !f.msaa && !plan.drawNothing && (outlines || extraBuffers);
        PixelIds ids;
        if (wantColor) drawColor(f, plan, idsInColourPass ? &idTarget(width, height, normals) : nullptr, normals);
        if (idsInColourPass) {
            ids = readPixelIds(f.fbo, GL_COLOR_ATTACHMENT1, normals, width, height);
            // Back to the colour alone, for readColor and the next frame.
            for (GLenum a : {GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3}) glNamedFramebufferRenderbuffer(f.fbo, a, GL_RENDERBUFFER, 0);
            glNamedFramebufferDrawBuffer(f.fbo, GL_COLOR_ATTACHMENT0);
            glNamedFramebufferReadBuffer(f.fbo, GL_COLOR_ATTACHMENT0);
            releaseLargeIdTarget();
        } else if (outlines || extraBuffers) {
            ids = drawPixelIds(f, plan, normals);
        }
        glFinish();
        result.timings.drawMs += msSince(start);

        start = Clock::now();
        RenderedView rendered;
        rendered.name = views[v].name;
        if (!plan.drawNothing || views[v].camera.near) rendered.near = plan.near;
        if (!plan.drawNothing || views[v].camera.far) rendered.far = plan.far;
        for (Buffer buffer : output.buffers) {
            RenderedImage out{buffer, {}};
            if (buffer == Buffer::Color) {
                out.image = readColor(f, result);
                if (outlines) ids.flip(width, height), paintOutlines(scene, plan, ids, outlineWidthOf, out.image);
            } else {
                out.image = bufferImage(buffer, plan, ids, width, height);
            }
            rendered.images.push_back(std::move(out));
        }
        result.timings.readbackMs += msSince(start);
        result.views.push_back(std::move(rendered));
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (glGetError() == GL_OUT_OF_MEMORY) result.error = "the GL ran out of memory during the render";
    if (!scene.severalImages()) {
        result.image = std::move(result.views.front().images.front().image);
        result.views.clear();
    }
    return result;
}

void GlRenderer::drawColor(const Frame& f, const FramePlan& plan, IdTarget* extras, bool extraNormals) {
    const Scene& scene = f.scene;
    const Vec4& bg = scene.output.background;
    glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
    glViewport(0, 0, scene.output.width, scene.output.height);
    // Premultiplied, so that the MSAA resolve averages coverage as the format says.
    glClearColor(float(bg[0] * bg[3]), float(bg[1] * bg[3]), float(bg[2] * bg[3]), float(bg[3]));
    // Reversed depth (see FramePlan): clear to 0, nearer is greater. GREATER rejects ties as LESS
    // does, so the format's "depth test LESS, objects in array order" holds.
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glClearDepth(0.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    std::string extraDefines;
    if (extras) {
        // The single-sample pass's attachments beside the colour; only the object is cleared
        // (0: the background), as that pass does. glClear left them alone: it ran first.
        glNamedFramebufferRenderbuffer(f.fbo, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, extras->depthColor.get());
        glNamedFramebufferRenderbuffer(f.fbo, GL_COLOR_ATTACHMENT2, GL_RENDERBUFFER, extras->idColor.get());
        if (extraNormals) glNamedFramebufferRenderbuffer(f.fbo, GL_COLOR_ATTACHMENT3, GL_RENDERBUFFER, extras->normalColor.get());
        const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
        glNamedFramebufferDrawBuffers(f.fbo, extraNormals ? 4 : 3, buffers);
        const GLint background[] = {0, 0, 0, 0};
        glClearBufferiv(GL_COLOR, 2, background);
        extraDefines = extraNormals ? "#define EXTRA_BUFFERS\n#define WRITE_NORMAL\n" : "#define EXTRA_BUFFERS\n";
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    if (f.msaa)
        glEnable(GL_MULTISAMPLE);
    else
        glDisable(GL_MULTISAMPLE);
    if (plan.drawNothing) return;

    glm::dmat4 viewProjection = plan.projection * plan.viewRotation;
    glm::mat4 viewProjectionF(viewProjection);
    glm::mat3 viewRotationF(glm::dmat3(plan.viewRotation));
    for (const PlannedObject& o : plan.objects) {
        const Object& object = scene.objects[o.index];
        const Material& material = scene.materialOf(object);
        ShadingMode mode = scene.shadingOf(object);
        const Program& p = program(definesFor(scene, plan, o) + extraDefines);
        GLuint id = p.program.get();
        glUseProgram(id);
        if (extras) glProgramUniform1i(id, p.object, GLint(&o - plan.objects.data() + 1));
        glm::mat4 modelFromEye(o.modelFromEye);
        glm::mat3 normalMatrix(o.normalMatrix);
        glProgramUniformMatrix4fv(id, p.modelFromEye, 1, GL_FALSE, glm::value_ptr(modelFromEye));
        glProgramUniformMatrix3fv(id, p.normalMatrix, 1, GL_FALSE, glm::value_ptr(normalMatrix));
        glProgramUniformMatrix4fv(id, p.viewProjection, 1, GL_FALSE, glm::value_ptr(viewProjectionF));
        if (p.viewRotation >= 0) glProgramUniformMatrix3fv(id, p.viewRotation, 1, GL_FALSE, glm::value_ptr(viewRotationF));
        setVec3(id, p.viewDirection, plan.viewDirection);
        setVec3(id, p.ambientLight, plan.ambientLight);
        if (p.shininess >= 0) glProgramUniform1f(id, p.shininess, float(material.shininess));
        setVec3(id, p.kd, material.diffuse);
        setVec3(id, p.ka, material.ambientColor());
        setVec3(id, p.ks, material.specular);
        setVec3(id, p.emission, material.emission);
        if (mode == ShadingMode::Toon) {
            const Toon& toon = material.toon;
            Vec3 shadow = material.toonShadow();
            glProgramUniform1f(id, p.toonThreshold, float(toon.threshold));
            glProgramUniform1f(id, p.toonHighlightThreshold, float(toon.highlightThreshold));
            setVec3(id, p.toonHighlight, toon.highlight);
            setVec3(id, p.toonShadow, shadow);
        }
        for (size_t i = 0; i < plan.lights.size(); ++i) {
            const PlannedLight& l = plan.lights[i];
            // Element i of a uniform array; an array the shader does not use stays at −1.
            auto element = [i](GLint location) { return location < 0 ? -1 : location + GLint(i); };
            bool directional = l.type == LightType::Directional;
            glProgramUniform4f(id, element(p.lightPosition), float(l.position.x), float(l.position.y), float(l.position.z), directional ? 0.0f : 1.0f);
            setVec3(id, element(p.lightDirection), l.direction);
            setVec3(id, element(p.lightColor), l.color);
            setVec3(id, element(p.lightAmbient), l.ambient);
            setVec3(id, element(p.lightAttenuation), l.attenuation);
            glProgramUniform2f(id, element(p.lightSpot), float(l.cosCutoff), float(l.exponent));
        }
        if (material.texture && f.textures.count(*material.texture)) {
            Texturing t = texturingOf(scene, o);
            glBindTextureUnit(0, f.textures.at(*material.texture));
            glProgramUniform2f(id, p.uvScale, float(t.mapping.scale[0]), float(t.mapping.scale[1]));
            glProgramUniform2f(id, p.uvOffset, float(t.mapping.offset[0]), float(t.mapping.offset[1]));
            setVec3(id, p.blendColor, material.blendColor);
            MappingFrame frame = mappingFrameOf(t.mapping, *o.mesh);
            setVec3(id, p.mappingCenter,
                    glm::dvec3(frame.center[0] - o.mesh->origin[0], frame.center[1] - o.mesh->origin[1], frame.center[2] - o.mesh->origin[2]));
            setVec3(id, p.mappingSize, glm::dvec3(frame.size[0], frame.size[1], frame.size[2]));
        }
        draw(f.gpuOf(o), f.cullOf(o), o.mirrored);
    }
    glBindVertexArray(0);
}

GlRenderer::IdTarget& GlRenderer::idTarget(int width, int height, bool normals) {
    // Kept for the next frame of the same size, as the colour target is.
    if (!idTarget_ || idTarget_->width != width || idTarget_->height != height || (normals && !idTarget_->normals)) {
        idTarget_.reset();
        auto t = std::make_unique<IdTarget>();
        t->width = width, t->height = height, t->normals = normals;
        t->fbo = gl::createFramebuffer();
        t->depthColor = gl::createRenderbuffer(), t->idColor = gl::createRenderbuffer(), t->depth = gl::createRenderbuffer();
        glNamedRenderbufferStorage(t->depthColor.get(), GL_R32F, width, height);
        glNamedRenderbufferStorage(t->idColor.get(), GL_R32I, width, height);
        glNamedRenderbufferStorage(t->depth.get(), GL_DEPTH_COMPONENT32F, width, height);
        glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->depthColor.get());
        glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, t->idColor.get());
        glNamedFramebufferRenderbuffer(t->fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->depth.get());
        if (normals) {
            t->normalColor = gl::createRenderbuffer();
            glNamedRenderbufferStorage(t->normalColor.get(), GL_RGBA16, width, height);
            glNamedFramebufferRenderbuffer(t->fbo.get(), GL_COLOR_ATTACHMENT2, GL_RENDERBUFFER, t->normalColor.get());
        }
        idTarget_ = std::move(t);
    }
    return *idTarget_;
}

void GlRenderer::releaseLargeIdTarget() {
    // A large one is not kept: the worker would hold its memory while idle.
    if (idTarget_ && size_t(idTarget_->width) * idTarget_->height * (idTarget_->normals ? 28 : 12) > (size_t(64) << 20)) idTarget_.reset();
}

GlRenderer::PixelIds GlRenderer::readPixelIds(unsigned fbo, unsigned first, bool normals, int width, int height) {
    const size_t pixels = size_t(width) * height;
    PixelIds ids;
    ids.viewDepth.resize(pixels);
    ids.object.resize(pixels);
    if (normals) ids.normal.resize(4 * pixels);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    // As glReadPixels gives them, bottom row first: bufferImage reads the rows in the PNG's order,
    // and only outlines flip them (PixelIds::flip).
    auto read = [&](GLenum attachment, GLenum format, GLenum type, auto& out) {
        glNamedFramebufferReadBuffer(fbo, attachment);
        glReadPixels(0, 0, width, height, format, type, out.data());
    };
    read(first, GL_RED, GL_FLOAT, ids.viewDepth);
    read(first + 1, GL_RED_INTEGER, GL_INT, ids.object);
    if (normals) read(first + 2, GL_RGBA, GL_UNSIGNED_SHORT, ids.normal);
    ids.bottomFirst = true;
    return ids;
}

// Top row first, in place.
void GlRenderer::PixelIds::flip(int width, int height) {
    if (!bottomFirst) return;
    auto flipRows = [&](auto& v, size_t perPixel) {
        if (v.empty()) return;
        const std::ptrdiff_t row = std::ptrdiff_t(size_t(width) * perPixel);
        for (int y = 0; y < height / 2; ++y) std::swap_ranges(v.begin() + y * row, v.begin() + (y + 1) * row, v.begin() + (height - 1 - y) * row);
    };
    flipRows(viewDepth, 1), flipRows(object, 1), flipRows(normal, 4);
    bottomFirst = false;
}

GlRenderer::PixelIds GlRenderer::drawPixelIds(const Frame& f, const FramePlan& plan, bool normals) {
    const int width = f.scene.output.width, height = f.scene.output.height;
    if (plan.drawNothing) {
        const size_t pixels = size_t(width) * height;
        PixelIds ids;
        ids.viewDepth.assign(pixels, 0.0f);
        ids.object.assign(pixels, 0);
        if (normals) ids.normal.assign(4 * pixels, 0);
        return ids;
    }
    const gl::Framebuffer& idFbo = idTarget(width, height, normals).fbo;
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glNamedFramebufferDrawBuffers(idFbo.get(), normals ? 3 : 2, buffers);
    glBindFramebuffer(GL_FRAMEBUFFER, idFbo.get());
    glViewport(0, 0, width, height);
    const GLint background[] = {0, 0, 0, 0};
    glClearBufferiv(GL_COLOR, 1, background);
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glClearBufferfi(GL_DEPTH_STENCIL, 0, 0.0f, 0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    glDisable(GL_MULTISAMPLE);
    glm::mat4 viewProjectionF(plan.projection * plan.viewRotation);
    glm::mat3 viewRotationF(glm::dmat3(plan.viewRotation));
    for (size_t k = 0; k < plan.objects.size(); ++k) {
        const PlannedObject& o = plan.objects[k];
        // Flat objects give their face normal; the de-indexed layout they are uploaded in carries it.
        bool face = normals && f.scene.shadingOf(f.scene.objects[o.index]) == ShadingMode::Flat;
        const Program& p = program(normals ? (face ? "#define WRITE_NORMAL\n#define FACE_NORMAL\n" : "#define WRITE_NORMAL\n") : "", true);
        GLuint id = p.program.get();
        glUseProgram(id);
        glProgramUniformMatrix4fv(id, p.viewProjection, 1, GL_FALSE, glm::value_ptr(viewProjectionF));
        setVec3(id, p.viewDirection, plan.viewDirection);
        if (normals) {
            glm::mat3 normalMatrix(o.normalMatrix);
            glProgramUniformMatrix3fv(id, p.normalMatrix, 1, GL_FALSE, glm::value_ptr(normalMatrix));
            glProgramUniformMatrix3fv(id, p.viewRotation, 1, GL_FALSE, glm::value_ptr(viewRotationF));
        }
        glm::mat4 modelFromEye(o.modelFromEye);
        glProgramUniformMatrix4fv(id, p.modelFromEye, 1, GL_FALSE, glm::value_ptr(modelFromEye));
        glProgramUniform1i(id, p.object, GLint(k + 1));
        draw(f.gpuOf(o), f.cullOf(o), o.mirrored);
    }
    glBindVertexArray(0);
    PixelIds ids = readPixelIds(idFbo.get(), GL_COLOR_ATTACHMENT0, normals, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
    releaseLargeIdTarget();
    return ids;
}

Image GlRenderer::readColor(const Frame& f, RenderResult& result) {
    const Output& output = f.scene.output;
    const int width = output.width, height = output.height;
    const Vec4& bg = output.background;
    const bool eightBit = f.eightBit;
    GLuint readFrom = f.fbo;
    if (f.msaa) {
        glBlitNamedFramebuffer(f.fbo, f.target->resolved.get(), 0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        readFrom = f.target->resolved.get();
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, readFrom);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    Image image;
    image.width = width;
    image.height = height;
    image.channels = output.channels;
    image.pixels.resize(size_t(width) * height * output.channels);
    const size_t rowPixels = size_t(width);
    // glReadPixels gives the bottom row first; PNG row 0 is the top. Read in strips of about
    // 1 MiB: one buffer that big stays in the heap, where a whole frame's would be fresh pages
    // (mmap) to fault in on every render.
    const size_t texelBytes = eightBit ? 4 : 4 * sizeof(uint16_t);
    const int stripRows = int(std::clamp<size_t>((size_t(1) << 20) / (rowPixels * texelBytes), 1, size_t(height)));
    std::vector<uint8_t> strip(size_t(stripRows) * rowPixels * texelBytes);
    const bool srgb = output.colorSpace == ColorSpace::Srgb;
    // Half floats are read as stored (no conversion in the driver); an opaque pixel's channels are
    // looked up, a partly covered one (MSAA edges) unpremultiplied in double.
    static const HalfLevels halfLevels;
    const uint16_t* levelOf = srgb ? halfLevels.srgb : halfLevels.linear;
    uint8_t backgroundLevel[3];
    for (int c = 0; c < 3; ++c) backgroundLevel[c] = quantize(srgb ? srgbEncode(std::clamp(bg[c], 0.0, 1.0)) : std::clamp(bg[c], 0.0, 1.0));
    constexpr uint16_t halfOne = 0x3c00;
    for (int y0 = 0; y0 < height; y0 += stripRows) {
        const int rows = std::min(stripRows, height - y0);
        glReadPixels(0, y0, width, rows, GL_RGBA, eightBit ? GL_UNSIGNED_BYTE : GL_HALF_FLOAT, strip.data());
        for (int r = 0; r < rows; ++r) {
            uint8_t* dst = image.pixels.data() + size_t(height - 1 - (y0 + r)) * rowPixels * output.channels;
            if (eightBit) {
                const uint8_t* src = strip.data() + size_t(r) * rowPixels * 4;
                if (output.channels == 4)
                    std::copy(src, src + rowPixels * 4, dst);
                else
                    for (size_t x = 0; x < rowPixels; ++x) dst[3 * x] = src[4 * x], dst[3 * x + 1] = src[4 * x + 1], dst[3 * x + 2] = src[4 * x + 2];
                continue;
            }
            const uint16_t* src = reinterpret_cast<const uint16_t*>(strip.data()) + size_t(r) * rowPixels * 4;
            for (size_t x = 0; x < rowPixels; ++x, src += 4, dst += output.channels) {
                uint16_t alphaBits = src[3];
                bool opaque = alphaBits >= halfOne && alphaBits < 0x7c00; // 1 ≤ a < ∞: clamped to 1, nothing to divide
                if (opaque) {
                    uint16_t l0 = levelOf[src[0]], l1 = levelOf[src[1]], l2 = levelOf[src[2]];
                    if ((l0 | l1 | l2) & 256) ++result.nonFinitePixels, l0 &= 255, l1 &= 255, l2 &= 255;
                    dst[0] = uint8_t(l0), dst[1] = uint8_t(l1), dst[2] = uint8_t(l2);
                    if (output.channels == 4) dst[3] = 255;
                    continue;
                }
                auto nonFinite = [](uint16_t h) { return (h & 0x7c00) == 0x7c00; };
                if ((alphaBits & 0x7fff) == 0) { // a = ±0: no coverage, the background's RGB
                    if (nonFinite(src[0]) || nonFinite(src[1]) || nonFinite(src[2])) ++result.nonFinitePixels;
                    std::copy_n(backgroundLevel, 3, dst);
                    if (output.channels == 4) dst[3] = 0;
                    continue;
                }
                double value[4];
                for (int c = 0; c < 4; ++c) value[c] = halfToDouble(src[c]);
                if (!std::isfinite(value[0]) || !std::isfinite(value[1]) || !std::isfinite(value[2]) || !std::isfinite(value[3])) ++result.nonFinitePixels;
                double a = std::clamp(value[3], 0.0, 1.0);
                for (int c = 0; c < 3; ++c) {
                    if (!(a > 0)) {
                        dst[c] = backgroundLevel[c]; // no coverage: background RGB
                        continue;
                    }
                    double v = std::clamp(value[c] / a, 0.0, 1.0); // stored unpremultiplied
                    dst[c] = quantize(srgb ? srgbEncode(v) : v);
                }
                if (output.channels == 4) dst[3] = quantize(a);
            }
        }
    }
    return image;
}

void GlRenderer::paintOutlines(const Scene& scene, const FramePlan& plan, const PixelIds& ids, const std::vector<int>& outlineWidthOf, Image& image) {
    // The outline replaces the resolved colour, covered (alpha 1), in the output colour space.
    const Output& output = scene.output;
    std::vector<int32_t> painted = toonOutline(output.width, output.height, ids.viewDepth, ids.object, outlineWidthOf);
    for (size_t i = 0; i < painted.size(); ++i) {
        if (!painted[i]) continue;
        const Vec3& c = scene.materialOf(scene.objects[plan.objects[size_t(painted[i] - 1)].index]).toon.outline;
        uint8_t* dst = image.pixels.data() + i * output.channels;
        for (int k = 0; k < 3; ++k) dst[k] = quantize(output.colorSpace == ColorSpace::Srgb ? srgbEncode(c[k]) : c[k]);
        if (output.channels == 4) dst[3] = 255;
    }
}

// A 16-bit buffer image from the single-sample pass (SCENE-FORMAT.md, output.buffers).
Image GlRenderer::bufferImage(Buffer buffer, const FramePlan& plan, const PixelIds& ids, int width, int height) {
    Image image;
    image.width = width;
    image.height = height;
    image.bitDepth = 16;
    image.channels = buffer == Buffer::Normal ? 3 : 1;
    const size_t pixels = size_t(width) * height;
    image.pixels.resize(pixels * image.pixelBytes());
    auto level = [](double x) { return uint16_t(std::clamp(std::floor(65535.0 * x + 0.5), 0.0, 65535.0)); };
    uint8_t* out = image.pixels.data();
    auto put = [&out](uint16_t v) { *out++ = uint8_t(v >> 8), *out++ = uint8_t(v); };
    // The output is top row first; the ids may be bottom first.
    for (int y = 0; y < height; ++y) {
        const size_t row = size_t(ids.bottomFirst ? height - 1 - y : y) * size_t(width);
        for (size_t i = row; i < row + size_t(width); ++i) {
            const int32_t k = ids.object[i];
            switch (buffer) {
            case Buffer::Depth:
                put(k == 0 ? 65535 : level((double(ids.viewDepth[i]) - plan.near) / (plan.far - plan.near)));
                break;
            case Buffer::ObjectId:
                put(k == 0 ? 0 : uint16_t(plan.objects[size_t(k - 1)].index + 1));
                break;
            case Buffer::Normal: {
                if (k == 0) {
                    put(0), put(0), put(0);
                    break;
                }
                for (int c = 0; c < 3; ++c) put(ids.normal[4 * i + size_t(c)]);
                break;
            }
            case Buffer::Color:
                break;
            }
        }
    }
    return image;
}

} // namespace trompe
