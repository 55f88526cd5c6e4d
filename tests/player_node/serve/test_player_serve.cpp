// SPDX-License-Identifier: MIT
// player_serve: LiveServer in this process, read by a socket client: the parts and their headers,
// one encoding per picture, the viewer bound, a viewer that stops reading, a port in use.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fap/error.hpp"
#include "fap/latency.hpp"
#include "mjpeg_client.hpp"
#include "player/live_server.hpp"

namespace {
using namespace std::chrono_literals;
using fap::testing::HttpStream;
using player::LiveServer;
using player::LiveServerOptions;

LiveServerOptions small(int max_viewers = 4) {
    LiveServerOptions o;
    o.address.port = 0;  // any free port
    o.max_viewers = max_viewers;
    o.width = 64;
    o.height = 48;
    return o;
}

cv::Mat picture(int k) {
    cv::Mat m(48, 64, CV_8UC3, cv::Scalar(40, 40, 40));
    m(cv::Rect(k % 48, 10, 16, 20)).setTo(cv::Scalar(30, 120, 230));
    return m;
}

// A stream reader on its own thread, counting its parts.
struct Viewer {
    explicit Viewer(int port) : http(port, "/stream.mjpg") {
        reader = std::thread([this] {
            if (http.response(3s).first != 200) {
                return;
            }
            while (!stop) {
                const auto p = http.next_part(1s);
                if (!p) {
                    break;
                }
                ++parts;
            }
        });
    }
    ~Viewer() {
        stop = true;
        reader.join();
    }
    HttpStream http;
    std::atomic<bool> stop{false};
    std::atomic<int> parts{0};
    std::thread reader;
};

TEST(ServeAddress, takes_port_colon_port_and_host_port_and_refuses_the_rest) {
    EXPECT_EQ(player::parse_serve_address("8090").host, "127.0.0.1");
    EXPECT_EQ(player::parse_serve_address("8090").port, 8090);
    EXPECT_EQ(player::parse_serve_address(":0").port, 0);
    EXPECT_EQ(player::parse_serve_address("localhost:81").host, "127.0.0.1");
    const auto any = player::parse_serve_address("0.0.0.0:8090");
    EXPECT_EQ(any.host, "0.0.0.0");
    EXPECT_EQ(any.port, 8090);
    for (const char* bad : {"", "abc", ":", "127.0.0.1:", "1.2.3:80", "example.org:80",
                            "127.0.0.1:65536", "127.0.0.1:-1", "[::1]:80", "80x"}) {
        EXPECT_THROW((void)player::parse_serve_address(bad), fap::UsageError) << bad;
    }
}

TEST(LiveServer, each_part_is_a_jpeg_of_the_picture_with_its_length_and_source_time) {
    LiveServer server(small());
    ASSERT_GT(server.port(), 0);
    EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");
    HttpStream http(server.port(), "/stream.mjpg");
    const auto [status, headers] = http.response(3s);
    ASSERT_EQ(status, 200);
    EXPECT_EQ(headers.at("content-type"), "multipart/x-mixed-replace; boundary=fapcastframe");
    // The viewer is counted once the handler ran: publish after that, or wait for the encoder.
    const std::int64_t source = fap::source_time_now_ns();
    server.publish(picture(0), source);
    const auto first = http.next_part(3s);
    ASSERT_TRUE(first);
    EXPECT_EQ(first->headers.at("content-type"), "image/jpeg");
    EXPECT_EQ(first->headers.at("content-length"), std::to_string(first->body.size()));
    EXPECT_EQ(first->headers.at("x-source-time"), std::to_string(source));
    const cv::Mat decoded = cv::imdecode(
            std::vector<unsigned char>(first->body.begin(), first->body.end()), cv::IMREAD_COLOR);
    ASSERT_EQ(decoded.cols, 64);
    ASSERT_EQ(decoded.rows, 48);
    // A repeated tick is the same JPEG again, under the next part number.
    server.repeat();
    const auto again = http.next_part(3s);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->body, first->body);
    EXPECT_EQ(std::stoull(again->headers.at("x-part")),
              std::stoull(first->headers.at("x-part")) + 1);
    // A picture without a source time (a media time, or no face yet) carries none.
    server.publish(picture(5), std::nullopt);
    const auto untimed = http.next_part(3s);
    ASSERT_TRUE(untimed);
    EXPECT_EQ(untimed->headers.count("x-source-time"), 0U);
    const auto f = server.figures();
    EXPECT_EQ(f.served_latency_ms.count, 1U);  // the timed picture, once (not its repeat)
    EXPECT_GE(f.served_latency_ms.median, 0.0);
    EXPECT_LT(f.served_latency_ms.median, 1000.0);
}

