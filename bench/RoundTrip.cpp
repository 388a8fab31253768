// round-trip [--runs N] [--request B] [--response B] [--work-us U]: the floor under the HTTP and
// worker hand-off (bench/handoff.sh). Two processes exchange a request of B bytes and a response of
// B bytes (S1's body and PNG by default: 1 KiB and 37 KiB), N times, over TCP on loopback (a client
// and the server) and over a Unix socket pair (the server and a worker); the answering side spins
// for U µs first (a render: default 4000, S1's; a waiter that blocks that long sleeps deeper than
// one that waits for an echo). Medians in µs, U taken off. A request through Trompe makes one round
// trip of each, so their sum is what no server on this machine can undercut.
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

bool readAll(int fd, char* data, size_t n) {
    while (n > 0) {
        ssize_t got = read(fd, data, n);
        if (got <= 0) return false;
        data += got, n -= size_t(got);
    }
    return true;
}

bool writeAll(int fd, const char* data, size_t n) {
    while (n > 0) {
        ssize_t put = write(fd, data, n);
        if (put <= 0) return false;
        data += put, n -= size_t(put);
    }
    return true;
}

int workUs = 4000;

// The answering side: reads `request` bytes, spins workUs, answers `response` bytes, until the peer closes.
[[noreturn]] void serve(int fd, size_t request, size_t response) {
    std::vector<char> in(request), out(response, 'x');
    while (readAll(fd, in.data(), request)) {
        auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(workUs);
        while (std::chrono::steady_clock::now() < until) {
        }
        if (!writeAll(fd, out.data(), response)) break;
    }
    _exit(0);
}

double medianRoundTrip(int fd, int runs, size_t request, size_t response) {
    std::vector<char> out(request, 'y'), in(response);
    std::vector<double> us;
    for (int i = 0; i < runs + 20; ++i) {
        auto start = std::chrono::steady_clock::now();
        if (!writeAll(fd, out.data(), request) || !readAll(fd, in.data(), response)) return -1;
        if (i >= 20) us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() - workUs);
    }
    std::nth_element(us.begin(), us.begin() + us.size() / 2, us.end());
    return us[us.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    int runs = 300;
    size_t request = 1024, response = 37 * 1024;
    for (int i = 1; i + 1 < argc; ++i) {
        if (!std::strcmp(argv[i], "--runs")) runs = std::max(10, std::atoi(argv[i + 1]));
        if (!std::strcmp(argv[i], "--request")) request = size_t(std::max(1, std::atoi(argv[i + 1])));
        if (!std::strcmp(argv[i], "--response")) response = size_t(std::max(1, std::atoi(argv[i + 1])));
        if (!std::strcmp(argv[i], "--work-us")) workUs = std::max(0, std::atoi(argv[i + 1]));
    }
    int pair[2];
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, pair) != 0) return std::perror("socketpair"), 1;
    if (fork() == 0) close(pair[0]), serve(pair[1], request, response);
    close(pair[1]);
    double unixUs = medianRoundTrip(pair[0], runs, request, response);
    close(pair[0]);

    int listener = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t length = sizeof address;
    if (bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || listen(listener, 1) != 0 ||
        getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length) != 0)
        return std::perror("listen"), 1;
    if (fork() == 0) {
        int fd = accept(listener, nullptr, nullptr);
        int one = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        serve(fd, request, response);
    }
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) return std::perror("connect"), 1;
    double tcpUs = medianRoundTrip(fd, runs, request, response);
    close(fd);
    close(listener);
    while (wait(nullptr) > 0) {
    }
    std::printf("round trip of %zu B out and %zu B back after %d µs of work, median of %d: TCP loopback %.0f µs, Unix socket pair %.0f µs, sum %.0f µs\n",
                request, response, workUs, runs, tcpUs, unixUs, tcpUs + unixUs);
    return 0;
}
