// build/trompe serve as a child process and a small keep-alive HTTP client, for the integration
// tests (the *IntegrationTest tier).
#pragma once

#include "server/Router.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace trompe::test {

namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

inline std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline unsigned short freePort() {
    asio::io_context io;
    tcp::acceptor a(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    return a.local_endpoint().port();
}

inline std::string smallScene(int size, const std::string& extra = "") {
    return R"({"version": 1, "output": {"width": )" + std::to_string(size) + R"(, "height": )" + std::to_string(size) +
           R"(}, "materials": {"m": {"diffuse": [0.2, 0.5, 0.8], "specular": [1, 1, 1]}},
           "meshes": {"b": {"primitive": "sphere", "slices": 24, "stacks": 12}}, "objects": [{"mesh": "b", "material": "m"}])" +
           extra + "}";
}

// A keep-alive HTTP client on one connection.
class Client {
public:
    explicit Client(unsigned short port) : stream_(io_) { stream_.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port)); }

    Response request(http::verb verb, const std::string& target, const std::string& body = "", std::map<std::string, std::string> headers = {}) {
        Request req{verb, target, 11};
        req.set(http::field::host, "127.0.0.1");
        req.keep_alive(true);
        if (verb == http::verb::post && !headers.count("Content-Type")) req.set(http::field::content_type, "application/json");
        for (auto& [k, v] : headers) req.set(k, v);
        req.body() = body;
        req.prepare_payload();
        http::write(stream_, req);
        return read();
    }

    Response read() {
        Response res;
        http::response_parser<http::string_body> parser;
        parser.body_limit(256u << 20);
        http::read(stream_, buffer_, parser);
        return parser.release();
    }

    beast::tcp_stream& stream() { return stream_; }

private:
    asio::io_context io_;
    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
};

inline Response post(unsigned short port, const std::string& body, std::map<std::string, std::string> headers = {}) {
    Client c(port);
    return c.request(http::verb::post, "/v1/render", body, std::move(headers));
}

inline nlohmann::json problemOf(const Response& r) {
    EXPECT_EQ(r[http::field::content_type], "application/problem+json");
    return nlohmann::json::parse(r.body());
}

// build/trompe serve as a child process, stopped when it goes out of scope (SIGINT: no drain grace).
struct ServerOptions {
    std::vector<std::string> env; // NAME=VALUE, added to the test's environment
    int openFiles = 0;            // RLIMIT_NOFILE for the server (ulimit -n); 0: inherited
    bool waitReady = true;        // until /readyz is 200
    std::string stderrPath;       // the server's standard error (its log) to this file; empty: inherited
};

class Server {
public:
    explicit Server(std::vector<std::string> flags, ServerOptions options = {}) : port_(freePort()) {
        std::vector<std::string> args = {TROMPE_BINARY, "serve", "--port", std::to_string(port_)};
        args.insert(args.end(), flags.begin(), flags.end());
        if (options.openFiles > 0) {
            std::string command = "ulimit -n " + std::to_string(options.openFiles) + " && exec";
            for (auto& a : args) command += " '" + a + "'";
            args = {"/bin/sh", "-c", command};
        }
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        std::vector<std::string> env = {"TROMPE_TEST_HOOKS=1"};
        env.insert(env.end(), options.env.begin(), options.env.end());
        for (char** e = environ; *e; ++e) env.emplace_back(*e);
        std::vector<char*> envp;
        for (auto& e : env) envp.push_back(e.data());
        envp.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        if (!options.stderrPath.empty()) posix_spawn_file_actions_addopen(&actions, 2, options.stderrPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int spawned = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), envp.data());
        posix_spawn_file_actions_destroy(&actions);
        if (spawned != 0) throw std::runtime_error("cannot start trompe serve");
        // Ready when /readyz says so: EGL initialisation takes a moment per worker.
        auto deadline = Clock::now() + std::chrono::seconds(30);
        while (Clock::now() < deadline) {
            try {
                Client c(port_);
                int status = c.request(http::verb::get, "/readyz").result_int();
                if (status == 200 || !options.waitReady) return;
            } catch (const std::exception&) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        throw std::runtime_error("trompe serve did not become ready");
    }
    ~Server() {
        if (pid_ > 0) {
            ::kill(pid_, SIGINT);
            int status = 0;
            waitpid(pid_, &status, 0);
        }
    }
    unsigned short port() const { return port_; }
    void forget() { pid_ = -1; } // the test waited for it itself
    pid_t pid() const { return pid_; }
    int stopAndWait(int signal = SIGTERM) {
        ::kill(pid_, signal);
        int status = 0;
        waitpid(pid_, &status, 0);
        pid_ = -1;
        return status;
    }

    // Waits until /metrics shows `n` jobs queued or running.
    void waitForInFlight(int n) {
        auto deadline = Clock::now() + std::chrono::seconds(10);
        while (Clock::now() < deadline) {
            Client c(port_);
            std::string body = c.request(http::verb::get, "/metrics").body();
            if (body.find("trompe_jobs_in_flight " + std::to_string(n) + "\n") != std::string::npos) return;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        FAIL() << "never saw " << n << " jobs in flight";
    }

private:
    unsigned short port_;
    pid_t pid_ = -1;
};

// The value of one sample in GET /metrics (the line "NAME VALUE"); -1 if absent.
inline double metric(unsigned short port, const std::string& name) {
    Client c(port);
    std::string body = c.request(http::verb::get, "/metrics").body();
    size_t at = body.find("\n" + name + " ");
    if (at == std::string::npos) return -1;
    return std::stod(body.substr(at + name.size() + 2));
}

// Raw bytes to the server on a fresh connection, then everything it answers until it closes (or
// `timeout` passes): for requests no HTTP library would send.
inline std::string exchange(unsigned short port, const std::string& bytes, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    asio::io_context io;
    tcp::socket socket(io);
    socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    boost::system::error_code ec;
    asio::write(socket, asio::buffer(bytes), ec);
    std::string answer;
    auto deadline = Clock::now() + timeout;
    socket.non_blocking(true);
    char buffer[65536];
    while (Clock::now() < deadline) {
        size_t n = socket.read_some(asio::buffer(buffer), ec);
        if (ec == asio::error::would_block) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            continue;
        }
        if (ec) break;
        answer.append(buffer, n);
    }
    return answer;
}

// The status code of a raw HTTP answer ("HTTP/1.1 404 ..."), 0 if there is none.
inline int statusOf(const std::string& answer) {
    if (answer.rfind("HTTP/1.", 0) != 0 || answer.size() < 12) return 0;
    return std::atoi(answer.c_str() + 9);
}

// Whether the server process is still running.
inline bool alive(pid_t pid) {
    int status = 0;
    return waitpid(pid, &status, WNOHANG) == 0;
}

} // namespace trompe::test