TEST(LiveServer, encodes_each_picture_once_for_every_viewer_and_not_at_all_for_none) {
    LiveServer server(small());
    for (int k = 0; k < 5; ++k) {
        server.publish(picture(k), std::nullopt);
        std::this_thread::sleep_for(5ms);
    }
    std::this_thread::sleep_for(50ms);
    EXPECT_EQ(server.figures().pictures_encoded, 0U) << "nobody watches: nothing to encode";
    {
        Viewer a(server.port()), b(server.port()), c(server.port());
        while (server.figures().viewers_total < 3) {
            std::this_thread::sleep_for(5ms);
        }
        for (int k = 0; k < 20; ++k) {
            server.publish(picture(k), fap::source_time_now_ns());
            std::this_thread::sleep_for(20ms);
        }
        std::this_thread::sleep_for(100ms);
        const auto f = server.figures();
        // The one picture held back while nobody watched, then the 20: each encoded once.
        EXPECT_LE(f.pictures_encoded, 21U);
        EXPECT_GE(f.pictures_encoded, 20U);
        // Three viewers, one encoding: served about three times what was encoded (a viewer
        // late by a tick on a busy machine takes the newer part instead).
        EXPECT_GE(f.parts_served, 2 * f.pictures_encoded);
        EXPECT_GE(a.parts + b.parts + c.parts, 40);
    }
}

TEST(LiveServer, refuses_a_viewer_past_the_bound_with_a_503_and_takes_one_when_a_slot_frees) {
    LiveServer server(small(2));
    server.publish(picture(0), std::nullopt);
    auto a = std::make_unique<Viewer>(server.port());
    Viewer b(server.port());
    while (server.figures().viewers_total < 2) {
        std::this_thread::sleep_for(5ms);
    }
    {
        HttpStream third(server.port(), "/stream.mjpg");
        const auto [status, headers] = third.response(3s);
        EXPECT_EQ(status, 503);
        EXPECT_NE(third.rest(1s).find("all 2 viewer slots are taken"), std::string::npos);
    }
    EXPECT_EQ(server.figures().viewers_refused, 1U);
    a.reset();  // a leaves: its slot is free once the server notices (its next write fails)
    for (int k = 0; k < 100; ++k) {
        server.publish(picture(k), std::nullopt);
        std::this_thread::sleep_for(10ms);
        HttpStream probe(server.port(), "/stats.json");
        if (probe.response(1s).first == 200 &&
            nlohmann::json::parse(probe.rest(1s)).at("viewers").at("now") == 1) {
            break;
        }
    }
    HttpStream later(server.port(), "/stream.mjpg");
    EXPECT_EQ(later.response(3s).first, 200);
}

