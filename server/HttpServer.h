// The HTTP/1.1 service, shaped like Boost.Beast's advanced server: a listener, a session per
// connection, a timeout on every read, a body limit, and a drain on SIGINT/SIGTERM.
#pragma once

#include "Router.h"
#include "WorkerPool.h"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include <memory>

namespace trompe {

class HttpServer {
public:
    // Binds and starts workers; throws std::runtime_error when the address cannot be bound.
    HttpServer(boost::asio::io_context& io, const ServerConfig& config, WorkerPoolConfig poolConfig);

    void run(); // until SIGINT/SIGTERM and the drain are done

    // For sessions.
    Services& services() { return services_; }
    WorkerPool& pool() { return pool_; }
    const ServerConfig& config() const { return config_; }
    void sessionOpened() { ++openSessions_; }
    void sessionClosed() { --openSessions_; }
    void count(int status) { ++metrics_.responsesByStatus[status]; }

private:
    void accept();
    void drain();

    boost::asio::io_context& io_;
    ServerConfig config_;
    Metrics metrics_;
    WorkerPool pool_;
    Services services_;
    boost::asio::ip::tcp::acceptor acceptor_;
    boost::asio::signal_set signals_;
    boost::asio::steady_timer drainTimer_;
    size_t openSessions_ = 0;
};

} // namespace trompe
