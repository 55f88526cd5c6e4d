// SPDX-License-Identifier: MIT
// The live player's pictures over HTTP: a page, an MJPEG stream and the player's statistics.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fap/latency.hpp"

namespace player {

/// Where --serve listens.
struct ServeAddress {
    std::string host = "127.0.0.1";  ///< loopback unless another address is asked for
    int port = 8090;                 ///< 0: any free port (LiveServer::port() tells which)
};

/// Parses --serve's value: PORT, :PORT or HOST:PORT, HOST a numeric IPv4 address or
/// "localhost", PORT 0..65535. Throws fap::UsageError naming the value and what was expected.
[[nodiscard]] ServeAddress parse_serve_address(const std::string& text);

struct LiveServerOptions {
    ServeAddress address;
    int max_viewers = 32;  ///< streams open at once; one more gets a 503
    int width = 640;       ///< the pictures' size (the page's layout)
    int height = 480;
    double fps = 25;          ///< the player's tick rate
    int jpeg_quality = 85;    ///< 1..100
    int write_timeout_s = 2;  ///< a viewer whose socket takes nothing for this long is dropped
};

/// A face's tile in the picture, for the page's one-face views and /stats.json.
struct FaceTile {
    std::string id;
    int x = 0, y = 0, width = 0, height = 0;
    std::uint64_t received = 0;  ///< samples
    std::uint64_t lost = 0;
    bool gone = false;
};

/// What the player reports next to the server's own figures in /stats.json.
struct PlayerStatus {
    std::vector<FaceTile> faces;
    std::uint64_t frames = 0;          ///< ticks so far
    std::uint64_t frames_decoded = 0;  ///< face frames out of the samples
    std::uint64_t frames_lost = 0;
};

/// The whole run's figures (player_node's --stats-json "serve").
struct ServeFigures {
    std::uint64_t parts_published = 0;   ///< stream parts: one a tick (a repeat re-sends its JPEG)
    std::uint64_t pictures_encoded = 0;  ///< JPEG encodings: at most one a new picture
    std::uint64_t parts_served = 0;      ///< parts written to viewers, all viewers
    std::uint64_t parts_skipped = 0;     ///< parts a slow viewer never got (it got a newer one)
    std::uint64_t viewers_total = 0;     ///< streams opened
    std::uint64_t viewers_refused = 0;   ///< 503: every slot taken
    std::uint64_t viewers_dropped = 0;   ///< closed by us: a socket that took nothing in time
    int viewers_peak = 0;
    /// A picture's source time -> its part written to a viewer's socket, once per picture and
    /// viewer; pictures without a source time are not counted.
    fap::Percentiles served_latency_ms;
    fap::Percentiles encode_ms;
};

/// An HTTP server (cpp-httplib) on its own threads: `/` (the page: the picture of every face and
/// each face alone, the live latency), `/stream.mjpg` (multipart/x-mixed-replace, a JPEG part a
/// tick with Content-Length and X-Source-Time) and `/stats.json`. A picture is JPEG-encoded once
/// for every viewer, and only while someone watches (a picture that came while nobody did is
/// encoded on the server's thread when a viewer arrives); each viewer takes the newest part when
/// its socket is ready (a slow viewer skips parts), so neither the player nor the other viewers
/// ever wait for one.
class LiveServer {
public:
    /// Binds the address now: fap::InputError naming it when it cannot (in use, not this
    /// machine's), before any other work; then serves until destroyed.
    explicit LiveServer(const LiveServerOptions& options);
    ~LiveServer();
    LiveServer(const LiveServer&) = delete;
    LiveServer& operator=(const LiveServer&) = delete;

    [[nodiscard]] int port() const;
    [[nodiscard]] std::string url() const;  ///< http://HOST:PORT/

    /// A new picture (BGR, the options' size) for this tick, showing face frames whose newest
    /// source time is `source_ns` (nullopt: none, or a media time). Encodes it when someone
    /// watches (about 1 ms at 640x480), else keeps a copy; never waits for a viewer.
    void publish(const cv::Mat& bgr, std::optional<std::int64_t> source_ns);
    /// This tick shows the last picture again.
    void repeat();
    void set_status(PlayerStatus status);
    [[nodiscard]] ServeFigures figures() const;

private:
    struct State;
    std::shared_ptr<State> state_;
};

}  // namespace player
