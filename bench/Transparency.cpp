// transparency [--runs N] [--size S]: what format 1.2's alpha modes cost, in one process: sixteen
// lit spheres over a ground plane, all opaque, then with a quarter of them (4) blended, then with
// those 4 masked, at 1 and 4 samples. Interleaved blocks of one kind, so that every kind sees the
// same machine; medians of draw + readback + encode, and each kind's ratio to the opaque frame of
// the same sample count. The issue's goal: a quarter blended ≤ 1.3×.
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace trompe;
using Clock = std::chrono::steady_clock;

namespace {

struct Kind {
    std::string name;
    std::string quarterMode; // the alpha mode of every fourth sphere
    int samples;
    std::vector<double> total;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

std::string sceneOf(const Kind& k, int size) {
    std::string objects = R"({"mesh": "ground", "material": "ground", "transform": {"translate": [0, -1.2, 0]}})";
    for (int i = 0; i < 16; ++i) {
        const double x = -2.4 + 1.6 * (i % 4), z = -2.4 + 1.6 * (i / 4);
        objects += R"(, {"mesh": "ball", "material": ")" + std::string(i % 4 == 1 ? "quarter" : "solid") + R"(", "transform": {"translate": [)" +
                   std::to_string(x) + ", 0, " + std::to_string(z) + "]}}";
    }
    return R"({"version": 1.2, "output": {"width": )" + std::to_string(size) + R"(, "height": )" + std::to_string(size) + R"(, "samples": )" +
           std::to_string(k.samples) + R"(}, "camera": {"eye": [0, 4, 8], "fov_y": 50},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [3, 6, 5]}],
        "materials": {"solid": {"diffuse": [0.8, 0.3, 0.3], "specular": [1, 1, 1], "shininess": 32},
                      "quarter": {"diffuse": [0.3, 0.5, 0.9], "specular": [1, 1, 1], "shininess": 32, "alpha_mode": ")" +
           k.quarterMode + R"(", "opacity": 0.6},
                      "ground": {"diffuse": [0.6, 0.6, 0.6]}},
        "meshes": {"ball": {"primitive": "sphere", "radius": 0.7}, "ground": {"primitive": "plane", "size": 8}},
        "objects": [)" +
           objects + "]}";
}

} // namespace

int main(int argc, char** argv) {
    int runs = 40, size = 512;
    for (int i = 1; i + 1 < argc; ++i) {
        if (!std::strcmp(argv[i], "--runs")) runs = std::max(3, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--size")) size = std::max(16, std::atoi(argv[i + 1]));
    }
    std::vector<Kind> kinds;
    for (int samples : {1, 4})
        for (const char* mode : {"opaque", "blend", "mask"}) kinds.push_back({std::string(mode) + " quarter", mode, samples, {}});
    GlRenderer renderer;
    std::vector<Scene> scenes;
    for (const Kind& k : kinds) {
        ParseResult parsed = parseScene(sceneOf(k, size));
        if (!parsed.ok()) return std::fprintf(stderr, "transparency: %s\n", parsed.problems[0].detail.c_str()), 2;
        scenes.push_back(std::move(*parsed.value));
    }
    // Blocks of `block` frames of one kind, interleaved; a block's first frame (a target of
    // another kind may be reallocated) and the first round (programs compile) are left out.
    const int block = 5, rounds = (runs + block - 2) / (block - 1) + 1;
    for (int round = 0; round < rounds; ++round)
        for (size_t i = 0; i < kinds.size(); ++i)
            for (int j = 0; j < block; ++j) {
                RenderResult r = renderer.render(scenes[i]);
                auto t = Clock::now();
                std::string png = encodePng(r.image, PngCompression::Fast);
                double e = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
                if (round > 0 && j > 0) kinds[i].total.push_back(r.timings.drawMs + r.timings.readbackMs + e);
            }
    std::printf("%s; 16 spheres and a plane at %d², medians of %zu runs in interleaved blocks of %d (ms)\n\n", renderer.description().c_str(), size,
                kinds[0].total.size(), block - 1);
    std::printf("  %-16s %7s %9s  %s\n", "spheres", "samples", "sum", "× all opaque");
    for (const Kind& k : kinds) {
        const Kind& base = *std::find_if(kinds.begin(), kinds.end(), [&](const Kind& b) { return b.samples == k.samples; });
        std::printf("  %-16s %7d %9.2f  %.2f\n", k.name.c_str(), k.samples, median(k.total), median(k.total) / median(base.total));
    }
    return 0;
}
