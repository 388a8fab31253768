// stage-timings [--runs N] [--size S] [--slices N] [--minimal-culls] [--fresh-targets] [--stages-only]: per-stage
// timings of a Phong sphere (64×32, or N×N/2) through Trompe's renderer (with --fresh-targets,
// keeping no framebuffer or readback buffer from frame to frame, as before they were kept), beside a minimal direct EGL/GL render of the same scene in the same
// process, the PNG encode under each setting, and the deflate libraries Debian packages on the same
// scanlines (is each setting's as fast as the best?). Medians and 90th percentiles over N warm runs.
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "renderer/EglContext.h"
#include "renderer/Geometry.h"
#include "renderer/Gl.h"
#include "renderer/GlRenderer.h"

#include <OpenImageIO/filesystem.h>
#include <isa-l/igzip_lib.h>
#include <libdeflate.h>
#include <zlib.h>

#include <OpenImageIO/imageio.h>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <malloc.h>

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

struct Stats {
    double median, p90;
};

Stats stats(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 9 / 10)]};
}

int slices = 64;           // the sphere's; stacks = slices / 2
bool minimalCulls = false; // the minimal render culls back faces too (the same culling as Trompe's for a sphere)

std::string sceneJson(int size) {
    return R"({"version": 1, "output": {"width": )" + std::to_string(size) + R"(, "height": )" + std::to_string(size) +
           R"(}, "materials": {"red": {"diffuse": [0.8, 0.3, 0.3], "specular": [1, 1, 1], "shininess": 32}},
           "meshes": {"ball": {"primitive": "sphere", "radius": 1, "slices": )" +
           std::to_string(slices) + R"(, "stacks": )" + std::to_string(slices / 2) + R"(}}, "objects": [{"mesh": "ball", "material": "red"}]})";
}

gl::Shader compile(GLenum stage, const char* source) {
    gl::Shader s(glCreateShader(stage));
    glShaderSource(s.get(), 1, &source, nullptr);
    glCompileShader(s.get());
    return s;
}

// The least a direct GL program does for this scene: one program, one mesh, one FBO, one draw.
struct MinimalTimes {
    double upload, draw, readback;
};

MinimalTimes minimalRender(int size, std::vector<uint8_t>& pixels) {
    MinimalTimes t{};
    auto start = Clock::now();
    Primitive sphere;
    sphere.slices = slices, sphere.stacks = slices / 2;
    static MeshData mesh; // tessellated once (at 1M triangles that is most of a frame)
    if (mesh.indices.empty()) mesh = tessellate(sphere);
    gl::VertexArray vao = gl::createVertexArray();
    gl::Buffer vbo = gl::createBuffer(), ibo = gl::createBuffer();
    std::vector<float> data;
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
        data.insert(data.end(), mesh.positions.begin() + 3 * v, mesh.positions.begin() + 3 * v + 3);
        data.insert(data.end(), mesh.normals.begin() + 3 * v, mesh.normals.begin() + 3 * v + 3);
    }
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
    glFinish();
    t.upload = msSince(start);

    static gl::Program program;
    if (!program) {
        gl::Shader vs = compile(GL_VERTEX_SHADER, bench::minimalVert), fs = compile(GL_FRAGMENT_SHADER, bench::minimalFrag);
        program = gl::Program(glCreateProgram());
        glAttachShader(program.get(), vs.get());
        glAttachShader(program.get(), fs.get());
        glLinkProgram(program.get());
    }
    start = Clock::now();
    GLuint p = program.get();
    glm::mat4 vp = glm::perspective(glm::radians(45.0f), 1.0f, 3.96f, 6.06f) * glm::lookAt(glm::vec3(0, 0, 5), glm::vec3(0), glm::vec3(0, 1, 0));
    glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "uViewProjection"), 1, GL_FALSE, glm::value_ptr(vp));
    glProgramUniform3f(p, glGetUniformLocation(p, "uEye"), 0, 0, 5);
    glProgramUniform3f(p, glGetUniformLocation(p, "uLight"), 3, 3, 5);
    glProgramUniform3f(p, glGetUniformLocation(p, "uKd"), 0.8f, 0.3f, 0.3f);
    glProgramUniform3f(p, glGetUniformLocation(p, "uKs"), 1, 1, 1);
    glProgramUniform1f(p, glGetUniformLocation(p, "uShininess"), 32);
    glProgramUniform3f(p, glGetUniformLocation(p, "uAmbient"), 0.1f, 0.1f, 0.1f);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
    glViewport(0, 0, size, size);
    glClearColor(0, 0, 0, 1);
    // Its own depth state, whatever Trompe's render left (reversed depth: clip control, clear 0, GREATER).
    glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
    glClearDepth(1.0);
    glDepthFunc(GL_LESS);
    // The floor draws every face unless asked (Trompe's last frame may have left culling on).
    if (minimalCulls) {
        glEnable(GL_CULL_FACE);
        glCullFace(GL_BACK);
        glFrontFace(GL_CCW);
    } else {
        glDisable(GL_CULL_FACE);
    }
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glUseProgram(p);
    glBindVertexArray(vao.get());
    glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, nullptr);
    glFinish();
    t.draw = msSince(start);
    start = Clock::now();
    pixels.resize(size_t(size) * size * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, size, size, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
    t.readback = msSince(start);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return t;
}

