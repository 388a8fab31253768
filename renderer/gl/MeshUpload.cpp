#include "MeshUpload.h"

#include "renderer/UvMapping.h"

#include <glm/glm.hpp>

namespace trompe::gl {

VertexData interleave(const MeshData& mesh, const VertexLayout& layout) {
    VertexData out;
    const bool face = layout.faceAttributes;
    out.hasColors = !mesh.colors.empty(); // read by the shaders only under HAS_VERTEX_COLORS
    out.stride = face ? 18 : 12;
    out.indexed = !face;
    const bool givenUvs = layout.uvs == UvSource::Given && !mesh.uvs.empty();
    const bool cornerUvs = layout.uvs == UvSource::Corners;
    const UvMapping mapping = layout.cornerMapping();
    MappingFrame frame = mappingFrameOf(mapping, mesh);
    std::vector<float>& data = out.floats;
    auto put = [&](size_t v) {
        data.insert(data.end(), mesh.positions.begin() + 3 * v, mesh.positions.begin() + 3 * v + 3);
        data.insert(data.end(), mesh.normals.begin() + 3 * v, mesh.normals.begin() + 3 * v + 3);
        if (out.hasColors)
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
            auto uv = mapUv(mapping, frame, p, {n.x, n.y, n.z});
            data.insert(data.end(), {float(uv[0]), float(uv[1])});
        } else {
            data.insert(data.end(), {0.0f, 0.0f});
        }
    };
    if (face) {
        data.reserve(mesh.indices.size() * size_t(out.stride));
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            glm::dvec3 p[3];
            for (int c = 0; c < 3; ++c) {
                size_t v = mesh.indices[t + size_t(c)];
                p[c] = {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
            }
            glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
            double l = glm::length(n);
            n = l > 0 ? n / l : glm::dvec3(0, 0, 1); // zero-area triangles cover no pixel
            glm::dvec3 centroid = (p[0] + p[1] + p[2]) / 3.0;
            for (int c = 0; c < 3; ++c) {
                put(mesh.indices[t + size_t(c)]);
                data.insert(data.end(), {float(n.x), float(n.y), float(n.z), float(centroid.x), float(centroid.y), float(centroid.z)});
                putUv(mesh.indices[t + size_t(c)], n);
            }
        }
    } else {
        data.reserve(size_t(mesh.vertexCount()) * size_t(out.stride));
        for (uint32_t v = 0; v < mesh.vertexCount(); ++v) put(v), putUv(v, glm::dvec3(0.0));
    }
    return out;
}

GpuMesh upload(const MeshData& mesh, const VertexLayout& layout) {
    VertexData vertices = interleave(mesh, layout);
    GpuMesh gpu;
    gpu.vao = createVertexArray();
    gpu.vertices = createBuffer();
    gpu.hasColors = vertices.hasColors;
    gpu.count = GLsizei(mesh.indices.size());
    gpu.indexed = vertices.indexed;
    if (vertices.indexed) {
        gpu.indices = createBuffer();
        glNamedBufferStorage(gpu.indices.get(), GLsizeiptr(mesh.indices.size() * sizeof(uint32_t)), mesh.indices.data(), 0);
        glVertexArrayElementBuffer(gpu.vao.get(), gpu.indices.get());
    }
    glNamedBufferStorage(gpu.vertices.get(), GLsizeiptr(vertices.floats.size() * sizeof(float)), vertices.floats.data(), 0);
    GLuint vao = gpu.vao.get();
    glVertexArrayVertexBuffer(vao, 0, gpu.vertices.get(), 0, GLsizei(size_t(vertices.stride) * sizeof(float)));
    struct Attribute {
        GLuint location;
        GLint size;
    };
    std::vector<Attribute> attributes = {{0, 3}, {1, 3}, {2, 4}};
    if (!vertices.indexed) attributes.insert(attributes.end(), {{3, 3}, {4, 3}});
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

namespace {

constexpr GLuint kInstanceBinding = 1, kModelLocation = 6, kNormalLocation = 10;
constexpr size_t kInstanceFloats = 25;

} // namespace

Buffer uploadInstances(const FramePlan& plan) {
    if (!plan.instanced) return {};
    std::vector<float> data(plan.objects.size() * kInstanceFloats);
    float* out = data.data();
    for (const PlannedObject& o : plan.objects) {
        const glm::mat4 model(o.modelFromEye);
        const glm::mat3 normal(o.normalMatrix);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) *out++ = model[c][r];
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) *out++ = normal[c][r];
    }
    Buffer buffer = createBuffer();
    glNamedBufferStorage(buffer.get(), GLsizeiptr(data.size() * sizeof(float)), data.data(), 0);
    return buffer;
}

void draw(const GpuMesh& gpu, Cull cull, bool mirrored, const InstanceRun& run) {
    // A mirroring transform turns the outside's counter-clockwise into clockwise.
    glFrontFace(mirrored ? GL_CW : GL_CCW);
    if (cull == Cull::None) {
        glDisable(GL_CULL_FACE);
    } else {
        glEnable(GL_CULL_FACE);
        glCullFace(cull == Cull::Back ? GL_BACK : GL_FRONT);
    }
    const GLuint vao = gpu.vao.get();
    glBindVertexArray(vao);
    if (!run.instanced()) {
        if (gpu.indexed)
            glDrawElements(GL_TRIANGLES, gpu.count, GL_UNSIGNED_INT, nullptr);
        else
            glDrawArrays(GL_TRIANGLES, 0, gpu.count);
        return;
    }
    // The mesh's vertex array is shared (RenderCache): the instance attributes are attached for
    // this call only, so that no other draw reads them and the buffer is not kept alive by it.
    glVertexArrayVertexBuffer(vao, kInstanceBinding, run.buffer, 0, GLsizei(kInstanceFloats * sizeof(float)));
    glVertexArrayBindingDivisor(vao, kInstanceBinding, 1);
    for (GLuint c = 0; c < 7; ++c) {
        const GLuint location = c < 4 ? kModelLocation + c : kNormalLocation + (c - 4);
        const GLuint offset = c < 4 ? 4 * c : 16 + 3 * (c - 4);
        glEnableVertexArrayAttrib(vao, location);
        glVertexArrayAttribFormat(vao, location, c < 4 ? 4 : 3, GL_FLOAT, GL_FALSE, offset * GLuint(sizeof(float)));
        glVertexArrayAttribBinding(vao, location, kInstanceBinding);
    }
    if (gpu.indexed)
        glDrawElementsInstancedBaseInstance(GL_TRIANGLES, gpu.count, GL_UNSIGNED_INT, nullptr, GLsizei(run.count), GLuint(run.first));
    else
        glDrawArraysInstancedBaseInstance(GL_TRIANGLES, 0, gpu.count, GLsizei(run.count), GLuint(run.first));
    for (GLuint c = 0; c < 7; ++c) glDisableVertexArrayAttrib(vao, c < 4 ? kModelLocation + c : kNormalLocation + (c - 4));
    glVertexArrayVertexBuffer(vao, kInstanceBinding, 0, 0, GLsizei(kInstanceFloats * sizeof(float)));
}

} // namespace trompe::gl
