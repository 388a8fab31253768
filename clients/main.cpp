// The trompe command: serve, worker, render and validate.
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"
#include "renderer/MeshImport.h"
#include "server/RenderJob.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace trompe;

namespace {

const char* usage = "usage: trompe <command> [options]\n"
                    "\n"
                    "commands:\n"
                    "  serve [--host H] [--port N] [--workers N]   run the HTTP service (default 127.0.0.1:8080)\n"
                    "  render SCENE.json -o OUT.png                 render in-process, no server\n"
                    "  validate SCENE.json                          check a scene; problems as problem+json\n"
                    "  worker --fd N                                a render worker (started by serve)\n"
                    "\n"
                    "`trompe <command> --help` shows each command's options. SCENE.json may be - for standard input.\n";

bool readInput(const std::string& path, std::string& out) {
    if (path == "-") {
        std::ostringstream s;
        s << std::cin.rdbuf();
        out = s.str();
        return true;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream s;
    s << in.rdbuf();
    out = s.str();
    return true;
}

bool wantsHelp(int argc, char** argv) {
    for (int i = 2; i < argc; ++i)
        if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return true;
    return false;
}

void printProblems(const JobResult& job) {
    std::fprintf(stderr, "%d %s\n", job.status, job.title.c_str());
    for (const Problem& p : job.problems) std::fprintf(stderr, "  %s: %s\n", p.pointer.empty() ? "(document)" : p.pointer.c_str(), p.detail.c_str());
}

int renderCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::puts("usage: trompe render SCENE.json -o OUT.png [--timings]\n"
                  "Renders the scene in-process with the service's renderer and writes the PNG.\n"
                  "--timings prints the stage timings (ms) to standard error.");
        return 0;
    }
    std::string scenePath, outPath;
    bool timings = false;
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "-o") && i + 1 < argc)
            outPath = argv[++i];
        else if (!std::strcmp(argv[i], "--timings"))
            timings = true;
        else if (scenePath.empty())
            scenePath = argv[i];
        else
            return std::fprintf(stderr, "render: unexpected argument %s\n", argv[i]), 2;
    }
    if (scenePath.empty() || outPath.empty()) return std::fprintf(stderr, "usage: trompe render SCENE.json -o OUT.png\n"), 2;
    std::string body;
    if (!readInput(scenePath, body)) return std::fprintf(stderr, "render: cannot read %s\n", scenePath.c_str()), 2;
    GlRenderer renderer;
    JobResult job = runJob(renderer, body);
    if (job.status != 200) {
        printProblems(job);
        return 1;
    }
    std::ofstream out(outPath, std::ios::binary);
    out.write(job.png.data(), std::streamsize(job.png.size()));
    if (!out) return std::fprintf(stderr, "render: cannot write %s\n", outPath.c_str()), 2;
    if (timings)
        std::fprintf(stderr, "parse %.2f upload %.2f draw %.2f readback %.2f encode %.2f ms (%s)\n", job.parseMs, job.stages.uploadMs, job.stages.drawMs,
                     job.stages.readbackMs, job.encodeMs, renderer.description().c_str());
    return 0;
}

int validateCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv) || argc < 3) {
        std::puts("usage: trompe validate SCENE.json [SCENE.json ...]\n"
                  "Checks each scene. Exits 0 when all are valid; otherwise prints every problem with its JSON Pointer\n"
                  "(with several files, each line starts with the file name) and exits 1.");
        return argc < 3 ? 2 : 0;
    }
    bool allValid = true, many = argc > 3;
    for (int i = 2; i < argc; ++i) {
        std::string body;
        if (!readInput(argv[i], body)) return std::fprintf(stderr, "validate: cannot read %s\n", argv[i]), 2;
        ParseResult parsed = parseScene(body);
        if (parsed.ok()) {
            // Mesh files too: their content is part of the scene's validity.
            std::vector<Problem> problems = importMeshFiles(*parsed.scene);
            if (!problems.empty()) parsed.status = 422, parsed.problems = std::move(problems);
        }
        std::string prefix = many ? std::string(argv[i]) + ": " : "";
        if (parsed.ok()) {
            std::printf("%svalid\n", prefix.c_str());
            continue;
        }
        allValid = false;
        JobResult failure = failureOf(parsed);
        std::printf("%s%d %s\n", prefix.c_str(), failure.status, failure.title.c_str());
        for (const Problem& p : failure.problems)
            std::fprintf(stderr, "%s  %s: %s\n", prefix.c_str(), p.pointer.empty() ? "(document)" : p.pointer.c_str(), p.detail.c_str());
    }
    return allValid ? 0 : 1;
}

} // namespace

int serveCommand(int argc, char** argv);
int workerCommand(int argc, char** argv);

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::fputs(usage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    std::string command = argv[1];
    try {
        if (command == "render") return renderCommand(argc, argv);
        if (command == "validate") return validateCommand(argc, argv);
        if (command == "serve") return serveCommand(argc, argv);
        if (command == "worker") return workerCommand(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "trompe %s: %s\n", command.c_str(), e.what());
        return 1;
    }
    std::fprintf(stderr, "trompe: unknown command \"%s\"\n\n%s", command.c_str(), usage);
    return 2;
}
