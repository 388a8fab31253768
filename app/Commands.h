// The in-process commands of `trompe` (render, validate, compare, --version), given their parsed
// arguments (app/main.cpp reads them with CLI11). Each returns the process's exit status.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace trompe::app {

// Exit statuses, the same for every command (the top-level help lists them).
enum Exit : int {
    ok = 0,
    invalidInput = 1, // a scene or comparison with problems (each printed with its JSON Pointer)
    usage = 2,        // bad arguments, or a file that cannot be read or written
    verdictFailed = 3 // compare --pass: some submission failed its conditions
};

struct RenderArgs {
    std::vector<std::string> scenes; // "-": standard input
    std::string output;              // OUT.png, DIR/ or "-"
    bool timings = false;
    std::string shard; // "INDEX/COUNT" or "COUNT", empty: none
};

struct ValidateArgs {
    std::vector<std::string> scenes;
    bool json = false;
};

struct CompareArgs {
    std::string expected;            // a scene or a PNG; "-": standard input
    std::vector<std::string> actual; // one PNG, or several (a class)
    bool mask = false;
    std::string maskPng;
    std::vector<std::string> maskObjects; // indices or names
    std::optional<double> threshold;
    std::vector<std::string> metrics;
    std::string heatmap; // a file (one actual) or a folder (several)
    bool objects = false;
    std::vector<std::string> pass; // "psnr>=35", "pixels_over_fraction<=0.01"
};

int render(const RenderArgs& args);
int validate(const ValidateArgs& args);
int compare(const CompareArgs& args);
// The build, and the GL renderer and version a render would use (EGL brought up to ask).
int version();

} // namespace trompe::app
