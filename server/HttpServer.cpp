#include "HttpServer.h"

#include "Log.h"

#include "Admission.h"
#include "RenderJob.h"
#include "protocol/JsonScan.h"
#include "protocol/JsonText.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <sys/resource.h>

#ifndef TROMPE_BUILD_ID
#define TROMPE_BUILD_ID "dev"
#endif

namespace trompe {

namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;

namespace {

using Clock = std::chrono::steady_clock;
// The request line and header fields, in bytes. The read buffer holds no more than this either, so
// a chunked trailer (which Beast 1.74 does not count against the header limit, and whose fields it
// stores with 16-bit lengths, throwing std::length_error past 65,535 bytes) is refused as 431.
constexpr uint32_t headerLimit = 64 * 1024;
// After an answer that closes the connection (413, 400, 408, ...), what the client is still sending
// is read and dropped for up to this long, so that it reads the answer instead of a reset.
constexpr auto lingerTime = std::chrono::seconds(5);

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    HttpSession(tcp::socket socket, HttpServer& server) : stream_(std::move(socket)), timer_(stream_.get_executor()), server_(server) {
        server_.sessionOpened();
    }
    ~HttpSession() { server_.sessionClosed(); }

    void run() {
        asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->guard("start", [&] { self->readHeader(); }); });
    }