TEST(LiveServer, a_viewer_that_stops_reading_slows_neither_the_player_nor_the_others) {
    auto o = small();
    o.width = 640;
    o.height = 480;
    o.jpeg_quality = 100;
    LiveServer server(o);
    // Noise: ~400 KB a JPEG, so the stopped viewer's socket is full after a few parts.
    cv::Mat noise(480, 640, CV_8UC3);
    HttpStream stalled(server.port(), "/stream.mjpg", 4096);
    ASSERT_EQ(stalled.response(3s).first, 200);  // and then it never reads again
    Viewer reader(server.port());
    while (server.figures().viewers_total < 2) {
        std::this_thread::sleep_for(5ms);
    }
    double slowest_publish_ms = 0;
    constexpr int kTicks = 50;
    for (int k = 0; k < kTicks; ++k) {
        cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(255));
        const auto t0 = std::chrono::steady_clock::now();
        server.publish(noise, fap::source_time_now_ns());
        slowest_publish_ms = std::max(
                slowest_publish_ms,
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count());
        std::this_thread::sleep_for(40ms);  // 25 frames/s
    }
    std::this_thread::sleep_for(200ms);
    // The player only copies the picture; the reader got (nearly) every part although the other
    // viewer has taken nothing for 2 s, and that one got only what its socket held.
    EXPECT_LT(slowest_publish_ms, 250.0);  // far below the 2 s a viewer could block for
    EXPECT_GE(reader.parts, kTicks * 95 / 100);
    EXPECT_LT(server.figures().parts_served, static_cast<std::uint64_t>(reader.parts) + 10);
    // After write_timeout_s with nothing taken, the stalled viewer is dropped: its slot is free.
    int now = -1;
    for (int k = 0; k < 80 && now != 1; ++k) {
        server.publish(noise, fap::source_time_now_ns());
        std::this_thread::sleep_for(50ms);
        HttpStream probe(server.port(), "/stats.json");
        if (probe.response(1s).first == 200) {
            now = nlohmann::json::parse(probe.rest(1s)).at("viewers").at("now").get<int>();
        }
    }
    EXPECT_EQ(now, 1) << "the stalled viewer still holds its slot";
}

TEST(LiveServer, a_port_in_use_is_an_input_error_naming_the_address) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    ASSERT_EQ(::listen(fd, 1), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    auto o = small();
    o.address.port = ntohs(a.sin_port);
    try {
        LiveServer server(o);
        ADD_FAILURE() << "bound a port in use";
    } catch (const fap::InputError& e) {
        EXPECT_EQ(std::string(e.what()), "--serve 127.0.0.1:" + std::to_string(o.address.port) +
                                                 ": cannot listen there (the port is in use)");
    }
    ::close(fd);
}

TEST(LiveServer, the_page_and_the_stats_describe_the_faces) {
    LiveServer server(small());
    player::PlayerStatus st;
    st.faces.push_back({"alice", 0, 0, 32, 48, 10, 1, false});
    st.faces.push_back({"bob", 32, 0, 32, 48, 7, 0, true});
    st.frames = 17;
    server.set_status(st);
    HttpStream page(server.port(), "/");
    const auto [status, headers] = page.response(3s);
    ASSERT_EQ(status, 200);
    EXPECT_EQ(headers.at("content-type"), "text/html; charset=utf-8");
    const std::string html = page.rest(1s);
    EXPECT_NE(html.find("<img id=\"grid\" src=\"/stream.mjpg\" width=\"64\" height=\"48\""),
              std::string::npos);
    EXPECT_NE(html.find("\"id\":\"bob\""), std::string::npos);
    HttpStream stats(server.port(), "/stats.json");
    ASSERT_EQ(stats.response(3s).first, 200);
    const auto j = nlohmann::json::parse(stats.rest(1s));
    EXPECT_EQ(j.at("frames"), 17);
    ASSERT_EQ(j.at("faces").size(), 2U);
    EXPECT_EQ(j.at("faces")[1].at("x"), 32);
    EXPECT_EQ(j.at("faces")[1].at("gone"), true);
    EXPECT_EQ(j.at("viewers").at("max"), 4);
    EXPECT_TRUE(j.at("latency_ms").at("source_to_served").at("median").is_null());
}

TEST(LiveServer, on_loopback_it_serves_only_loopback_names_not_a_rebound_one) {
    LiveServer server(small());
    for (const char* name : {"127.0.0.1", "localhost"}) {
        HttpStream ok(server.port(), "/stats.json", 0, name);
        EXPECT_EQ(ok.response(3s).first, 200) << name;
    }
    // A page at evil.example whose name now resolves to 127.0.0.1 (DNS rebinding).
    for (const char* path : {"/", "/stream.mjpg", "/stats.json"}) {
        HttpStream rebound(server.port(), path, 0, "evil.example");
        EXPECT_EQ(rebound.response(3s).first, 403) << path;
        EXPECT_NE(rebound.rest(1s).find("Host 'evil.example:"), std::string::npos) << path;
    }
    EXPECT_EQ(server.figures().viewers_total, 0U);
}

}  // namespace
