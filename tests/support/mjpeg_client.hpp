// SPDX-License-Identifier: MIT
// A minimal HTTP client for the tests of player_node --serve: one GET over a loopback socket,
// and an MJPEG (multipart/x-mixed-replace) reader that returns the parts one by one.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace fap::testing {

/// One stream part: its headers (names lower-cased) and its body.
struct MjpegPart {
    std::map<std::string, std::string> headers;
    std::string body;
};

class HttpStream {
public:
    /// Connects to 127.0.0.1:port and sends GET path with Host: host:port. `receive_buffer` > 0
    /// sets SO_RCVBUF first (a small one makes a viewer that stops reading fill up fast).
    HttpStream(int port, const std::string& path, int receive_buffer = 0,
               const std::string& host = "127.0.0.1") {
        fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (receive_buffer > 0) {
            ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
        }
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(static_cast<std::uint16_t>(port));
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
            ::close(fd_);
            fd_ = -1;
            return;
        }
        const std::string req = "GET " + path + " HTTP/1.1\r\nHost: " + host + ":" +
                                std::to_string(port) + "\r\nConnection: close\r\n\r\n";
        (void)::send(fd_, req.data(), req.size(), MSG_NOSIGNAL);
    }
    ~HttpStream() {
        if (fd_ >= 0) {
            ::close(fd_);
        }
    }
    HttpStream(const HttpStream&) = delete;
    HttpStream& operator=(const HttpStream&) = delete;

    [[nodiscard]] bool connected() const { return fd_ >= 0; }

    /// The status code and the response headers (lower-cased names); status 0 on failure.
    std::pair<int, std::map<std::string, std::string>> response(std::chrono::milliseconds timeout) {
        std::map<std::string, std::string> headers;
        const auto block = read_until("\r\n\r\n", timeout);
        if (!block) {
            return {0, headers};
        }
        const int status = block->size() > 12 ? std::atoi(block->c_str() + 9) : 0;
        parse_headers(block->substr(block->find("\r\n") + 2), headers);
        return {status, headers};
    }

    /// The rest of the body until the server closes (a plain, non-streamed response).
    std::string rest(std::chrono::milliseconds timeout) {
        const auto until = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < until && fill(until)) {
        }
        return std::exchange(buf_, {});
    }

    /// The next part of a multipart stream, or nullopt (closed, malformed, timeout).
    std::optional<MjpegPart> next_part(std::chrono::milliseconds timeout) {
        const auto until = std::chrono::steady_clock::now() + timeout;
        auto head = read_until("\r\n\r\n", std::chrono::duration_cast<std::chrono::milliseconds>(
                                                   until - std::chrono::steady_clock::now()));
        if (!head) {
            return std::nullopt;
        }
        const auto start = head->find("--");
        if (start == std::string::npos) {
            return std::nullopt;
        }
        MjpegPart part;
        const auto eol = head->find("\r\n", start);
        parse_headers(head->substr(eol + 2), part.headers);
        const auto len = part.headers.find("content-length");
        if (len == part.headers.end()) {
            return std::nullopt;
        }
        const std::size_t n = std::strtoull(len->second.c_str(), nullptr, 10);
        while (buf_.size() < n + 2) {
            if (!fill(until)) {
                return std::nullopt;
            }
        }
        part.body = buf_.substr(0, n);
        buf_.erase(0, n + 2);  // the body and its CRLF
        return part;
    }

private:
    static void parse_headers(const std::string& block, std::map<std::string, std::string>& out) {
        std::size_t at = 0;
        while (at < block.size()) {
            auto eol = block.find("\r\n", at);
            if (eol == std::string::npos) {
                eol = block.size();
            }
            const std::string line = block.substr(at, eol - at);
            if (const auto colon = line.find(':'); colon != std::string::npos) {
                std::string name = line.substr(0, colon);
                for (auto& c : name) {
                    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
                }
                std::string value = line.substr(colon + 1);
                value.erase(0, value.find_first_not_of(' '));
                out[name] = value;
            }
            at = eol + 2;
        }
    }
    bool fill(std::chrono::steady_clock::time_point until) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                until - std::chrono::steady_clock::now());
        if (fd_ < 0 || left.count() <= 0) {
            return false;
        }
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) {
            return false;
        }
        char chunk[65536];
        const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
        if (n <= 0) {
            return false;
        }
        buf_.append(chunk, static_cast<std::size_t>(n));
        return true;
    }
    std::optional<std::string> read_until(const std::string& mark,
                                          std::chrono::milliseconds timeout) {
        const auto until = std::chrono::steady_clock::now() + timeout;
        for (;;) {
            if (const auto at = buf_.find(mark); at != std::string::npos) {
                std::string head = buf_.substr(0, at + mark.size());
                buf_.erase(0, at + mark.size());
                return head;
            }
            if (!fill(until)) {
                return std::nullopt;
            }
        }
    }

    int fd_ = -1;
    std::string buf_;
};

}  // namespace fap::testing
