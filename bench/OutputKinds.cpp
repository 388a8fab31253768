// output-kinds [--runs N] [--size S] [--kind K]: what each kind of output costs against the linear
// opaque frame, S1's sphere (../shared/bench/s1.json) in one process: sRGB, a transparent
// background (black or white, alpha 0), each with 1 and 4 samples. Runs in interleaved blocks of
// one kind, so that every kind sees the same machine; medians of draw, readback and encode (fast),
// and of their sum, with the sum's ratio to the linear opaque frame of the same sample count. The
// issue's goal: ≤ 1.1×. Then format 1.2's 16-bit colour, the same way. With --kind K (the rows in order), a stream of that kind alone, as a
// worker serving one kind runs it (no other kind's programs or targets in the process): its
// ratio column is then its sum in ms; bench/output-streams.py alternates such processes.
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <malloc.h>
#include <string>
#include <vector>

using namespace trompe;
using Clock = std::chrono::steady_clock;

namespace {

struct Kind {
    const char* name;
    const char* output; // members of "output" beside width, height and samples
    int samples;
    std::vector<double> draw, readback, encode, total;
    size_t bytes = 0;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    mallopt(M_MMAP_THRESHOLD, 32 << 20); // as a worker does (app/WorkerMain.cpp)
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    int runs = 40, size = 512, only = -1;
    for (int i = 1; i + 1 < argc; ++i) {
        if (!std::strcmp(argv[i], "--runs")) runs = std::max(3, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--size")) size = std::max(16, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--kind")) only = std::atoi(argv[i + 1]);
    }
    std::vector<Kind> kinds;
    for (int samples : {1, 4}) {
        kinds.push_back({"linear, opaque", R"("background": [0, 0, 0, 1])", samples});
        kinds.push_back({"srgb, opaque", R"("background": [0, 0, 0, 1], "color_space": "srgb")", samples});
        kinds.push_back({"linear, transparent black", R"("background": [0, 0, 0, 0], "channels": 4)", samples});
        kinds.push_back({"linear, transparent white", R"("background": [1, 1, 1, 0], "channels": 4)", samples});
    }
    // Format 1.2's 16-bit colour (after the 8-bit kinds, whose --kind numbers stay 0-7): its ratio
    // is against the 8-bit linear opaque frame of the same sample count. The issue's goal: ≤ 1.3×.
    for (int samples : {1, 4}) {
        kinds.push_back({"linear, opaque, 16-bit", R"("background": [0, 0, 0, 1], "bit_depth": 16)", samples});
        kinds.push_back({"srgb, opaque, 16-bit", R"("background": [0, 0, 0, 1], "color_space": "srgb", "bit_depth": 16)", samples});
        kinds.push_back({"transparent black, 16-bit", R"("background": [0, 0, 0, 0], "channels": 4, "bit_depth": 16)", samples});
    }
    GlRenderer renderer;
    std::vector<Scene> scenes;
    for (const Kind& k : kinds) {
        std::string json = R"({"version": 1.2, "output": {"width": )" + std::to_string(size) + R"(, "height": )" + std::to_string(size) + R"(, "samples": )" +
                           std::to_string(k.samples) + ", " + k.output +
                           R"(}, "lights": [{"type": "point", "position": [3, 3, 5]}],
            "materials": {"red": {"diffuse": [0.8, 0.3, 0.3], "specular": [1, 1, 1], "shininess": 32}},
            "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball", "material": "red"}]})";
        ParseResult parsed = parseScene(json);
        if (!parsed.ok()) return std::fprintf(stderr, "output-kinds: %s does not parse\n", k.name), 2;
        scenes.push_back(std::move(*parsed.value));
    }
    // In blocks of `block` frames of one kind, the blocks interleaved: the first frame of a block
    // is left out, as it may reallocate the kept framebuffer (RenderTargets keeps one: a resolve
    // by shader draws into a multisample texture, a blit's frame into a renderbuffer), which a
    // stream of one kind never pays; so is the first round, where the programs compile.
    if (only >= int(kinds.size())) return std::fprintf(stderr, "output-kinds: --kind is 0 to %zu\n", kinds.size() - 1), 2;
    const int block = 5, rounds = (runs + block - 2) / (block - 1) + 1;
    for (int round = 0; round < rounds; ++round)
        for (size_t i = 0; i < kinds.size(); ++i)
            for (int j = 0; j < block && (only < 0 || size_t(only) == i); ++j) {
                RenderResult r = renderer.render(scenes[i]);
                auto t = Clock::now();
                std::string png = encodePng(r.image, PngCompression::Fast);
                double e = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
                if (round == 0 || j == 0) continue;
                Kind& k = kinds[i];
                k.draw.push_back(r.timings.drawMs), k.readback.push_back(r.timings.readbackMs), k.encode.push_back(e);
                k.total.push_back(r.timings.drawMs + r.timings.readbackMs + e);
                k.bytes = png.size();
            }
    std::printf("%s; S1's sphere at %d², medians of %zu runs in interleaved blocks of %d (ms)\n\n", renderer.description().c_str(), size,
                kinds[only < 0 ? 0 : size_t(only)].total.size(), block - 1);
    std::printf("  %-28s %7s %7s %9s %7s %7s %9s  %s\n", "output", "samples", "draw", "readback", "encode", "sum", "PNG bytes",
                only < 0 ? "× linear opaque" : "sum (ms)");
    for (const Kind& k : kinds) {
        if (k.total.empty()) continue; // not this --kind
        const Kind& base = *std::find_if(kinds.begin(), kinds.end(), [&](const Kind& b) { return b.samples == k.samples; });
        const double ratio = only < 0 ? median(k.total) / median(base.total) : median(k.total);
        std::printf("  %-28s %7d %7.2f %9.2f %7.2f %7.2f %9zu  %.2f\n", k.name, k.samples, median(k.draw), median(k.readback), median(k.encode),
                    median(k.total), k.bytes, ratio);
    }
    return 0;
}
