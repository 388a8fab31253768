// reference-render SCENE.json OUT.png [--analytic]: the CPU reference's image of a scene, to look at
// beside `trompe render`'s, and for accuracy figures.
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

int main(int argc, char** argv) {
    if (argc < 3) return std::fprintf(stderr, "usage: reference-render SCENE.json OUT.png [--analytic]\n"), 2;
    std::ifstream in(argv[1], std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    auto parsed = trompe::parseScene(text.str());
    if (!parsed.ok()) return std::fprintf(stderr, "%s: %s\n", parsed.problems[0].pointer.c_str(), parsed.problems[0].detail.c_str()), 1;
    bool analytic = argc > 3 && !std::strcmp(argv[3], "--analytic");
    auto result = trompe::reference::render(*parsed.value, {.analyticSpheres = analytic});
    std::string png = trompe::encodePng(result.image, trompe::PngCompression::Fast);
    std::ofstream(argv[2], std::ios::binary).write(png.data(), std::streamsize(png.size()));
    return 0;
}
