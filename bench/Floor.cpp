// floor [--frames N] [--size S]: the raw EGL floor for S1 (../shared/bench/s1.json): the least a
// direct program does for that scene, in one process with one context: the 64×32 sphere in one
// buffer, one hard-coded Phong program (no culling), an RGBA8 + depth framebuffer, then per frame
// clear, draw, glFinish, glReadPixels, flip and a libspng encode (filter none, zlib level 1, as
// Trompe's "fast"). Prints the median and 90th percentile per frame over N warm frames, and the
// stages; bench/s1.sh runs it beside Trompe and three.js.
#include "renderer/EglContext.h"
#include "renderer/Geometry.h"
#include "renderer/Gl.h"

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <spng.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace trompe::bench {
extern const char* const minimalVert;
extern const char* const minimalFrag;
} // namespace trompe::bench

using namespace trompe;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

gl::Shader compile(GLenum stage, const char* source) {
    gl::Shader s(glCreateShader(stage));
    glShaderSource(s.get(), 1, &source, nullptr);
    glCompileShader(s.get());
    return s;
}

size_t encodeSpng(const std::vector<uint8_t>& rgba, int size) {
    spng_ctx* ctx = spng_ctx_new(SPNG_CTX_ENCODER);
    spng_set_option(ctx, SPNG_ENCODE_TO_BUFFER, 1);
    spng_set_option(ctx, SPNG_FILTER_CHOICE, SPNG_DISABLE_FILTERING);
    spng_set_option(ctx, SPNG_IMG_COMPRESSION_LEVEL, 1);
    spng_ihdr ihdr{};
    ihdr.width = uint32_t(size);
    ihdr.height = uint32_t(size);
    ihdr.bit_depth = 8;
    ihdr.color_type = SPNG_COLOR_TYPE_TRUECOLOR_ALPHA;
    spng_set_ihdr(ctx, &ihdr);
    int error = spng_encode_image(ctx, rgba.data(), rgba.size(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE);
    size_t length = 0;
    void* png = error ? nullptr : spng_get_png_buffer(ctx, &length, &error);
    std::free(png);
    spng_ctx_free(ctx);
    return error ? 0 : length;
}

} // namespace

int main(int argc, char** argv) {
    int frames = 100, size = 512;
    for (int i = 1; i + 1 < argc; ++i) {
        if (!std::strcmp(argv[i], "--frames")) frames = std::max(1, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--size")) size = std::max(16, std::atoi(argv[i + 1]));
    }
    auto processStart = Clock::now();
    EglContext context;
    Primitive sphere; // S1's: radius 1, 64×32
    MeshData mesh = tessellate(sphere);
    std::vector<float> data;
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
        data.insert(data.end(), mesh.positions.begin() + 3 * v, mesh.positions.begin() + 3 * v + 3);
        data.insert(data.end(), mesh.normals.begin() + 3 * v, mesh.normals.begin() + 3 * v + 3);
    }
    gl::VertexArray vao = gl::createVertexArray();
    gl::Buffer vbo = gl::createBuffer(), ibo = gl::createBuffer();
    glNamedBufferStorage(vbo.get(), GLsizeiptr(data.size() * 4), data.data(), 0);
    glNamedBufferStorage(ibo.get(), GLsizeiptr(mesh.indices.size() * 4), mesh.indices.data(), 0);
    glVertexArrayVertexBuffer(vao.get(), 0, vbo.get(), 0, 24);
    glVertexArrayElementBuffer(vao.get(), ibo.get());
    for (GLuint a = 0; a < 2; ++a) {
        glEnableVertexArrayAttrib(vao.get(), a);
        glVertexArrayAttribFormat(vao.get(), a, 3, GL_FLOAT, GL_FALSE, a * 12);
        glVertexArrayAttribBinding(vao.get(), a, 0);
    }
    gl::Framebuffer fbo = gl::createFramebuffer();
    gl::Renderbuffer color = gl::createRenderbuffer(), depth = gl::createRenderbuffer();
    glNamedRenderbufferStorage(color.get(), GL_RGBA8, size, size);
    glNamedRenderbufferStorage(depth.get(), GL_DEPTH_COMPONENT32F, size, size);
    glNamedFramebufferRenderbuffer(fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color.get());
    glNamedFramebufferRenderbuffer(fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.get());
    gl::Shader vs = compile(GL_VERTEX_SHADER, bench::minimalVert), fs = compile(GL_FRAGMENT_SHADER, bench::minimalFrag);
    gl::Program program(glCreateProgram());
    GLuint p = program.get();
    glAttachShader(p, vs.get());
    glAttachShader(p, fs.get());
    glLinkProgram(p);
    glm::mat4 vp = glm::perspective(glm::radians(45.0f), 1.0f, 3.96f, 6.06f) * glm::lookAt(glm::vec3(0, 0, 5), glm::vec3(0), glm::vec3(0, 1, 0));
    glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "uViewProjection"), 1, GL_FALSE, glm::value_ptr(vp));
    glProgramUniform3f(p, glGetUniformLocation(p, "uEye"), 0, 0, 5);
    glProgramUniform3f(p, glGetUniformLocation(p, "uLight"), 3, 3, 5);
    glProgramUniform3f(p, glGetUniformLocation(p, "uKd"), 0.8f, 0.3f, 0.3f);
    glProgramUniform3f(p, glGetUniformLocation(p, "uKs"), 1, 1, 1);
    glProgramUniform1f(p, glGetUniformLocation(p, "uShininess"), 32);
    glProgramUniform3f(p, glGetUniformLocation(p, "uAmbient"), 0, 0, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
    glViewport(0, 0, size, size);
    glClearColor(0, 0, 0, 1);
    glEnable(GL_DEPTH_TEST);
    glUseProgram(p);
    glBindVertexArray(vao.get());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);

    std::vector<uint8_t> pixels(size_t(size) * size * 4), flipped(pixels.size());
    std::vector<double> total, draw, readback, encode;
    size_t bytes = 0;
    double firstFrameMs = 0;
    for (int f = 0; f <= frames; ++f) { // frame 0 is the warm-up (shader compile on first draw)
        auto start = Clock::now();
        glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, nullptr);
        glFinish();
        double d = msSince(start);
        auto t = Clock::now();
        glReadPixels(0, 0, size, size, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        for (int y = 0; y < size; ++y) std::memcpy(flipped.data() + size_t(y) * size * 4, pixels.data() + size_t(size - 1 - y) * size * 4, size_t(size) * 4);
        double r = msSince(t);
        t = Clock::now();
        bytes = encodeSpng(flipped, size);
        double e = msSince(t);
        if (f == 0) {
            firstFrameMs = msSince(processStart);
            continue;
        }
        draw.push_back(d), readback.push_back(r), encode.push_back(e), total.push_back(msSince(start));
    }
    auto median = [](std::vector<double> v) { return std::sort(v.begin(), v.end()), v[v.size() / 2]; };
    auto p90 = [](std::vector<double> v) { return std::sort(v.begin(), v.end()), v[std::min(v.size() - 1, v.size() * 9 / 10)]; };
    std::printf("{\"frames\": %d, \"size\": %d, \"median_ms\": %.3f, \"p90_ms\": %.3f, \"draw_ms\": %.3f, \"readback_ms\": %.3f, \"encode_ms\": %.3f, "
                "\"png_bytes\": %zu, \"first_frame_ms\": %.1f}\n",
                frames, size, median(total), p90(total), median(draw), median(readback), median(encode), bytes, firstFrameMs);
    return 0;
}
