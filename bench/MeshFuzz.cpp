// Mutation fuzzing of the mesh-file import: every mesh file of a scene is a seed; each mutant
// (byte flips, digit and separator swaps, deletions, duplications, truncations, large numbers)
// is imported in-process, and the slowest is kept. Before each import the input is written to
// DIR/current.<format>: if the process hangs (alarm after 10 s) or crashes, that file is the case.
//   mesh-fuzz SCENE.json [--mutants N] [--seed S] [--body] [--dir DIR]
// --body mutates only what follows a PLY's end_header line.
#include "assets/Base64.h"
#include "assets/MeshImport.h"
#include "protocol/SceneParser.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

using namespace trompe;

namespace {

const char* nameOf(MeshFileFormat f) {
    switch (f) {
    case MeshFileFormat::Obj:
        return "obj";
    case MeshFileFormat::Gltf:
        return "gltf";
    case MeshFileFormat::Ply:
        return "ply";
    case MeshFileFormat::Stl:
        return "stl";
    }
    return "";
}

std::string mutate(std::string s, std::mt19937& rng, bool bodyOnly) {
    size_t lo = 0;
    if (bodyOnly && s.find("end_header\n") != std::string::npos) lo = s.find("end_header\n") + 11;
    for (int e = 0, edits = 1 + int(rng() % 8); e < edits && s.size() > lo; ++e) {
        size_t at = lo + rng() % (s.size() - lo);
        switch (rng() % 6) {
        case 0:
            s[at] = char(rng());
            break;
        case 1:
            s.erase(at, 1 + rng() % 16);
            break;
        case 2:
            s.insert(at, s.substr(rng() % s.size(), 1 + rng() % 32));
            break;
        case 3:
            s[at] = "0123456789-.e \n/"[rng() % 16];
            break;
        case 4:
            s.resize(at);
            break;
        default: {
            static const char* numbers[] = {"99999999", "-1", "4294967295", "1e38", "nan", "0"};
            s.insert(at, numbers[rng() % 6]);
        }
        }
    }
    return s;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: mesh-fuzz SCENE.json [--mutants N] [--seed S] [--body] [--dir DIR]\n");
        return 2;
    }
    int mutants = 3000;
    unsigned seed = 1;
    bool bodyOnly = false;
    std::string dir = ".";
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--mutants") && i + 1 < argc)
            mutants = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
            seed = unsigned(std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--body"))
            bodyOnly = true;
        else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc)
            dir = argv[++i];
    }
    std::ifstream in(argv[1]);
    std::stringstream text;
    text << in.rdbuf();
    ParseResult parsed = parseScene(text.str());
    if (!parsed.ok()) {
        std::fprintf(stderr, "%s: not a valid scene\n", argv[1]);
        return 2;
    }
    std::mt19937 rng(seed);
    for (const auto& [name, mesh] : parsed.value->meshes) {
        const auto* file = std::get_if<MeshFile>(&mesh.source);
        if (!file) continue;
        std::string bytes;
        bytes = decodeDataUri(file->data).value_or(std::string());
        int refused = 0;
        double slowest = 0;
        std::string format = nameOf(file->format);
        for (int i = 0; i < mutants; ++i) {
            std::string input = mutate(bytes, rng, bodyOnly);
            if (input.rfind("data:", 0) == 0) continue; // would be read as a data URI
            {
                std::ofstream out(dir + "/current." + format, std::ios::binary);
                out << input;
            }
            alarm(10);
            Scene scene;
            Mesh m;
            m.source = MeshFile{file->format, input, file->files};
            scene.meshes["m"] = m;
            auto start = std::chrono::steady_clock::now();
            refused += !importMeshFiles(scene).empty();
            double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
            alarm(0);
            if (ms > slowest) {
                slowest = ms;
                std::ofstream out(dir + "/slowest." + format, std::ios::binary);
                out << input;
            }
        }
        std::printf("%-10s %-4s %6d mutants, %6d refused, slowest %.1f ms\n", name.c_str(), format.c_str(), mutants, refused, slowest);
    }
    return 0;
}
