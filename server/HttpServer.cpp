#include "HttpServer.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <chrono>
#include <cstdio>
#include <stdexcept>

#ifndef TROMPE_BUILD_ID
#define TROMPE_BUILD_ID "dev"
#endif

namespace trompe {

namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;

namespace {

using Clock = std::chrono::steady_clock;
constexpr uint32_t headerLimit = 64 * 1024; // request line and header fields, in bytes

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    HttpSession(tcp::socket socket, HttpServer& server) : stream_(std::move(socket)), server_(server) { server_.sessionOpened(); }
    ~HttpSession() { server_.sessionClosed(); }

    void run() {
        asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->readHeader(); });
    }

private:
    std::chrono::milliseconds readTimeout() const { return std::chrono::milliseconds(server_.config().readTimeoutMs); }

    void readHeader() {
        parser_.emplace();
        parser_->header_limit(headerLimit);
        parser_->body_limit(server_.config().maxBodyBytes);
        stream_.expires_after(readTimeout());
        http::async_read_header(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, size_t) { self->onHeader(ec); });
    }

    void onHeader(beast::error_code ec) {
        if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == asio::error::operation_aborted || ec == asio::error::connection_reset ||
            ec == asio::error::eof)
            return close();
        started_ = Clock::now();
        requestId_.clear(); // the request's own, once its header is read; else a fresh one in send()
        origin_.clear();
        // Beast compares Content-Length with body_limit while parsing the header, before any body.
        if (ec == http::error::body_limit)
            return sendProblemAndClose(413, "payload-too-large", "The body is too large",
                                       "Content-Length exceeds the limit of " + std::to_string(server_.config().maxBodyBytes) + " bytes");
        if (ec == http::error::header_limit)
            return sendProblemAndClose(431, "header-fields-too-large", "Request header fields too large",
                                       "the request's header exceeds " + std::to_string(headerLimit) + " bytes");
        if (ec) return sendProblemAndClose(400, "bad-request", "Malformed HTTP request", "the request could not be parsed: " + ec.message());
        const auto& header = parser_->get();
        requestId_ = requestIdFor(header);
        origin_ = std::string(header[http::field::origin]);
        method_ = std::string(header.method_string());
        target_ = std::string(header.target());
        // The limit is checked from Content-Length before any of the body is read.
        auto length = parser_->content_length();
        if (length && *length > server_.config().maxBodyBytes)
            return sendProblemAndClose(413, "payload-too-large", "The body is too large",
                                       "Content-Length is " + std::to_string(*length) + " bytes, the limit is " +
                                           std::to_string(server_.config().maxBodyBytes));
        auto expect = header.find(http::field::expect);
        if (expect != header.end() && beast::iequals(expect->value(), "100-continue")) {
            auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, 11);
            stream_.expires_after(readTimeout());
            http::async_write(stream_, *cont, [self = shared_from_this(), cont](beast::error_code ec, size_t) {
                if (ec) return self->close();
                self->readBody();
            });
            return;
        }
        readBody();
    }

    void readBody() {
        stream_.expires_after(readTimeout());
        http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, size_t) { self->onBody(ec); });
    }

    void onBody(beast::error_code ec) {
        if (ec == http::error::body_limit)
            return sendProblemAndClose(413, "payload-too-large", "The body is too large",
                                       "the body exceeds the limit of " + std::to_string(server_.config().maxBodyBytes) + " bytes");
        if (ec == beast::error::timeout) return sendProblemAndClose(408, "request-timeout", "Request timeout", "the body did not arrive in time");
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
        auto routed = route(request_, services);
        if (auto* res = std::get_if<Response>(&routed)) return send(std::move(*res), head);
        auto render = std::make_shared<RenderRequest>(std::move(std::get<RenderRequest>(routed)));
        std::string body = std::move(render->body);
        auto submitted = Clock::now();
        bool queued = server_.pool().submit(std::move(body), render->kind, [self = shared_from_this(), render, submitted](JobOutcome outcome) {
            auto& server = self->server_;
            Metrics& metrics = server.services().metrics;
            (render->kind == JobKind::Compare ? metrics.compareJobSeconds : metrics.renderJobSeconds)
                .observe(std::chrono::duration<double>(Clock::now() - submitted).count());
            if (outcome.result.status == 200) {
                ++server.services().metrics.renders;
                const JobResult& j = outcome.result;
                server.services().metrics.renderSecondsTotal += (j.parseMs + j.stages.uploadMs + j.stages.drawMs + j.stages.readbackMs + j.encodeMs) / 1000.0;
            }
            self->send(renderResponse(*render, outcome, server.services()), false);
        });
        if (!queued) {
            Response res =
                problemResponse(503, "queue-full", "The render queue is full",
                                {{"", "all workers are busy and " + std::to_string(server_.config().queueLimit) + " renders are waiting; retry shortly"}});
            res.set(http::field::retry_after, "1");
            send(std::move(res), false);
        }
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
        std::fprintf(stderr, "%s %s %s %d %.1fms\n", requestId_.c_str(), method_.c_str(), target_.c_str(), status, ms);
        auto response = std::make_shared<Response>(std::move(res));
        stream_.expires_after(readTimeout());
        http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code ec, size_t) {
            if (ec || !response->keep_alive()) return self->close();
            self->request_ = {};
            self->readHeader();
        });
    }

    void close() {
        beast::error_code ignored;
        stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        stream_.socket().close(ignored);
    }

    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    std::optional<http::request_parser<http::string_body>> parser_;
    Request request_;
    HttpServer& server_;
    std::string requestId_;
    std::string origin_; // the request's Origin, for CORS
    std::string method_, target_;
    Clock::time_point started_ = Clock::now();
    bool closeAfterWrite_ = false;
};

} // namespace

