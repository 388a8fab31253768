// Frames between the server and a worker process over a Unix stream socket:
// a 16-byte header (magic, kind, payload length) and the payload.
#pragma once

#include "RenderJob.h"

#include <cstdint>
#include <optional>
#include <string>

namespace trompe::worker {

constexpr uint32_t magic = 0x54524d50; // "TRMP"
constexpr size_t headerSize = 16;

enum class Kind : uint32_t {
    Ready = 1,   // worker → server: the GL context is up; payload: renderer description
    Render = 2,  // server → worker: payload: the scene JSON
    Result = 3,  // worker → server: payload: encodeResult()
    Compare = 4, // server → worker: payload: the comparison request JSON
    Crash = 10,  // server → worker, test hook: abort() while "rendering"
    Hang = 11,   // server → worker, test hook: never answer, as an overrunning render
};

struct Header {
    Kind kind;
    uint64_t length;
};

std::string encodeHeader(Kind kind, uint64_t length);
std::optional<Header> decodeHeader(const uint8_t* bytes); // nullopt on a bad magic

// A JobResult as a payload: a JSON line with everything but the PNG, then the PNG bytes.
std::string encodeResult(const JobResult& job, const std::string& sceneHash);
// Returns false on a malformed payload (a worker bug: the server answers 500).
bool decodeResult(const std::string& payload, JobResult& job, std::string& sceneHash);

// Blocking helpers for the worker side.
bool writeFrame(int fd, Kind kind, const std::string& payload);
bool readFrame(int fd, Kind& kind, std::string& payload, uint64_t maxLength);

} // namespace trompe::worker