// OpenImageIO's PNG writer with its own defaults, for comparison with our settings.
// OpenImageIO's PNG writer (libpng + zlib), as the previous build encoded: filter and zlib level
// given, or its defaults (filter < 0). Returns the milliseconds; `size` gets the bytes.
double encodeWithOiio(const Image& image, int filter, int level, size_t& size) {
    auto start = Clock::now();
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    auto out = OIIO::ImageOutput::create("x.png", &proxy);
    OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:UnassociatedAlpha", 1);
    if (filter >= 0) spec.attribute("png:filter", filter);
    if (level >= 0) spec.attribute("png:compressionLevel", level);
    out->open("x.png", spec);
    out->write_image(OIIO::TypeDesc::UINT8, image.pixels.data());
    out->close();
    size = bytes.size();
    return msSince(start);
}

// The scanlines as a setting filters them: filter 2 (up) after the first row, or none.
std::vector<uint8_t> scanlines(const Image& image, bool up) {
    size_t stride = size_t(image.width) * image.pixelBytes();
    std::vector<uint8_t> raw((stride + 1) * image.height);
    for (int y = 0; y < image.height; ++y) {
        const uint8_t* row = image.pixels.data() + y * stride;
        uint8_t* dst = raw.data() + y * (stride + 1);
        dst[0] = up && y ? 2 : 0;
        for (size_t i = 0; i < stride; ++i) dst[1 + i] = uint8_t(row[i] - (up && y ? row[i - stride] : 0));
    }
    return raw;
}

// One library's zlib stream of `raw` at `level`; returns the bytes (0 where it failed).
size_t deflateWith(const std::string& library, int level, const std::vector<uint8_t>& raw, std::vector<uint8_t>& out) {
    out.resize(raw.size() + raw.size() / 8 + 4096);
    if (library == "libdeflate") {
        libdeflate_compressor* c = libdeflate_alloc_compressor(level);
        size_t size = libdeflate_zlib_compress(c, raw.data(), raw.size(), out.data(), out.size());
        libdeflate_free_compressor(c);
        return size;
    }
    if (library == "igzip") {
        static const uint32_t levelBytes[] = {ISAL_DEF_LVL0_DEFAULT, ISAL_DEF_LVL1_DEFAULT, ISAL_DEF_LVL2_DEFAULT, ISAL_DEF_LVL3_DEFAULT};
        std::vector<uint8_t> levelBuffer(levelBytes[level]);
        isal_zstream stream;
        isal_deflate_stateless_init(&stream);
        stream.level = uint32_t(level);
        stream.level_buf = levelBuffer.data();
        stream.level_buf_size = levelBytes[level];
        stream.gzip_flag = IGZIP_ZLIB;
        stream.next_in = const_cast<uint8_t*>(raw.data());
        stream.avail_in = uint32_t(raw.size());
        stream.next_out = out.data();
        stream.avail_out = uint32_t(out.size());
        stream.end_of_stream = 1;
        return isal_deflate_stateless(&stream) == COMP_OK ? stream.total_out : 0;
    }
    uLongf size = out.size(); // zlib, as libpng and libspng use it
    return compress2(out.data(), &size, raw.data(), raw.size(), level) == Z_OK ? size : 0;
}

} // namespace

