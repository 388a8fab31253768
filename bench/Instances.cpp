// instances [--runs N] [--million]: what format 1.2's instances cost, in one process.
//   parse   a million `translate` instances against the same 3,000,000 numbers (the same text)
//           in one inline `positions` array: parseScene's time, medians of interleaved runs.
//           The issue's goal: ≤ 1.5×.
//   10,000  instances of a small sphere (12 × 6, 120 triangles) against the same 10,000 spheres
//           as objects, 512²: parse + draw + readback + encode, medians of interleaved runs, and
//           whether the images are byte-identical (the goal: identical, in ≤ 0.5× the time).
//   --million: a million instances of a 12-triangle cube against one sphere of ~12 M triangles,
//           once each (the goal: within the render deadline).
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace trompe;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// n translations as text, 3 decimals, in a cube of side 8 (or 6 × 6 × 8 for the spheres).
std::vector<std::string> translations(size_t n, unsigned seed) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> x(-4, 4);
    std::vector<std::string> out;
    out.reserve(n);
    char text[96];
    for (size_t i = 0; i < n; ++i) {
        std::snprintf(text, sizeof text, "%.3f, %.3f, %.3f", x(random), 0.75 * x(random), x(random) - 1);
        out.emplace_back(text);
    }
    return out;
}

std::string header(int size) {
    return R"({"version": 1.2, "output": {"width": )" + std::to_string(size) + R"(, "height": )" + std::to_string(size) +
           R"(}, "camera": {"eye": [0, 0, 10], "target": [0, 0, 0]}, "materials": {"m": {"diffuse": [0.8, 0.3, 0.2], "specular": [0.5, 0.5, 0.5]}}, )";
}

std::string instancedScene(const std::vector<std::string>& at, const std::string& mesh, int size) {
    std::string s = header(size) + R"("meshes": {"m": )" + mesh + R"(}, "objects": [{"mesh": "m", "material": "m", "instances": [)";
    for (size_t i = 0; i < at.size(); ++i) s += (i ? ", {\"translate\": [" : "{\"translate\": [") + at[i] + "]}";
    return s + "]}]}";
}

std::string objectScene(const std::vector<std::string>& at, const std::string& mesh, int size) {
    std::string s = header(size) + R"("meshes": {"m": )" + mesh + R"(}, "objects": [)";
    for (size_t i = 0; i < at.size(); ++i) s += std::string(i ? ", " : "") + R"({"mesh": "m", "material": "m", "transform": {"translate": [)" + at[i] + "]}}";
    return s + "]}";
}

std::string positionsScene(const std::vector<std::string>& at, int size) {
    std::string s = header(size) + R"("meshes": {"c": {"primitive": "cube", "size": 0.01}, "p": {"positions": [)";
    for (size_t i = 0; i < at.size(); ++i) s += (i ? ", " : "") + at[i];
    return s + R"(], "indices": [0, 1, 2]}}, "objects": [{"mesh": "c"}]})";
}

Scene parsed(const std::string& text) {
    ParseResult r = parseScene(text);
    if (!r.ok()) std::fprintf(stderr, "instances: %s: %s\n", r.problems[0].pointer.c_str(), r.problems[0].detail.c_str()), std::exit(2);
    return std::move(*r.value);
}

// Parse, render, encode: the request's work; its PNG in `png`.
double requestMs(GlRenderer& renderer, const std::string& text, std::string& png) {
    auto t = Clock::now();
    Scene scene = parsed(text);
    RenderResult r = renderer.render(scene);
    png = encodePng(r.image, PngCompression::Fast);
    return msSince(t);
}

} // namespace

int main(int argc, char** argv) {
    int runs = 9;
    bool million = false;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(3, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--million")) million = true;
    }
    GlRenderer renderer;
    std::printf("%s\n\n", renderer.description().c_str());

    {
        const std::vector<std::string> at = translations(1000000, 1);
        const std::string instanced = instancedScene(at, R"({"primitive": "cube", "size": 0.01})", 64), positions = positionsScene(at, 64);
        std::vector<double> a, b;
        for (int run = 0; run < runs; ++run) {
            auto t = Clock::now();
            Scene s = parsed(instanced);
            a.push_back(msSince(t));
            if (s.objects[0].instances.size() != at.size()) return std::fprintf(stderr, "instances: %zu instances read\n", s.objects[0].instances.size()), 1;
            t = Clock::now();
            parsed(positions);
            b.push_back(msSince(t));
        }
        std::printf("parse, medians of %d interleaved runs (ms)\n", runs);
        std::printf("  1,000,000 translate instances (%5.1f MB)  %8.1f\n", instanced.size() / 1e6, median(a));
        std::printf("  3,000,000 numbers in positions (%5.1f MB)  %8.1f\n", positions.size() / 1e6, median(b));
        std::printf("  ratio                                       %.2f  (goal ≤ 1.5)\n\n", median(a) / median(b));
    }
    {
        const std::vector<std::string> at = translations(10000, 2);
        const std::string ball = R"({"primitive": "sphere", "radius": 0.05, "slices": 12, "stacks": 6})";
        const std::string instanced = instancedScene(at, ball, 512), objects = objectScene(at, ball, 512);
        std::vector<double> a, b;
        std::string pngA, pngB;
        for (int run = 0; run <= runs; ++run) {
            double x = requestMs(renderer, instanced, pngA), y = requestMs(renderer, objects, pngB);
            if (run > 0) a.push_back(x), b.push_back(y); // the first compiles the programs
        }
        std::printf("10,000 small spheres at 512², parse + render + encode, medians of %d interleaved runs (ms)\n", runs);
        std::printf("  as instances of one object  %8.1f\n", median(a));
        std::printf("  as 10,000 objects           %8.1f\n", median(b));
        std::printf("  ratio                       %.2f  (goal ≤ 0.5); images %s\n\n", median(a) / median(b), pngA == pngB ? "byte-identical" : "DIFFERENT");
        if (pngA != pngB) return 1;
    }
    if (million) {
        const std::vector<std::string> at = translations(1000000, 3);
        std::string png;
        const double a = requestMs(renderer, instancedScene(at, R"({"primitive": "cube", "size": 0.004})", 512), png);
        const double b = requestMs(
            renderer,
            header(512) +
                R"("meshes": {"m": {"primitive": "sphere", "radius": 3, "slices": 4096, "stacks": 1465}}, "objects": [{"mesh": "m", "material": "m"}]})",
            png);
        std::printf("a million instances of a 12-triangle cube at 512², parse + render + encode (ms)\n");
        std::printf("  1,000,000 instances (12 M triangles)  %8.1f\n", a);
        std::printf("  one sphere of 12 M triangles          %8.1f\n", b);
        std::printf("  ratio                                 %.2f\n", a / b);
    }
    return 0;
}