private:
    // Every handler runs through here: an exception (a bug) costs this request a 500, never the process.
    template <class F> void guard(const char* where, F&& f) {
        try {
            f();
        } catch (const std::exception& e) {
            fault(where, e.what());
        } catch (...) {
            fault(where, "unknown exception");
        }
    }

    void fault(const char* where, const char* what) {
        server_.internalError(where, what);
        if (faulted_ || writing_) return close();
        faulted_ = true;
        try {
            sendProblemAndClose(500, "internal-error", "Internal server error",
                                "the server met an internal error on this request and carried on; quote the X-Request-Id to report it");
        } catch (...) {
            close();
        }
    }

    // A deadline on the read in progress: when it passes, the read is cancelled (not the socket
    // closed, as beast::tcp_stream's own expiry would), so that a 408 can still be written.
    void arm(int ms) {
        timedOut_ = false;
        uint64_t generation = ++armed_; // a stale expiry, queued as its read completed, does nothing
        timer_.expires_after(std::chrono::milliseconds(ms));
        timer_.async_wait([self = shared_from_this(), generation](beast::error_code ec) {
            if (ec || generation != self->armed_) return;
            self->timedOut_ = true;
            beast::error_code ignored;
            self->stream_.socket().cancel(ignored);
        });
    }

    void readHeader() {
        parser_.emplace();
        parser_->header_limit(headerLimit);
        parser_->body_limit(server_.config().maxBodyBytes);
        stream_.expires_never();
        arm(server_.config().headerTimeoutMs);
        http::async_read_header(stream_, buffer_, *parser_,
                                [self = shared_from_this()](beast::error_code ec, size_t) { self->guard("header", [&] { self->onHeader(ec); }); });
    }

    void onHeader(beast::error_code ec) {
        timer_.cancel();
        started_ = Clock::now();
        requestId_.clear(); // the request's own, once its header is read; else a fresh one in send()
        origin_.clear();
        method_.clear();
        target_.clear();
        if (timedOut_) {
            // An idle keep-alive connection just closes; a request begun and not finished gets its 408.
            if (!parser_->got_some() && buffer_.size() == 0) return close();
            return sendProblemAndClose(408, "request-timeout", "Request timeout",
                                       "the request's header did not arrive within " + std::to_string(server_.config().headerTimeoutMs) + " ms");
        }
        if (ec == http::error::end_of_stream || ec == asio::error::operation_aborted || ec == asio::error::connection_reset || ec == asio::error::eof)
            return close();
        // Beast compares Content-Length with body_limit while parsing the header, before any body.
        if (ec == http::error::body_limit)
            return sendProblemAndClose(413, "payload-too-large", "The body is too large",
                                       "Content-Length exceeds the limit of " + std::to_string(server_.config().maxBodyBytes) + " bytes");
        if (ec == http::error::header_limit || ec == http::error::buffer_overflow)
            return sendProblemAndClose(431, "header-fields-too-large", "Request header fields too large",
                                       "the request's header exceeds " + std::to_string(headerLimit) + " bytes");
        if (ec) return sendProblemAndClose(400, "bad-request", "Malformed HTTP request", "the request could not be parsed: " + ec.message());
        const auto& header = parser_->get();
        requestId_ = requestIdFor(header);
        traceId_ = traceIdOf(std::string(header["traceparent"]));
        origin_ = std::string(header[http::field::origin]);
        method_ = std::string(header.method_string());
        target_ = std::string(header.target());
        // RFC 9112 §6.1: Transfer-Encoding in an HTTP/1.0 request is faulty framing (a smuggling shape).
        if (header.version() < 11 && parser_->chunked())
            return sendProblemAndClose(400, "bad-request", "Malformed HTTP request", "Transfer-Encoding is not defined for HTTP/1.0");
        // The limit is checked from Content-Length before any of the body is read.
        auto length = parser_->content_length();
        if (length && *length > server_.config().maxBodyBytes)
            return sendProblemAndClose(413, "payload-too-large", "The body is too large",
                                       "Content-Length is " + std::to_string(*length) + " bytes, the limit is " +
                                           std::to_string(server_.config().maxBodyBytes));
        auto expect = header.find(http::field::expect);
        if (expect != header.end() && beast::iequals(expect->value(), "100-continue")) {
            auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, 11);
            stream_.expires_after(std::chrono::milliseconds(server_.config().readTimeoutMs));
            http::async_write(stream_, *cont, [self = shared_from_this(), cont](beast::error_code ec, size_t) {
                self->guard("continue", [&] {
                    if (ec) return self->close();
                    self->readBody();
                });
            });
            return;
        }
        readBody();
    }

    void readBody() {
        // A request with Content-Length: 0, or with neither length nor chunking (RFC 9112 §6.3: an
        // empty body), is complete with its header: a read now would wait for bytes that never come.
        if (parser_->is_done()) return onBody({});
        stream_.expires_never();
        arm(server_.config().readTimeoutMs);
        // A render's or a comparison's JSON values are counted as the body arrives: a document
        // over the budget is refused as soon as it is (60 MB of "0," is refused at the budget's
        // count, not after the whole upload and a scan of it), and nothing scans it again.
        const auto& header = parser_->get();
        std::string_view target(header.target().data(), header.target().size());
        std::string_view path = target.substr(0, target.find('?'));
        counting_ = header.method() == http::verb::post && (path == "/v1/render" || path == "/v1/compare");
        counter_ = JsonValueCounter{};
        counted_ = 0;
        if (!counting_) {
            http::async_read(stream_, buffer_, *parser_,
                             [self = shared_from_this()](beast::error_code ec, size_t) { self->guard("body", [&] { self->onBody(ec); }); });
            return;
        }
        readSomeBody();
    }

    void readSomeBody() {
        http::async_read_some(stream_, buffer_, *parser_,
                              [self = shared_from_this()](beast::error_code ec, size_t) { self->guard("body", [&] { self->onSomeBody(ec); }); });
    }

    void onSomeBody(beast::error_code ec) {
        if (!ec && !timedOut_) {
            const std::string& body = parser_->get().body();
            if (body.size() > counted_) {
                counter_.feed(std::string_view(body).substr(counted_));
                counted_ = body.size();
            }
            ParseBudget budget = JobLimits{server_.config().maxSceneMemory}.parseBudget();
            if (counter_.total() > budget.maxValues) {
                timer_.cancel();
                Expected<void, Problem> within = checkParseBudget(counter_.count(), budget, !parser_->is_done());
                closeAfterWrite_ = true; // the rest of the body is not read: the connection lingers, then closes
                return send(problemResponse(422, "over-budget", overBudgetTitle, {within.error()}), false);
            }
            if (!parser_->is_done()) return readSomeBody();
        }
        onBody(ec);
    }

    void onBody(beast::error_code ec) {
        timer_.cancel();
        if (timedOut_)
            return sendProblemAndClose(408, "request-timeout", "Request timeout",
                                       "the body did not arrive within " + std::to_string(server_.config().readTimeoutMs) + " ms");
        if (ec == http::error::body_limit)
            return sendProblemAndClose(413, "payload-too-large", "The body is too large",
                                       "the body exceeds the limit of " + std::to_string(server_.config().maxBodyBytes) + " bytes");
        if (ec == http::error::buffer_overflow || ec == http::error::header_limit)
            return sendProblemAndClose(431, "header-fields-too-large", "Request header fields too large",
                                       "the chunked body's trailer exceeds " + std::to_string(headerLimit) + " bytes");
        if (ec == asio::error::operation_aborted || ec == asio::error::connection_reset || ec == asio::error::eof || ec == http::error::end_of_stream)
            return close();
        if (ec) return sendProblemAndClose(400, "bad-request", "Malformed HTTP request", "the request could not be parsed: " + ec.message());
        request_ = parser_->release();
        handle();
    }

    void handle() {
        bool head = request_.method() == http::verb::head;
        if (head) request_.method(http::verb::get);
        Services& services = server_.services();
        auto routed = route(request_, services, counting_);
        if (auto* res = std::get_if<Response>(&routed)) return send(std::move(*res), head);
        auto render = std::make_shared<RenderRequest>(std::move(std::get<RenderRequest>(routed)));
        std::string body = std::move(render->body);
        // The cache keeps the answer under the body's bytes (≤ the pre-parse size, so small).
        if (!render->canonicalScene.empty()) render->body = body;
        auto submitted = Clock::now();
        auto outcome = server_.pool().submit(std::move(body), render->kind, [self = shared_from_this(), render, submitted](JobOutcome outcome) {
            self->guard("answer", [&] {
                auto& server = self->server_;
                Metrics& metrics = server.services().metrics;
                (render->kind == JobKind::Compare ? metrics.compareJobSeconds : metrics.renderJobSeconds)
                    .observe(std::chrono::duration<double>(Clock::now() - submitted).count());
                if (outcome.result.ok()) {
                    ++metrics.renders;
                    const JobResult& j = outcome.result;
                    metrics.renderSecondsTotal += (j.parseMs + j.stages.uploadMs + j.stages.drawMs + j.stages.readbackMs + j.encodeMs) / 1000.0;
                }
                self->workerPid_ = outcome.workerPid;
                if (outcome.result.renderCache.present && outcome.workerPid) metrics.workerRenderCaches[outcome.workerPid] = outcome.result.renderCache;
                cacheRender(*render, render->body, outcome, server.services());
                self->send(renderResponse(*render, outcome, server.services()), false);
            });
        });
        if (outcome == WorkerPool::Submitted::Queued) return;
        bool none = outcome == WorkerPool::Submitted::NoWorkers;
        std::string detail = none ? "no render worker could be started; the service keeps trying, retry shortly"
                                  : "all workers are busy and " + std::to_string(server_.config().queueLimit) + " renders are waiting; retry shortly";
        Response res =
            problemResponse(503, none ? "unavailable" : "queue-full", none ? "No render worker is available" : "The render queue is full", {{"", detail}});
        res.set(http::field::retry_after, "1");
        send(std::move(res), false);
    }

    void sendProblemAndClose(int status, const std::string& slug, const std::string& title, const std::string& detail) {
        Response res = problemResponse(status, slug, title, {{"", detail}});
        closeAfterWrite_ = true;
        send(std::move(res), false);
    }

    void send(Response res, bool head) {
        bool keepAlive = !closeAfterWrite_ && request_.keep_alive() && !server_.services().draining;
        res.version(11);
        res.set(http::field::server, "trompe");
        if (requestId_.empty()) requestId_ = newRequestId();
        res.set("X-Request-Id", requestId_);
        addCorsHeaders(origin_, server_.config(), res);
        res.keep_alive(keepAlive);
        res.prepare_payload();
        if (head) {
            auto length = res.body().size();
            res.body().clear();
            res.content_length(length);
        }
        int status = res.result_int();
        server_.count(status);
        double ms = std::chrono::duration<double, std::milli>(Clock::now() - started_).count();
        // The worker's pid, for renders: which jobs a worker ran before it crashed; the client's
        // W3C trace id, so that its traces find this line.
        RequestLog entry{requestId_, printable(method_, 32), printable(target_), traceId_, std::string(res["Server-Timing"]), status, workerPid_, ms};
        workerPid_ = 0;
        logRequest(entry);
        auto response = std::make_shared<Response>(std::move(res));
        writing_ = true;
        server_.writeStarted();
        stream_.expires_after(std::chrono::milliseconds(server_.config().readTimeoutMs));
        http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code ec, size_t) {
            self->writing_ = false;
            self->server_.writeEnded();
            self->guard("write", [&] {
                if (ec) return self->close();
                if (!response->keep_alive()) return self->linger();
                self->request_ = {};
                self->readHeader();
            });
        });
    }

    // A graceful close: no more writes, then what the client still sends is dropped until it closes
    // too (or lingerTime passes), so that its answer is not lost to a reset.
    void linger() {
        beast::error_code ignored;
        stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        if (!lingerUntil_) lingerUntil_ = Clock::now() + lingerTime;
        stream_.expires_at(*lingerUntil_);
        stream_.async_read_some(asio::buffer(discard_), [self = shared_from_this()](beast::error_code ec, size_t) {
            if (ec) return self->close();
            self->linger();
        });
    }

    void close() {
        beast::error_code ignored;
        timer_.cancel();
        stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
        stream_.socket().close(ignored);
    }

    beast::tcp_stream stream_;
    asio::steady_timer timer_;
    bool timedOut_ = false;
    int workerPid_ = 0; // the render's worker, for the log line
    uint64_t armed_ = 0;
    beast::flat_buffer buffer_{headerLimit};
    std::optional<http::request_parser<http::string_body>> parser_;
    Request request_;
    HttpServer& server_;
    std::string requestId_;
    std::string traceId_; // from a well-formed traceparent header, else empty
    std::string origin_;  // the request's Origin, for CORS
    std::string method_, target_;
    Clock::time_point started_ = Clock::now();
    std::optional<Clock::time_point> lingerUntil_;
    std::array<char, 16384> discard_;
    bool closeAfterWrite_ = false;
    bool counting_ = false; // this body's JSON values are counted as it arrives
    JsonValueCounter counter_;
    size_t counted_ = 0; // bytes of the body counted so far
    bool writing_ = false;
    bool faulted_ = false;
};

