// accuracy [--size WxH]: each shading mode's error against the CPU reference at two tessellations
// of a lit sphere — against the exact tessellation (the Conformance bar: pixels whose 3×3
// neighbourhood is one triangle) and against the analytic sphere (interior pixels); and format 1.2's
// 16-bit colour against the exact tessellation, in linear and sRGB output, in levels of 65535 (the
// Conformance rule allows 8).
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"
#include "renderer/GlRenderer.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>

using namespace trompe;

namespace {

struct Error {
    size_t pixels = 0;
    int maxAbs = 0;
    double psnr = INFINITY;
};

// Over pixels whose 3×3 neighbourhood `ref` covers (with one triangle, if `sameTriangle`) and,
// when given, `alsoCovered` covers too (so that silhouette differences do not count).
Error compare(const Image& a, const reference::Result& ref, bool sameTriangle, const reference::Result* alsoCovered = nullptr) {
    Error e;
    double sumSq = 0;
    int W = a.width, H = a.height;
    for (int y = 1; y < H - 1; ++y)
        for (int x = 1; x < W - 1; ++x) {
            int64_t id = ref.triangle[size_t(y) * W + x];
            bool inside = id >= 0;
            for (int dy = -1; dy <= 1 && inside; ++dy)
                for (int dx = -1; dx <= 1 && inside; ++dx) {
                    int64_t q = ref.triangle[size_t(y + dy) * W + x + dx];
                    inside = q >= 0 && (sameTriangle ? q == id : (q >> 32) == (id >> 32));
                    if (alsoCovered) inside = inside && alsoCovered->triangle[size_t(y + dy) * W + x + dx] >= 0;
                }
            if (!inside) continue;
            for (int c = 0; c < 3; ++c) {
                auto level = [&](const Image& i) { return i.bitDepth == 16 ? int(i.sample16(x, y, c)) : int(i.at(x, y)[c]); };
                int d = std::abs(level(a) - level(ref.image));
                e.maxAbs = std::max(e.maxAbs, d);
                const double top = a.bitDepth == 16 ? 65535.0 : 255.0;
                sumSq += (d / top) * (d / top);
            }
            ++e.pixels;
        }
    double rmse = e.pixels ? std::sqrt(sumSq / (3.0 * e.pixels)) : 0;
    e.psnr = rmse > 0 ? 20 * std::log10(1 / rmse) : INFINITY;
    return e;
}

} // namespace

int main(int argc, char** argv) {
    int width = 256, height = 192;
    for (int i = 1; i + 1 < argc; ++i)
        if (!std::strcmp(argv[i], "--size")) std::sscanf(argv[i + 1], "%dx%d", &width, &height);
    GlRenderer renderer;
    std::printf("%s; %d×%d; sphere r = 1 at 3.2 from the eye; ambient + point + spot + directional lights\n\n", renderer.description().c_str(), width, height);
    std::printf("%-8s %-7s | %-28s | %-28s | %s\n", "mode", "tess.", "vs exact tessellation", "vs analytic sphere", "16-bit vs exact tess.");
    std::printf("%-8s %-7s | %9s %6s %11s | %9s %6s %11s | %11s %6s\n", "", "", "PSNR dB", "max", "pixels", "PSNR dB", "max", "pixels", "max linear", "srgb");
    for (std::string mode : {"flat", "gouraud", "phong", "toon", "unlit", "normals"}) {
        for (auto [slices, stacks] : {std::pair{16, 8}, std::pair{64, 32}}) {
            auto sceneJson = [&](const std::string& output) {
                return R"({"version": 1.2, "output": {"width": )" + std::to_string(width) + R"(, "height": )" + std::to_string(height) + output +
                       R"(}, "camera": {"eye": [0, 0, 3.2]}, "shading": ")" + mode + R"(",
                "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]},
                    {"type": "point", "position": [2, 3, 4], "attenuation": [1, 0.05, 0.01], "ambient": [0.05, 0.05, 0.05]},
                    {"type": "spot", "position": [-3, 1, 4], "direction": [0.6, -0.2, -0.8], "cutoff": 25, "exponent": 4, "color": [0.4, 0.5, 1]},
                    {"type": "directional", "direction": [1, -1, 0], "color": [0.3, 0.3, 0.2]}],
                "materials": {"m": {"diffuse": [0.8, 0.3, 0.3], "specular": [0.6, 0.6, 0.6], "shininess": 16, "toon": {"outline_width": 0}}},
                "meshes": {"ball": {"primitive": "sphere", "slices": )" +
                       std::to_string(slices) + R"(, "stacks": )" + std::to_string(stacks) + R"(}}, "objects": [{"mesh": "ball", "material": "m"}]})";
            };
            ParseResult parsed = parseScene(sceneJson(""));
            if (!parsed.ok()) return std::fprintf(stderr, "%s\n", parsed.problems[0].detail.c_str()), 1;
            Image gl = renderer.render(*parsed.value).image;
            reference::Result tessellated = reference::render(*parsed.value);
            Error tess = compare(gl, tessellated, true);
            Error exact = compare(gl, reference::render(*parsed.value, {.analyticSpheres = true}), false, &tessellated);
            int deep[2];
            for (int srgb = 0; srgb < 2; ++srgb) {
                Scene scene = *parseScene(sceneJson(srgb ? R"(, "bit_depth": 16, "color_space": "srgb")" : R"(, "bit_depth": 16)")).value;
                deep[srgb] = compare(renderer.render(scene).image, reference::render(scene), true).maxAbs;
            }
            std::printf("%-8s %2d×%-4d | %9.1f %6d %11zu | %9.1f %6d %11zu | %11d %6d\n", mode.c_str(), slices, stacks, tess.psnr, tess.maxAbs, tess.pixels,
                        exact.psnr, exact.maxAbs, exact.pixels, deep[0], deep[1]);
        }
    }
    return 0;
}
