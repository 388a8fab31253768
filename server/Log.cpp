#include "Log.h"

#include "protocol/JsonText.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>

namespace trompe {

namespace {

std::atomic<LogFormat> currentFormat{LogFormat::Text};

void writeJson(const nlohmann::json& line) {
    std::string text = jsonText(line) + "\n";
    std::fwrite(text.data(), 1, text.size(), stderr);
}

bool hex(const std::string& s) {
    for (char c : s)
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    return !s.empty();
}

} // namespace

void setLogFormat(LogFormat format) {
    currentFormat = format;
}

LogFormat logFormat() {
    return currentFormat;
}

void logFormatFromEnvironment() {
    const char* f = std::getenv("TROMPE_LOG_FORMAT");
    setLogFormat(f && std::string(f) == "json" ? LogFormat::Json : LogFormat::Text);
}

std::string utcTimestamp() {
    auto now = std::chrono::system_clock::now();
    std::time_t seconds = std::chrono::system_clock::to_time_t(now);
    int ms = int(std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
    std::tm utc{};
    gmtime_r(&seconds, &utc);
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min,
                  utc.tm_sec, ms);
    return buffer;
}

void logf(const char* level, const char* format, ...) {
    char buffer[2048];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    if (currentFormat == LogFormat::Text) {
        std::fprintf(stderr, "%s\n", buffer);
        return;
    }
    writeJson({{"time", utcTimestamp()}, {"level", level}, {"msg", buffer}});
}

void logRequest(const RequestLog& r) {
    if (currentFormat == LogFormat::Text) {
        char worker[24] = "";
        if (r.workerPid > 0) std::snprintf(worker, sizeof worker, " worker=%d", r.workerPid);
        std::string trace = r.traceId.empty() ? "" : " trace=" + r.traceId;
        std::fprintf(stderr, "%s %s %s %d %.1fms%s%s\n", r.requestId.c_str(), r.method.c_str(), r.path.c_str(), r.status, r.ms, worker, trace.c_str());
        return;
    }
    nlohmann::json line = {{"time", utcTimestamp()},
                           {"level", r.status >= 500   ? "error"
                                     : r.status >= 400 ? "warn"
                                                       : "info"},
                           {"request_id", r.requestId},
                           {"method", r.method},
                           {"path", r.path},
                           {"status", r.status},
                           {"ms", std::round(r.ms * 10) / 10}};
    if (r.workerPid > 0) line["worker_pid"] = r.workerPid;
    if (!r.traceId.empty()) line["trace_id"] = r.traceId;
    // Server-Timing "parse;dur=0.31, upload;dur=0.12, ..." → {"parse": 0.31, ...}
    if (!r.serverTiming.empty()) {
        nlohmann::json stages = nlohmann::json::object();
        std::istringstream items(r.serverTiming);
        std::string item;
        while (std::getline(items, item, ',')) {
            size_t start = item.find_first_not_of(' '), semi = item.find(";dur=");
            if (start == std::string::npos || semi == std::string::npos || semi <= start) continue;
            stages[item.substr(start, semi - start)] = std::atof(item.c_str() + semi + 5);
        }
        line["stages_ms"] = stages;
    }
    writeJson(line);
}

std::string traceIdOf(const std::string& t) {
    // version "-" trace-id "-" parent-id "-" flags
    if (t.size() < 55 || t[2] != '-' || t[35] != '-' || t[52] != '-') return "";
    std::string version = t.substr(0, 2), trace = t.substr(3, 32), parent = t.substr(36, 16), flags = t.substr(53, 2);
    if (!hex(version) || !hex(trace) || !hex(parent) || !hex(flags) || version == "ff") return "";
    if (version == "00" && t.size() != 55) return "";
    if (trace == std::string(32, '0') || parent == std::string(16, '0')) return "";
    return trace;
}

} // namespace trompe