// What a connection past the cap is told, in one non-blocking write: it costs no session.
const std::string refusedAnswer = [] {
    std::string body = R"({"type":"urn:trompe:problem:too-many-connections","title":"Too many connections","status":503,)"
                       R"("detail":"the server has as many open connections as it takes; retry shortly","pointer":"",)"
                       R"("errors":[{"pointer":"","detail":"the server has as many open connections as it takes; retry shortly"}]})"
                       "\n";
    return "HTTP/1.1 503 Service Unavailable\r\nServer: trompe\r\nContent-Type: application/problem+json\r\nRetry-After: 1\r\n"
           "Connection: close\r\nContent-Length: " +
           std::to_string(body.size()) + "\r\n\r\n" + body;
}();

} // namespace

size_t HttpServer::connectionCap(size_t configured, int workers) {
    if (configured > 0) return configured;
    rlimit limit{};
    if (getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return 4096;
    // Each worker holds a socket and needs a pair and a pipe to be respawned; the rest (stdio,
    // the listener, the signal pipe, Mesa's files in the server) is in the fixed part.
    size_t reserve = 32 + 4 * size_t(std::max(1, workers));
    size_t available = limit.rlim_cur > reserve ? size_t(limit.rlim_cur) - reserve : 1;
    return std::max<size_t>(1, std::min<size_t>(available, 4096));
}

HttpServer::HttpServer(asio::io_context& io, const ServerConfig& config, WorkerPoolConfig poolConfig)
    : io_(io), config_(config), cache_(config.responseCacheBytes),
      pool_(io, std::move(poolConfig)), services_{config_, &pool_, metrics_, TROMPE_BUILD_ID, false, config.responseCacheBytes > 0 ? &cache_ : nullptr},
      acceptor_(io), signals_(io, SIGINT, SIGTERM, SIGHUP), drainTimer_(io), graceTimer_(io), acceptTimer_(io) {
    config_.maxConnections = connectionCap(config_.maxConnections, pool_.config().workers);
    beast::error_code ec;
    tcp::endpoint endpoint(asio::ip::make_address(config_.host, ec), config_.port);
    if (ec) throw std::runtime_error("bad --host " + config_.host + ": " + ec.message());
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("cannot listen on " + config_.host + ":" + std::to_string(config_.port) + ": " + ec.message());
}

void HttpServer::internalError(const char* where, const char* what) {
    ++metrics_.internalErrors;
    logf("error", "trompe: internal error (%s): %s; carrying on", where, printable(what).c_str());
}

void HttpServer::refuse(tcp::socket socket) {
    ++metrics_.connectionsRefused;
    ++metrics_.responsesByStatus[503];
    beast::error_code ignored;
    socket.non_blocking(true, ignored);
    socket.send(asio::buffer(refusedAnswer), 0, ignored);
    socket.shutdown(tcp::socket::shutdown_both, ignored);
    socket.close(ignored);
}

void HttpServer::accept() {
    acceptor_.async_accept(asio::make_strand(io_), [this](beast::error_code ec, tcp::socket socket) {
        if (ec == asio::error::operation_aborted || !acceptor_.is_open() || !accepting_) return;
        if (ec == asio::error::no_descriptors || ec == boost::system::errc::too_many_files_open_in_system || ec == asio::error::no_memory ||
            ec == asio::error::no_buffer_space) {
            // Out of file descriptors: pause the listener (the kernel's backlog holds the
            // connections) instead of spinning on a failing accept.
            if (metrics_.acceptBackoffs++ % 100 == 0) logf("warn", "trompe: accept failed (%s); pausing the listener", ec.message().c_str());
            acceptTimer_.expires_after(acceptBackoff_);
            acceptBackoff_ = std::min(acceptBackoff_ * 2, std::chrono::milliseconds(1000));
            acceptTimer_.async_wait([this](beast::error_code ec) {
                if (!ec) accept();
            });
            return;
        }
        acceptBackoff_ = std::chrono::milliseconds(10);
        if (!ec) {
            try {
                if (metrics_.connectionsOpen >= config_.maxConnections)
                    refuse(std::move(socket));
                else
                    std::make_shared<HttpSession>(std::move(socket), *this)->run();
            } catch (const std::exception& e) {
                internalError("accept", e.what());
            }
        }
        accept();
    });
}

void HttpServer::stopAccepting() {
    accepting_ = false;
    beast::error_code ignored;
    acceptTimer_.cancel();
    acceptor_.close(ignored);
}

void HttpServer::drain() {
    // Finish what is in flight and the answers being written, then stop the workers and the loop.
    if (pool_.inFlight() == 0 && writesInFlight_ == 0) {
        pool_.shutdown();
        io_.stop();
        return;
    }
    drainTimer_.expires_after(std::chrono::milliseconds(20));
    drainTimer_.async_wait([this](beast::error_code) { drain(); });
}

void HttpServer::onSignal(int signal) {
    if (!services_.draining) {
        services_.draining = true;
        // SIGTERM and SIGHUP (an orchestrator, a supervisor): /readyz says "draining" while the
        // listener stays open for the grace period, so that probes see 503, not refused
        // connections. SIGINT (a person at a terminal): no grace.
        int grace = signal == SIGINT ? 0 : config_.drainGraceMs;
        logf("info", "trompe: signal %d, draining: %zu job(s) in flight, listening for %d ms more", signal, pool_.inFlight(), grace);
        graceTimer_.expires_after(std::chrono::milliseconds(grace));
        graceTimer_.async_wait([this](beast::error_code) {
            stopAccepting();
            drain();
        });
    } else {
        logf("info", "trompe: signal %d again: closing the listener now", signal);
        graceTimer_.cancel(); // its handler stops accepting and drains
    }
    signals_.async_wait([this](beast::error_code ec, int signal) {
        if (!ec) onSignal(signal);
    });
}

void HttpServer::run() {
    signals_.async_wait([this](beast::error_code ec, int signal) {
        if (!ec) onSignal(signal);
    });
    accept();
    logf("info",
         "trompe: listening on http://%s:%u (%d workers, LP_NUM_THREADS=%d, at most %zu connections, %zu MiB per render, "
         "drain grace %d ms)",
         config_.host.c_str(), unsigned(acceptor_.local_endpoint().port()), pool_.config().workers, pool_.config().lpNumThreads, config_.maxConnections,
         config_.maxSceneMemory >> 20, config_.drainGraceMs);
    // The last resort: an exception that escapes a handler (from inside Beast or Asio, where no
    // session's guard reaches) is logged and counted, and the loop goes on.
    for (;;) {
        try {
            io_.run();
            return;
        } catch (const std::exception& e) {
            internalError("event loop", e.what());
        } catch (...) {
            internalError("event loop", "unknown exception");
        }
    }
}

} // namespace trompe
