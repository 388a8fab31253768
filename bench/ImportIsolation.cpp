// What reading a mesh file in a child process costs (assets/codecs/Isolated.h): each Assimp-read
// mesh file of the scenes given, read N times in-process and N times in a forked child,
// alternating, in a process holding --resident MiB (a warm worker holds ~160), by wall time.
//   import-isolation SCENE.json... [--runs N] [--resident MiB]
#include "assets/MeshImport.h"
#include "assets/codecs/Isolated.h"
#include "protocol/SceneParser.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

using namespace trompe;

namespace {

double medianOf(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    int runs = 50;
    size_t residentMiB = 160;
    std::vector<std::string> scenes;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--runs") && i + 1 < argc)
            runs = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--resident") && i + 1 < argc)
            residentMiB = size_t(std::atol(argv[++i]));
        else
            scenes.push_back(argv[i]);
    }
    std::vector<char> ballast(residentMiB << 20);
    for (size_t i = 0; i < ballast.size(); i += 4096) ballast[i] = char(i);
    Expected<const codecs::Module*> module = codecs::module();
    if (!module) return std::fprintf(stderr, "%s\n", module.error().c_str()), 1;
    std::printf("%-28s %6s %12s %12s %8s\n", "mesh file", "runs", "in-process", "isolated", "ratio");
    for (const std::string& path : scenes) {
        std::ifstream in(path, std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        ParseResult parsed = parseScene(text.str());
        if (!parsed.ok()) return std::fprintf(stderr, "%s: not a valid scene\n", path.c_str()), 1;
        for (const auto& [name, mesh] : parsed.value->meshes) {
            const auto* file = std::get_if<MeshFile>(&mesh.source);
            if (!file || file->format == MeshFileFormat::Ply) continue;
            Expected<MeshFileBytes> bytes = meshFileBytes(*file);
            if (!bytes) return std::fprintf(stderr, "%s: %s\n", name.c_str(), bytes.error().c_str()), 1;
            const auto& [files, mainName] = *bytes;
            std::vector<double> direct, isolated;
            for (int r = 0; r < runs; ++r) {
                for (bool child : {false, true}) {
                    auto start = std::chrono::steady_clock::now();
                    Expected<codecs::ImportedFile> read = child ? codecs::readMeshFileIsolated(**module, files, mainName, file->format, true)
                                                                : (*module)->readMeshFile(files, mainName, file->format, true);
                    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
                    if (!read) return std::fprintf(stderr, "%s: %s\n", name.c_str(), read.error().c_str()), 1;
                    (child ? isolated : direct).push_back(ms);
                }
            }
            double a = medianOf(direct), b = medianOf(isolated);
            std::printf("%-28s %6d %9.3f ms %9.3f ms %7.2fx\n", (name + " (" + mainName.substr(mainName.rfind('.') + 1) + ")").c_str(), runs, a, b, b / a);
        }
    }
    std::printf("medians; the process holds %zu MiB besides\n", residentMiB);
}
