// error-vs-time [--size S] [--runs N]: run time against error for the S1 sphere (512², one point
// light, ../shared/bench/s1.json) in flat, Gouraud and Phong at six tessellations and both sample
// counts. Per render: the median over N warm runs of render + PNG encode (what a worker spends),
// the PSNR against the analytic sphere (the CPU reference) over the interior (pixels whose 3×3
// neighbourhood is the sphere in both images) and over the whole image (against the analytic
// sphere supersampled 4×4 per pixel, so that anti-aliased edges are measured against area
// coverage). Writes CSV to standard output; bench/error-vs-time plots it.
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"
#include "renderer/GlRenderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <malloc.h>

using namespace trompe;
using Clock = std::chrono::steady_clock;

namespace {

std::string sceneJson(int size, const char* shading, int slices, int stacks, int samples) {
    char json[1024];
    std::snprintf(json, sizeof json,
                  R"({"version": 1, "output": {"width": %d, "height": %d, "samples": %d, "background": [0, 0, 0, 1]},
        "camera": {"type": "perspective", "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 45},
        "lights": [{"type": "point", "position": [3, 3, 5], "color": [1, 1, 1]}],
        "materials": {"m": {"ambient": [0, 0, 0], "diffuse": [0.8, 0.3, 0.3], "specular": [1, 1, 1], "shininess": 32}},
        "meshes": {"s": {"primitive": "sphere", "radius": 1, "slices": %d, "stacks": %d}},
        "objects": [{"mesh": "s", "material": "m", "shading": "%s"}]})",
                  size, size, samples, slices, stacks, shading);
    return json;
}

// PSNR over RGB where `include` holds; `reference` is RGB doubles in [0, 1] per pixel.
double psnr(const Image& image, const std::vector<double>& reference, const std::vector<bool>& include) {
    double sum = 0;
    size_t n = 0;
    for (size_t p = 0; p < include.size(); ++p) {
        if (!include[p]) continue;
        for (int c = 0; c < 3; ++c) {
            double d = image.pixels[p * image.channels + c] / 255.0 - reference[3 * p + c];
            sum += d * d;
        }
        ++n;
    }
    double rmse = std::sqrt(sum / (3.0 * std::max<size_t>(n, 1)));
    return rmse > 0 ? 20 * std::log10(1 / rmse) : INFINITY;
}

} // namespace

int main(int argc, char** argv) {
    int size = 512, runs = 15;
    for (int i = 1; i + 1 < argc; ++i) {
        if (!std::strcmp(argv[i], "--size")) size = std::max(16, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--runs")) runs = std::max(3, std::atoi(argv[i + 1]));
    }
    mallopt(M_MMAP_THRESHOLD, 32 << 20); // as a worker (app/WorkerMain.cpp)
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    GlRenderer renderer;
    reference::Options analytic{.analyticSpheres = true, .jitter = 0};
    // The analytic sphere at the pixel centres (interior) and supersampled 4×4 (whole image).
    reference::Result centre = reference::render(*parseScene(sceneJson(size, "phong", 64, 32, 1)).value, analytic);
    reference::Result fine = reference::render(*parseScene(sceneJson(4 * size, "phong", 64, 32, 1)).value, analytic);
    std::vector<double> pointRgb(size_t(size) * size * 3), areaRgb(size_t(size) * size * 3, 0.0);
    std::vector<bool> sphere(size_t(size) * size), all(size_t(size) * size, true);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            size_t p = size_t(y) * size + x;
            for (int c = 0; c < 3; ++c) pointRgb[3 * p + c] = centre.image.at(x, y)[c] / 255.0;
            for (int dy = 0; dy < 4; ++dy)
                for (int dx = 0; dx < 4; ++dx)
                    for (int c = 0; c < 3; ++c) areaRgb[3 * p + c] += fine.image.at(4 * x + dx, 4 * y + dy)[c] / 255.0 / 16;
            bool inside = x > 0 && y > 0 && x + 1 < size && y + 1 < size;
            for (int dy = -1; dy <= 1 && inside; ++dy)
                for (int dx = -1; dx <= 1 && inside; ++dx) inside = centre.object[size_t(y + dy) * size + x + dx] == 0;
            sphere[p] = inside;
        }
    std::printf("shading,slices,stacks,triangles,samples,ms,psnr_interior_db,psnr_image_db\n");
    for (const char* shading : {"flat", "gouraud", "phong"})
        for (int slices : {8, 16, 32, 64, 128, 256})
            for (int samples : {1, 4}) {
                int stacks = slices / 2;
                Scene scene = *parseScene(sceneJson(size, shading, slices, stacks, samples)).value;
                std::vector<double> times;
                Image image;
                for (int r = 0; r <= runs; ++r) {
                    auto start = Clock::now();
                    RenderResult result = renderer.render(scene);
                    std::string png = encodePng(result.image, PngCompression::Fast);
                    double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
                    if (r > 0) times.push_back(ms); // the first compiles the shaders
                    image = std::move(result.image);
                }
                std::sort(times.begin(), times.end());
                // Interior: the sphere's own pixels in both images (a coarse tessellation's outline lies inside the sphere's).
                std::vector<bool> interior = sphere;
                for (int y = 1; y + 1 < size; ++y)
                    for (int x = 1; x + 1 < size; ++x)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                const uint8_t* q = image.at(x + dx, y + dy);
                                if (q[0] == 0 && q[1] == 0 && q[2] == 0) interior[size_t(y) * size + x] = false;
                            }
                std::printf("%s,%d,%d,%d,%d,%.3f,%.2f,%.2f\n", shading, slices, stacks, 2 * slices * stacks - 2 * slices, samples, times[times.size() / 2],
                            psnr(image, pointRgb, interior), psnr(image, areaRgb, all));
                std::fflush(stdout);
            }
    return 0;
}
