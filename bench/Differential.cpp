// differential [--scenes N] [--seed S] [--size P] [--out DIR] | --check SCENE.json: N random valid scenes from seed S on
// (support/Differential.h), each rendered by Trompe's GL renderer and by the CPU
// reference and compared by the format's Conformance rule. Prints the pass rate overall and per
// feature; with --out, each failing scene is shrunk to a minimal one and saved as DIR/seed-S.json
// (--check compares one such file again; --dump DIR only writes the N scenes as DIR/seed-S.json, for
// bench/same-reference.sh).
#include "support/Differential.h"
#include "assets/MeshImport.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

using namespace trompe;

int main(int argc, char** argv) {
    uint64_t first = 1;
    int scenes = 1000, size = 96;
    std::string out, check, dump; // --check FILE: compares one saved scene instead
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--scenes"))
            scenes = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--seed"))
            first = std::strtoull(argv[i + 1], nullptr, 10);
        else if (!std::strcmp(argv[i], "--size"))
            size = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--out"))
            out = argv[i + 1];
        else if (!std::strcmp(argv[i], "--check"))
            check = argv[i + 1];
        else if (!std::strcmp(argv[i], "--dump"))
            dump = argv[i + 1];
        else
            return std::fprintf(stderr, "usage: differential [--scenes N] [--seed S] [--size P] [--out DIR | --dump DIR]\n"), 2;
    }
    if (!dump.empty()) {
        std::filesystem::create_directories(dump);
        for (int k = 0; k < scenes; ++k)
            std::ofstream(dump + "/seed-" + std::to_string(first + uint64_t(k)) + ".json")
                << reference::randomScene(first + uint64_t(k), size).scene.dump(2) << "\n";
        return 0;
    }
    GlRenderer renderer;
    // The image of `buffer` in a render: its single colour image, or its first view's (buffers other
    // than ["color"] come as a view); empty where there is none.
    auto imageOf = [](const RenderResult& r, Buffer buffer) {
        if (r.views.empty()) return buffer == Buffer::Color ? r.image : Image{};
        for (const RenderedImage& image : r.views[0].images)
            if (image.buffer == buffer) return image.image;
        return Image{};
    };
    // Over > 0 under the Conformance rule (the colour's, then the uv buffer's), or a render error.
    auto fails = [&](const nlohmann::json& json, reference::Conformance& c) {
        if (!reference::withinConformance(json)) return false; // shrinking must not leave the rule's domain
        ParseResult r = parseScene(json.dump());
        if (!r.ok()) return false;
        Scene scene = *r.value;
        if (!importMeshFiles(scene).empty()) return false;
        RenderResult gl = renderer.render(scene);
        if (gl.problem) {
            c.error = gl.problem->detail;
            return true;
        }
        reference::Result ref = reference::render(scene);
        // Conformance, version 1.2: bit_depth 16 within 8 levels of 65535.
        c = reference::conformance(imageOf(gl, Buffer::Color), ref, true, scene.output.bitDepth == 16 ? 8 : 1);
        if (c.over == 0 && scene.output.wants(Buffer::Uv)) c = reference::uvConformance(imageOf(gl, Buffer::Uv), ref);
        if (c.over == 0 && scene.output.wants(Buffer::ObjectId)) c = reference::idConformance(imageOf(gl, Buffer::ObjectId), ref);
        return c.over > 0;
    };
    if (!check.empty()) {
        std::ifstream in(check);
        reference::Conformance c;
        bool failed = fails(nlohmann::json::parse(in), c);
        std::printf("%s: %s, %s: %zu of %zu pixels beyond the rule's levels (worst %d beyond, first at %d,%d)\n", check.c_str(),
                    c.error.empty() ? "rendered" : c.error.c_str(), c.image.c_str(), c.over, c.pixels, c.worst, c.firstX, c.firstY);
        return failed ? 1 : 0;
    }
    std::map<std::string, std::pair<int, int>> perFeature; // passed, seen
    int passed = 0;
    size_t pixels = 0;
    if (!out.empty()) std::filesystem::create_directories(out);
    for (int k = 0; k < scenes; ++k) {
        uint64_t seed = first + uint64_t(k);
        auto random = reference::randomScene(seed, size);
        reference::Conformance c;
        bool failed = fails(random.scene, c);
        pixels += c.pixels;
        passed += !failed;
        for (const auto& f : random.features) {
            perFeature[f].second++;
            perFeature[f].first += !failed;
        }
        if (failed) {
            if (!c.error.empty())
                std::printf("seed %llu: render error: %s\n", (unsigned long long)seed, c.error.c_str());
            else
                std::printf("seed %llu: %s: %zu of %zu pixels beyond the rule's levels (worst %d beyond, first at %d,%d)\n", (unsigned long long)seed,
                            c.image.c_str(), c.over, c.pixels, c.worst, c.firstX, c.firstY);
            if (!out.empty()) {
                auto small = reference::shrink(random.scene, [&](const nlohmann::json& s) {
                    reference::Conformance ignored;
                    return fails(s, ignored);
                });
                std::ofstream(out + "/seed-" + std::to_string(seed) + ".json") << small.dump(2) << "\n";
            }
        }
    }
    std::printf("\n%d of %d scenes conform (%.1f %%), %zu pixels compared; %dx%d on %s\n\n", passed, scenes, 100.0 * passed / scenes, pixels, size, size,
                renderer.description().c_str());
    std::printf("%-28s %8s %8s\n", "feature", "scenes", "conform");
    for (const auto& [f, counts] : perFeature) std::printf("%-28s %8d %7.1f%%\n", f.c_str(), counts.second, 100.0 * counts.first / counts.second);
    return passed == scenes ? 0 : 1;
}
