// Frames between the server and a worker process over a Unix stream socket:
// a 16-byte header (magic, kind, payload length) and the payload.
#pragma once

#include "RenderJob.h"

#include <chrono>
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
    Alive = 5,   // worker → server, every heartbeatInterval once Ready, rendering or not; no payload
    Crash = 10,  // server → worker, test hook: abort() while "rendering"
    Hang = 11,   // server → worker, test hook: never answer, as an overrunning render
};

// A worker's heartbeat: a thread of its own sends Alive this often, so a worker whose process is
// stopped (SIGSTOP, a frozen cgroup) goes quiet within a beat, while one busy rendering does not
// (WorkerPoolConfig::unresponsiveAfter).
constexpr std::chrono::milliseconds heartbeatInterval{250};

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

// Blocking helpers for the worker side. Writes from several threads (the job's answer, the
// heartbeat) must be serialised by the caller: a frame is written in pieces.
bool writeFrame(int fd, Kind kind, const std::string& payload);
bool readFrame(int fd, Kind& kind, std::string& payload, uint64_t maxLength);

} // namespace trompe::worker
