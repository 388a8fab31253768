#include "Readiness.h"

#include <nlohmann/json.hpp>

#include <string_view>

namespace trompe {

using nlohmann::json;

Response healthzResponse() {
    return jsonResponse(http::status::ok, {{"status", "ok"}});
}

Response readyzResponse(const Services& services) {
    // Ready means a render sent now would be taken: not draining, a worker up, room in the queue.
    const WorkerPool* pool = services.pool;
    const char* status = services.draining              ? "draining"
                         : !pool || pool->unavailable() ? "unavailable"
                         : !pool->ready()               ? "starting"
                         : pool->queueFull()            ? "saturated"
                                                        : "ready";
    bool ready = std::string_view(status) == "ready";
    json body = {{"status", status}};
    if (pool) body["workers_ready"] = pool->readyWorkers(), body["queued"] = pool->queued();
    Response res = jsonResponse(ready ? http::status::ok : http::status::service_unavailable, body);
    if (!ready) res.set(http::field::retry_after, "1");
    return res;
}

} // namespace trompe
