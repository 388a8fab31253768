// The trompe command: serve, worker, render, validate and compare.
#include "protocol/JsonText.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"
#include "renderer/MeshImport.h"
#include "server/RenderJob.h"
#include "server/Router.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <malloc.h>

using namespace trompe;

namespace {

const char* usage = "usage: trompe <command> [options]\n"
                    "\n"
                    "commands:\n"
                    "  serve [--host H] [--port N] [--workers N]   run the HTTP service (default 127.0.0.1:8080)\n"
                    "  render SCENE.json... -o OUT.png|DIR          render in-process, no server (several scenes: one context)\n"
                    "  validate SCENE.json...                       check scenes; every problem with its JSON Pointer\n"
                    "  compare EXPECTED ACTUAL.png                  score an image against a scene or PNG (as POST /v1/compare)\n"
                    "  worker --fd N                                a render worker (started by serve)\n"
                    "\n"
                    "`trompe <command> --help` shows each command's options; `trompe --version` the build. SCENE.json\n"
                    "may be - for standard input, and render's -o - writes the PNG to standard output.\n";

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

void printProblems(const JobResult& job, const std::string& prefix = "") {
    std::fprintf(stderr, "%s%d %s\n", prefix.c_str(), job.status, job.title.c_str());
    for (const Problem& p : job.problems)
        std::fprintf(stderr, "%s  %s: %s\n", prefix.c_str(), p.pointer.empty() ? "(document)" : p.pointer.c_str(), p.detail.c_str());
}

int renderCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::puts("usage: trompe render SCENE.json -o OUT.png [--timings]\n"
                  "       trompe render SCENE.json SCENE.json ... -o DIR [--timings]\n"
                  "Renders in-process with the service's renderer and writes the PNG. With several scenes, one GL\n"
                  "context renders them all (EGL starts once), each to DIR/<name>.png (DIR is created). A scene\n"
                  "with several images (format 1.1 views or buffers) writes one file per view and buffer,\n"
                  "OUT.<view>.<buffer>.png or DIR/<name>.<view>.<buffer>.png. A scene with problems is reported with its file name and the others are still rendered; the exit status\n"
                  "is 1 when any scene failed. --timings prints the stage timings (ms) to standard error.\n"
                  "--shard INDEX/COUNT renders only this shard's share of the scenes (those at positions\n"
                  "INDEX, INDEX + COUNT, ... of the list sorted by path), always into DIR, so COUNT processes given\n"
                  "the same list render every scene exactly once; --shard COUNT takes INDEX from\n"
                  "JOB_COMPLETION_INDEX (a Kubernetes Indexed Job).");
        return 0;
    }
    std::vector<std::string> scenePaths;
    std::string outPath;
    bool timings = false;
    long shardIndex = -1, shardCount = 0;
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "-o") && i + 1 < argc)
            outPath = argv[++i];
        else if (!std::strcmp(argv[i], "--shard") && i + 1 < argc) {
            std::string spec = argv[++i], index = spec.find('/') == std::string::npos ? "" : spec.substr(0, spec.find('/'));
            std::string count = spec.substr(spec.find('/') == std::string::npos ? 0 : spec.find('/') + 1);
            if (index.empty() && std::getenv("JOB_COMPLETION_INDEX")) index = std::getenv("JOB_COMPLETION_INDEX");
            char* end = nullptr;
            shardCount = std::strtol(count.c_str(), &end, 10);
            bool countOk = !count.empty() && *end == 0 && shardCount >= 1 && shardCount <= 100000;
            shardIndex = index.empty() ? -1 : std::strtol(index.c_str(), &end, 10);
            if (!countOk || index.empty() || *end != 0 || shardIndex < 0 || shardIndex >= shardCount)
                return std::fprintf(stderr, "render: --shard takes INDEX/COUNT with 0 <= INDEX < COUNT (or COUNT with JOB_COMPLETION_INDEX set), not \"%s\"\n", spec.c_str()), 2;
        }
        else if (!std::strcmp(argv[i], "--timings"))
            timings = true;
        else if (argv[i][0] == '-' && argv[i][1] != 0)
            return std::fprintf(stderr, "render: unknown option %s\n", argv[i]), 2;
        else
            scenePaths.emplace_back(argv[i]);
    }
    if (scenePaths.empty() || outPath.empty()) return std::fprintf(stderr, "usage: trompe render SCENE.json -o OUT.png (or SCENE.json ... -o DIR)\n"), 2;
    // Where each scene goes: OUT itself for one scene, DIR/<stem>.png for several (names must differ).
    bool many = scenePaths.size() > 1 || shardCount > 0;
    if (shardCount > 0) {
        // This shard's share of the sorted list: every process sorts alike, whatever the shell gave.
        std::sort(scenePaths.begin(), scenePaths.end());
        std::vector<std::string> share;
        for (size_t k = size_t(shardIndex); k < scenePaths.size(); k += size_t(shardCount)) share.push_back(scenePaths[k]);
        std::fprintf(stderr, "render: shard %ld of %ld: %zu of %zu scenes\n", shardIndex, shardCount, share.size(), scenePaths.size());
        scenePaths = std::move(share);
        if (scenePaths.empty()) return 0;
    }
    // One scene and -o DIR/ (a trailing slash, or an existing folder): DIR/<name>.png.
    std::error_code isDir;
    bool intoFolder = !many && outPath != "-" && (outPath.back() == '/' || std::filesystem::is_directory(outPath, isDir));
    if (intoFolder && scenePaths[0] == "-") return std::fprintf(stderr, "render: standard input (-) names no file in %s: give -o OUT.png\n", outPath.c_str()), 2;
    if (many && outPath == "-") return std::fprintf(stderr, "render: several scenes cannot all go to standard output: give -o DIR\n"), 2;
    many = many || intoFolder;
    std::vector<std::string> outPaths;
    std::set<std::string> names;
    for (const std::string& scene : scenePaths) {
        if (!many) {
            outPaths.push_back(outPath);
            break;
        }
        if (scene == "-") return std::fprintf(stderr, "render: standard input (-) names no output file: give it alone\n"), 2;
        std::string name = std::filesystem::path(scene).stem().string() + ".png";
        if (!names.insert(name).second) return std::fprintf(stderr, "render: two scenes would both be written to %s\n", name.c_str()), 2;
        outPaths.push_back((std::filesystem::path(outPath) / name).string());
    }
    std::error_code ec;
    if (many && !std::filesystem::create_directories(outPath, ec) && ec)
        return std::fprintf(stderr, "render: cannot create %s: %s\n", outPath.c_str(), ec.message().c_str()), 2;
    // Frame buffers reused from the heap across a batch, not faulted in afresh (see WorkerMain.cpp).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    GlRenderer renderer; // eglInitialize, once for every scene
    int status = 0;
    for (size_t k = 0; k < scenePaths.size(); ++k) {
        std::string prefix = many ? scenePaths[k] + ": " : "";
        std::string body;
        if (!readInput(scenePaths[k], body)) {
            std::fprintf(stderr, "render: cannot read %s\n", scenePaths[k].c_str());
            status = std::max(status, many ? 1 : 2);
            continue;
        }
        JobResult job = runJob(renderer, body);
        if (job.status != 200) {
            printProblems(job, prefix);
            status = std::max(status, 1);
            continue;
        }
        if (!job.views.empty()) { // several images (format 1.1): OUT.<view>.<buffer>.png each
            if (outPaths[k] == "-") {
                std::fprintf(stderr, "%srender: this scene gives several images (views or buffers), which cannot all go to standard output: give -o OUT.png\n",
                             prefix.c_str());
                status = std::max(status, many ? 1 : 2);
                continue;
            }
            std::string stem = outPaths[k];
            if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".png") == 0) stem.resize(stem.size() - 4);
            for (const EncodedView& view : job.views)
                for (const auto& [buffer, png] : view.pngs) {
                    std::string path = stem + "." + view.name + "." + bufferName(buffer) + ".png";
                    std::ofstream out(path, std::ios::binary);
                    out.write(png.data(), std::streamsize(png.size()));
                    if (!out) return std::fprintf(stderr, "render: cannot write %s\n", path.c_str()), 2;
                }
        } else if (outPaths[k] == "-") { // -o -: the PNG on standard output
            if (std::fwrite(job.png.data(), 1, job.png.size(), stdout) != job.png.size() || std::fflush(stdout) != 0)
                return std::fprintf(stderr, "render: cannot write to standard output\n"), 2;
        } else {
            std::ofstream out(outPaths[k], std::ios::binary);
            out.write(job.png.data(), std::streamsize(job.png.size()));
            if (!out) return std::fprintf(stderr, "render: cannot write %s\n", outPaths[k].c_str()), 2;
        }
        if (timings)
            std::fprintf(stderr, "%sparse %.2f upload %.2f draw %.2f readback %.2f encode %.2f ms (%s)\n", prefix.c_str(), job.parseMs, job.stages.uploadMs,
                         job.stages.drawMs, job.stages.readbackMs, job.encodeMs, renderer.description().c_str());
    }
    return status;
}

int validateCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv) || argc < 3) {
        std::puts("usage: trompe validate SCENE.json [SCENE.json ...] [--format text|json]\n"
                  "Checks each scene (- reads standard input). Exits 0 when all are valid, 1 when any is not, 2 when a\n"
                  "file cannot be read. --format text (the default) prints \"valid\" or the status and title on standard\n"
                  "output and every problem with its JSON Pointer on standard error (with several files, each line starts\n"
                  "with the file name); --format json prints one JSON line per file on standard output: the service's\n"
                  "problem+json (type, title, status, detail, pointer, errors, offset for 400) with \"file\" added, or\n"
                  "{\"file\": ..., \"valid\": true}.");
        return argc < 3 ? 2 : 0;
    }
    bool json = false;
    std::vector<std::string> paths;
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--format") && i + 1 < argc) {
            std::string format = argv[++i];
            if (format != "text" && format != "json") return std::fprintf(stderr, "validate: --format is text or json, not \"%s\"\n", format.c_str()), 2;
            json = format == "json";
        } else {
            paths.emplace_back(argv[i]);
        }
    }
    if (paths.empty()) return std::fprintf(stderr, "usage: trompe validate SCENE.json [SCENE.json ...] [--format text|json]\n"), 2;
    bool allValid = true, many = paths.size() > 1;
    for (const std::string& path : paths) {
        std::string body;
        if (!readInput(path, body)) return std::fprintf(stderr, "validate: cannot read %s\n", path.c_str()), 2;
        ParseResult parsed = parseScene(body);
        if (parsed.ok()) {
            // Mesh files too: their content is part of the scene's validity.
            std::vector<Problem> problems = importMeshFiles(*parsed.scene);
            if (!problems.empty()) parsed.status = 422, parsed.problems = std::move(problems);
        }
        std::string prefix = many ? path + ": " : "";
        JobResult failure = parsed.ok() ? JobResult{} : failureOf(parsed);
        allValid = allValid && parsed.ok();
        if (json) {
            nlohmann::json line = {{"file", path}, {"valid", true}};
            if (!parsed.ok()) {
                line = nlohmann::json::parse(problemResponse(failure.status, failure.status == 400 ? "invalid-json" : "invalid-scene", failure.title,
                                                             failure.problems, failure.byteOffset)
                                                 .body());
                line["file"] = path;
            }
            std::printf("%s\n", jsonText(line).c_str());
            continue;
        }
        if (parsed.ok()) {
            std::printf("%svalid\n", prefix.c_str());
            continue;
        }
        std::printf("%s%d %s\n", prefix.c_str(), failure.status, failure.title.c_str());
        for (const Problem& p : failure.problems)
            std::fprintf(stderr, "%s  %s: %s\n", prefix.c_str(), p.pointer.empty() ? "(document)" : p.pointer.c_str(), p.detail.c_str());
    }
    return allValid ? 0 : 1;
}