HttpServer::HttpServer(asio::io_context& io, const ServerConfig& config, WorkerPoolConfig poolConfig)
    : io_(io), config_(config), pool_(io, std::move(poolConfig)), services_{config_, &pool_, metrics_, TROMPE_BUILD_ID, false}, acceptor_(io),
      signals_(io, SIGINT, SIGTERM), drainTimer_(io) {
    beast::error_code ec;
    tcp::endpoint endpoint(asio::ip::make_address(config_.host, ec), config_.port);
    if (ec) throw std::runtime_error("bad --host " + config_.host + ": " + ec.message());
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("cannot listen on " + config_.host + ":" + std::to_string(config_.port) + ": " + ec.message());
}

void HttpServer::accept() {
    acceptor_.async_accept(asio::make_strand(io_), [this](beast::error_code ec, tcp::socket socket) {
        if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
        if (!ec) std::make_shared<HttpSession>(std::move(socket), *this)->run();
        accept();
    });
}

void HttpServer::drain() {
    // Finish what is in flight, then stop the workers and the loop.
    if (pool_.inFlight() == 0) {
        pool_.shutdown();
        io_.stop();
        return;
    }
    drainTimer_.expires_after(std::chrono::milliseconds(20));
    drainTimer_.async_wait([this](beast::error_code) { drain(); });
}

void HttpServer::run() {
    signals_.async_wait([this](beast::error_code, int signal) {
        std::fprintf(stderr, "trompe: signal %d, draining %zu job(s)\n", signal, pool_.inFlight());
        services_.draining = true;
        beast::error_code ignored;
        acceptor_.close(ignored);
        drain();
    });
    accept();
    std::fprintf(stderr, "trompe: listening on http://%s:%u (%d workers, LP_NUM_THREADS=%d)\n", config_.host.c_str(),
                 unsigned(acceptor_.local_endpoint().port()), pool_.config().workers, pool_.config().lpNumThreads);
    io_.run();
}

} // namespace trompe
