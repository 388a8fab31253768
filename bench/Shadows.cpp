// shadows [--runs N] [--size S]: what format 1.2's exact shadows cost, each figure a ratio against
// the same scene without shadows rendered in the same run, interleaved (this machine is shared and
// noisy: only ratios travel). Renders in process through GlRenderer as a worker does
// (LP_NUM_THREADS=0), the PNG encode included, with the BVH kept in the render cache as a worker
// keeps it (its first render, which builds it, is reported apart). Scenes:
//   s1-plane   S1's sphere (64×32) over a ground plane, one shadowed point light (the issue's bar: ≤ 1.5×)
//   65k-plane  a 256×128 sphere (65,024 triangles) over the plane (≤ 2×)
//   1m-plane   a 1024×512 sphere (1,047,552 triangles) over the plane (≤ 3×)
//   16-lights  S1 over the plane under 16 point lights, all shadowed, against the same 16 unshadowed
// and the BVH's build time per triangle for the 1M sphere and plane.
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "renderer/FramePlan.h"
#include "renderer/GlRenderer.h"
#include "renderer/ShadowBvh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace trompe;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

Scene parsed(const std::string& text) {
    ParseResult r = parseScene(text);
    if (!r.ok()) {
        std::fprintf(stderr, "bad scene: %s\n", r.problems[0].detail.c_str());
        std::exit(2);
    }
    return *r.value;
}

std::string lights(int n, bool shadows) {
    std::string s = n < 16 ? R"({"type": "ambient", "color": [0.1, 0.1, 0.1]}, )" : "";
    for (int i = 0; i < n; ++i) {
        double a = 6.283185307179586 * i / n;
        char b[200];
        std::snprintf(b, sizeof b, R"(%s{"type": "point", "position": [%.4f, 3, %.4f], "color": [%.4f, %.4f, %.4f], "shadows": %s})", i ? ", " : "",
                      n == 1 ? 3.0 : 4 * std::cos(a), n == 1 ? 5.0 : 4 * std::sin(a) + 2, 1.0 / n, 1.0 / n, 1.0 / n, shadows ? "true" : "false");
        s += b;
    }
    return s;
}

// S1 (../shared/bench/s1.json) with a ground plane under its sphere.
std::string overPlane(int size, int slices, int n, bool shadows) {
    return R"({"version": 1.2, "output": {"width": )" + std::to_string(size) + R"(, "height": )" + std::to_string(size) + R"(},
        "camera": {"type": "perspective", "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 45},
        "lights": [)" +
           lights(n, shadows) + R"(],
        "materials": {"m": {"ambient": [0, 0, 0], "diffuse": [0.8, 0.3, 0.3], "specular": [1, 1, 1], "shininess": 32}, "g": {"diffuse": [0.7, 0.7, 0.7]}},
        "meshes": {"s": {"primitive": "sphere", "radius": 1, "slices": )" +
           std::to_string(slices) + R"(, "stacks": )" + std::to_string(slices / 2) + R"(},
                   "ground": {"primitive": "plane", "size": 10}},
        "objects": [{"mesh": "s", "material": "m", "shading": "phong"}, {"mesh": "ground", "material": "g", "transform": {"translate": [0, -1.2, 0]}}]})";
}

struct Pair {
    double first = 0; // the shadowed scene's first render (builds and uploads the BVH)
    std::vector<double> with, without;
};

Pair measure(GlRenderer& renderer, const Scene& shadowed, const Scene& plain, int runs) {
    Pair p;
    auto once = [&](const Scene& s) {
        auto t = Clock::now();
        RenderResult r = renderer.render(s);
        if (r.problem) {
            std::fprintf(stderr, "render failed: %s\n", r.problem->detail.c_str());
            std::exit(1);
        }
        std::string png = encodePng(r.image, PngCompression::Fast);
        if (png.size() < 8) std::exit(1);
        double ms = msSince(t);
        renderer.recycle(std::move(r.image));
        return ms;
    };
    once(plain); // programs compiled, meshes cached
    p.first = once(shadowed);
    for (int i = 0; i < runs; ++i) {
        p.with.push_back(once(shadowed));
        p.without.push_back(once(plain));
    }
    return p;
}

} // namespace

int main(int argc, char** argv) {
    int runs = 15, size = 512;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
        if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    }
    setenv("LP_NUM_THREADS", "0", 0);
    GlRenderer renderer;
    std::printf("shadows: %d interleaved runs at %d², medians; ratio = shadowed / unshadowed, same run\n", runs, size);
    struct Case {
        const char* name;
        int slices, lights, runs;
        const char* goal;
    };
    const Case cases[] = {{"s1-plane", 64, 1, runs, "<= 1.5"},
                          {"65k-plane", 256, 1, runs, "<= 2"},
                          {"1m-plane", 1024, 1, std::max(3, runs / 3), "<= 3"},
                          {"16-lights", 64, 16, runs, "measured"}};
    for (const Case& c : cases) {
        Scene with = parsed(overPlane(size, c.slices, c.lights, true)), without = parsed(overPlane(size, c.slices, c.lights, false));
        Pair p = measure(renderer, with, without, c.runs);
        double a = median(p.with), b = median(p.without);
        std::printf("%-10s shadowed %8.2f ms  unshadowed %8.2f ms  ratio %.3f (goal %s)  first shadowed render %.1f ms\n", c.name, a, b, a / b, c.goal,
                    p.first);
    }
    // The BVH alone: build time per triangle, the 1M sphere and its plane.
    Scene big = parsed(overPlane(size, 1024, 1, true));
    MeshCache meshes = buildMeshes(big);
    FramePlan plan = planFrame(big, meshes);
    std::vector<double> builds;
    size_t triangles = 0, nodes = 0, bytes = 0;
    for (int i = 0; i < 3; ++i) {
        auto t = Clock::now();
        ShadowBvh bvh = buildShadowBvh(big, plan);
        builds.push_back(msSince(t));
        triangles = bvh.triangleCount(), nodes = bvh.nodeCount(), bytes = bvh.bytes();
    }
    double ms = median(builds);
    std::printf("bvh build: %zu triangles in %.1f ms (%.0f ns a triangle, %.2f M triangles/s, one thread), %zu nodes, %.1f MiB\n", triangles, ms,
                ms * 1e6 / double(triangles), double(triangles) / ms / 1e3, nodes, double(bytes) / (1 << 20));
    return 0;
}