std::string pngDataUri(const std::string& bytes) {
    return "data:image/png;base64," + base64Encode(bytes);
}

int compareCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::puts("usage: trompe compare EXPECTED ACTUAL.png [--mask] [--threshold T] [--metrics rmse,ssim,...] [--heatmap OUT.png]\n"
                  "Scores ACTUAL.png against EXPECTED, a PNG or a scene (rendered in-process), as POST /v1/compare does,\n"
                  "and prints the metrics as JSON. --mask compares object pixels only; --heatmap writes the differences.");
        return 0;
    }
    std::vector<std::string> paths;
    nlohmann::json request = nlohmann::json::object();
    std::string heatmapPath;
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--mask")) {
            request["mask"] = true;
        } else if (!std::strcmp(argv[i], "--threshold") && i + 1 < argc) {
            const char* text = argv[++i];
            char* end = nullptr;
            double t = std::strtod(text, &end);
            if (!*text || *end || !std::isfinite(t))
                return std::fprintf(stderr, "compare: --threshold takes a number (0..1, a fraction of full scale), not \"%s\"\n", text), 2;
            request["threshold"] = t; // its range is checked with the request, as the service does
        } else if (!std::strcmp(argv[i], "--metrics") && i + 1 < argc) {
            std::stringstream list(argv[++i]);
            request["metrics"] = nlohmann::json::array();
            for (std::string name; std::getline(list, name, ',');) request["metrics"].push_back(name);
        } else if (!std::strcmp(argv[i], "--heatmap") && i + 1 < argc) {
            heatmapPath = argv[++i];
            if (heatmapPath == "-") return std::fprintf(stderr, "compare: the metrics go to standard output; give --heatmap a file\n"), 2;
            request["heatmap"] = true;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            return std::fprintf(stderr, "compare: unknown option %s\n", argv[i]), 2;
        } else {
            paths.push_back(argv[i]);
        }
    }
    if (paths.size() != 2) return std::fprintf(stderr, "usage: trompe compare EXPECTED ACTUAL.png\n"), 2;
    std::string expected, actual;
    if (!readInput(paths[0], expected)) return std::fprintf(stderr, "compare: cannot read %s\n", paths[0].c_str()), 2;
    if (!readInput(paths[1], actual)) return std::fprintf(stderr, "compare: cannot read %s\n", paths[1].c_str()), 2;
    if (expected.rfind("\x89PNG", 0) == 0) {
        request["expected"] = pngDataUri(expected);
    } else {
        auto scene = nlohmann::json::parse(expected, nullptr, false);
        if (scene.is_discarded()) return std::fprintf(stderr, "compare: %s is neither a PNG nor JSON\n", paths[0].c_str()), 2;
        request["expected"] = scene; // validated, problems and all, by runCompare
    }
    request["actual"] = pngDataUri(actual);
    GlRenderer renderer;
    JobResult job = runCompare(renderer, jsonText(request));
    if (job.status != 200) {
        printProblems(job);
        return 1;
    }
    auto answer = nlohmann::json::parse(job.json);
    if (!heatmapPath.empty()) {
        std::string png;
        decodeDataUri(answer["heatmap"].get<std::string>(), png);
        std::ofstream out(heatmapPath, std::ios::binary);
        out.write(png.data(), std::streamsize(png.size()));
        if (!out) return std::fprintf(stderr, "compare: cannot write %s\n", heatmapPath.c_str()), 2;
        answer.erase("heatmap");
    }
    std::puts(jsonText(answer, 2).c_str());
    return 0;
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
    if (command == "--version" || command == "-V") return std::printf("trompe %s\n", TROMPE_BUILD_ID), 0;
    try {
        if (command == "render") return renderCommand(argc, argv);
        if (command == "validate") return validateCommand(argc, argv);
        if (command == "compare") return compareCommand(argc, argv);
        if (command == "serve") return serveCommand(argc, argv);
        if (command == "worker") return workerCommand(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "trompe %s: %s\n", command.c_str(), e.what());
        return 1;
    }
    std::fprintf(stderr, "trompe: unknown command \"%s\"\n\n%s", command.c_str(), usage);
    return 2;
}
