// The HTTP/1.1 service, shaped like Boost.Beast's advanced server: a listener, a session per
// connection, a deadline on every read, a body limit, a cap on connections, and a drain on
// SIGTERM/SIGHUP (SIGINT: without the grace period).
//
// Nothing a client sends may end this process: every handler runs under a last-resort catch that
// answers 500 and counts it, and so does the event loop itself (an exception from inside Beast's
// parser is caught around io_context::run, which is then run again).
#pragma once

#include "ResponseCache.h"
#include "Router.h"
#include "WorkerPool.h"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include <chrono>
#include <memory>

namespace trompe {

class HttpServer {
public:
    // Binds and starts workers; throws std::runtime_error when the address cannot be bound.
    HttpServer(boost::asio::io_context& io, const ServerConfig& config, WorkerPoolConfig poolConfig);

    void run(); // until a signal and the drain are done

    // For sessions.
    Services& services() { return services_; }
    WorkerPool& pool() { return pool_; }
    const ServerConfig& config() const { return config_; }
    void sessionOpened() { ++metrics_.connectionsOpen; }
    void sessionClosed() { --metrics_.connectionsOpen; }
    void writeStarted() { ++writesInFlight_; }
    void writeEnded() { --writesInFlight_; }
    void count(int status) { ++metrics_.responsesByStatus[status]; }
    void internalError(const char* where, const char* what);

    // The connection cap in force: --max-connections, or what the file descriptor limit allows
    // with a reserve for the workers' sockets and spawns.
    static size_t connectionCap(size_t configured, int workers);

private:
    void accept();
    void refuse(boost::asio::ip::tcp::socket socket);
    void onSignal(int signal);
    void stopAccepting();
    void drain();

    boost::asio::io_context& io_;
    ServerConfig config_;
    Metrics metrics_;
    ResponseCache cache_;
    WorkerPool pool_;
    Services services_;
    boost::asio::ip::tcp::acceptor acceptor_;
    boost::asio::signal_set signals_;
    boost::asio::steady_timer drainTimer_, graceTimer_, acceptTimer_;
    std::chrono::milliseconds acceptBackoff_{10};
    size_t writesInFlight_ = 0;
    bool accepting_ = true;
};

} // namespace trompe