int main(int argc, char** argv) {
    // As a worker does (app/WorkerMain.cpp): a frame's buffers stay in the heap.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    int runs = 30, size = 512;
    for (int i = 1; i + 1 < argc; ++i) {
        if (!std::strcmp(argv[i], "--runs")) runs = std::max(3, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--size")) size = std::max(16, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--slices")) slices = std::max(4, std::atoi(argv[i + 1]));
    }
    for (int i = 1; i < argc; ++i)
        if (!std::strcmp(argv[i], "--minimal-culls")) minimalCulls = true;
    bool freshTargets = false;
    for (int i = 1; i < argc; ++i)
        if (!std::strcmp(argv[i], "--fresh-targets")) freshTargets = true;
    bool stagesOnly = false; // no comparison of encoders (bench/scaling.py: at 4096² they take minutes)
    for (int i = 1; i < argc; ++i)
        if (!std::strcmp(argv[i], "--stages-only")) stagesOnly = true;
    const char* lp = std::getenv("LP_NUM_THREADS");
    GlRenderer renderer;
    if (freshTargets) renderer.setTargetBudget(0);
    std::printf("renderer: %s; LP_NUM_THREADS=%s; %u hardware threads; %d×%d Phong sphere %d×%d, %d warm runs; the minimal render %s\n",
                renderer.description().c_str(), lp ? lp : "(unset)", std::thread::hardware_concurrency(), size, size, slices, slices / 2, runs,
                minimalCulls ? "culls back faces" : "draws every face");
    std::string json = sceneJson(size);
    std::vector<double> parse, upload, draw, readback, encode, total;
    std::vector<double> mUpload, mDraw, mReadback, mTotal;
    std::vector<uint8_t> minimalPixels;
    Image image;
    for (int i = 0; i < runs + 2; ++i) {
        auto start = Clock::now();
        auto t0 = Clock::now();
        ParseResult parsed = parseScene(json);
        double p = msSince(t0);
        RenderResult r = renderer.render(*parsed.value);
        t0 = Clock::now();
        std::string png = encodePng(r.image, PngCompression::Fast);
        double e = msSince(t0);
        double ourTotal = msSince(start);
        // Interleaved with Trompe's runs, so that both see the same machine.
        auto minimalStart = Clock::now();
        MinimalTimes t = minimalRender(size, minimalPixels);
        double minimalTotal = msSince(minimalStart);
        if (i < 2) continue; // the first runs compile the programs
        parse.push_back(p);
        upload.push_back(r.timings.uploadMs);
        draw.push_back(r.timings.drawMs);
        readback.push_back(r.timings.readbackMs);
        encode.push_back(e);
        total.push_back(ourTotal);
        // As a worker does: the encoded image's buffer is the next readback's (GlRenderer::recycle).
        if (i == runs + 1)
            image = std::move(r.image);
        else if (!freshTargets)
            renderer.recycle(std::move(r.image));
        mUpload.push_back(t.upload);
        mDraw.push_back(t.draw);
        mReadback.push_back(t.readback);
        mTotal.push_back(minimalTotal);
    }
    auto row = [](const char* name, const std::vector<double>& ours, const std::vector<double>* minimal) {
        Stats a = stats(ours);
        if (minimal) {
            Stats b = stats(*minimal);
            std::printf("  %-10s %8.2f %8.2f   %8.2f %8.2f\n", name, a.median, a.p90, b.median, b.p90);
        } else {
            std::printf("  %-10s %8.2f %8.2f   %8s %8s\n", name, a.median, a.p90, "-", "-");
        }
    };
    std::printf("\nstage (ms)     trompe median/p90   minimal EGL median/p90\n");
    row("parse", parse, nullptr);
    row("upload", upload, &mUpload);
    row("draw", draw, &mDraw);
    row("readback", readback, &mReadback);
    row("encode", encode, nullptr);
    row("total", total, &mTotal);

    // The same pixels? (The minimal render is bottom row first.)
    int maxDiff = 0;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            for (int c = 0; c < 3; ++c)
                maxDiff = std::max(maxDiff, std::abs(int(image.at(x, y)[c]) - int(minimalPixels[(size_t(size - 1 - y) * size + x) * 4 + c])));
    std::printf("\nlargest difference between the two images: %d levels\n", maxDiff);
    if (stagesOnly) return 0;

    std::printf("\nPNG encode of the %d² image (ms, median of %d):\n", size, runs);
    // Trompe's encoder (igzip, libdeflate) beside OpenImageIO's with the settings the previous build used.
    std::printf("  %-30s %10s %10s   %12s %10s %8s\n", "setting", "trompe ms", "bytes", "OpenImageIO", "bytes", "ratio");
    struct Setting {
        const char* name;
        PngCompression ours;
        int oiioFilter, oiioLevel;
    };
    for (Setting s : {Setting{"fast (up, igzip 1)", PngCompression::Fast, 8, 1}, Setting{"default (none, level 6)", PngCompression::Default, 8, 6},
                      Setting{"small (adaptive, level 9)", PngCompression::Small, -1, 9}}) {
        std::vector<double> ours, theirs;
        size_t bytes = 0, oiioBytes = 0;
        for (int i = 0; i < runs; ++i) {
            auto start = Clock::now();
            bytes = encodePng(image, s.ours).size();
            ours.push_back(msSince(start));
            theirs.push_back(encodeWithOiio(image, s.oiioFilter, s.oiioLevel, oiioBytes));
        }
        double a = stats(ours).median, b = stats(theirs).median;
        std::printf("  %-30s %10.2f %10zu   %12.2f %10zu %7.2fx\n", s.name, a, bytes, b, oiioBytes, a / b);
    }
    size_t defaultBytes = 0;
    std::vector<double> defaults;
    for (int i = 0; i < runs; ++i) defaults.push_back(encodeWithOiio(image, -1, -1, defaultBytes));
    std::printf("  %-30s %10s %10s   %12.2f %10zu\n", "OpenImageIO's own defaults", "", "", stats(defaults).median, defaultBytes);

    // Each setting's deflate beside the others Debian packages, on the scanlines it compresses
    // (the filters' time excluded, which all would pay): the setting's own library and level first.
    std::printf("\nDeflate alone (ms, median of %d; x: against the setting's own), on fast's scanlines (filter up) and on filter none's for\n"
                "default and small (small's own filters are per row):\n",
                runs);
    std::printf("  %-10s %-12s %6s %10s %10s %8s\n", "setting", "library", "level", "ms", "bytes", "x");
    struct Candidate {
        const char* library;
        int level;
    };
    struct Row {
        const char* setting;
        bool up;
        std::vector<Candidate> candidates;
    };
    for (const Row& row :
         {Row{"fast", true, {{"igzip", 1}, {"igzip", 0}, {"igzip", 2}, {"libdeflate", 1}, {"libdeflate", 2}, {"zlib", 1}}},
          Row{"default", false, {{"libdeflate", 6}, {"igzip", 3}, {"zlib", 6}}}, Row{"small", false, {{"libdeflate", 9}, {"libdeflate", 12}, {"zlib", 9}}}}) {
        std::vector<uint8_t> raw = scanlines(image, row.up), out;
        double own = 0;
        for (const Candidate& c : row.candidates) {
            std::vector<double> ms;
            size_t bytes = 0;
            for (int i = 0; i < runs; ++i) {
                auto start = Clock::now();
                bytes = deflateWith(c.library, c.level, raw, out);
                ms.push_back(msSince(start));
            }
            double median = stats(ms).median;
            if (own == 0) own = median;
            std::printf("  %-10s %-12s %6d %10.2f %10zu %7.2fx\n", row.setting, c.library, c.level, median, bytes, median / own);
        }
    }
    return 0;
}
