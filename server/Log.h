// The service's log on standard error: plain text lines (the default) or, with
// `serve --log-format json`, one JSON object per line with a timestamp and a level, for log
// collectors. Workers inherit the format (TROMPE_LOG_FORMAT in their environment).
#pragma once

#include <string>

namespace trompe {

enum class LogFormat { Text, Json };
void setLogFormat(LogFormat format);
LogFormat logFormat();
// From TROMPE_LOG_FORMAT ("json" or anything else): what a worker process calls first.
void logFormatFromEnvironment();

// printf-style; the text format writes the line as is, JSON writes {"time", "level", "msg"}.
void logf(const char* level, const char* format, ...) __attribute__((format(printf, 2, 3)));

// One answered request.
struct RequestLog {
    std::string requestId, method, path, traceId, serverTiming;
    int status = 0, workerPid = 0;
    double ms = 0;
};
void logRequest(const RequestLog& r);

// "2026-12-16T15:31:43.123Z"
std::string utcTimestamp();

// The trace id of a W3C traceparent header ("00-<32 hex>-<16 hex>-<2 hex>"), or "" when the
// header is absent or malformed (ids of all zeros and version ff are invalid).
std::string traceIdOf(const std::string& traceparent);

} // namespace trompe
