// SPDX-License-Identifier: MIT
// LiveServer: cpp-httplib serving the page, the MJPEG stream (each picture encoded once, on the
// player's thread while someone watches; each viewer taking the newest part) and /stats.json.
#include "player/live_server.hpp"

#include <arpa/inet.h>
#include <httplib.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string_view>
#include <thread>
#include <utility>

#include "fap/error.hpp"
#include "page.hpp"

namespace player {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::string_view kBoundary = "fapcastframe";
constexpr auto kLatencyWindow = std::chrono::seconds(10);

/// One encoded picture: the JPEG and the CRLF that ends its part, written to every viewer (and
/// again on a tick that repeats it) after the part's few header lines.
struct Picture {
    std::string body;
    std::size_t jpeg_size = 0;
    std::uint64_t id = 0;
    std::optional<std::int64_t> source_ns;
};

/// A part's boundary and headers; X-Part numbers the parts (a viewer sees the ones it missed).
std::string part_head(const Picture& p, std::uint64_t seq) {
    std::string head;
    head.reserve(160);
    head.append("--").append(kBoundary).append("\r\nContent-Type: image/jpeg\r\n");
    head.append("Content-Length: ").append(std::to_string(p.jpeg_size)).append("\r\n");
    if (p.source_ns) {
        head.append("X-Source-Time: ").append(std::to_string(*p.source_ns)).append("\r\n");
    }
    head.append("X-Part: ").append(std::to_string(seq)).append("\r\n\r\n");
    return head;
}

struct Part {
    std::shared_ptr<const Picture> picture;
    std::uint64_t seq = 0;
};

struct Viewer {
    std::uint64_t last_seq = 0;
    std::uint64_t last_picture = 0;
};

std::string replace_all(std::string text, std::string_view what, const std::string& with) {
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at)) {
        text.replace(at, what.size(), with);
        at += with.size();
    }
    return text;
}

nlohmann::ordered_json optional_ms(const fap::Percentiles& p, double v) {
    return p.count > 0 ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
}

nlohmann::ordered_json faces_json(const std::vector<FaceTile>& faces) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const FaceTile& f : faces) {
        list.push_back({{"id", f.id},
                        {"x", f.x},
                        {"y", f.y},
                        {"width", f.width},
                        {"height", f.height},
                        {"received", f.received},
                        {"lost", f.lost},
                        {"gone", f.gone}});
    }
    return list;
}

/// A Host header (NAME[:PORT]) that names this loopback server: its address or localhost.
bool loopback_name(const std::string& host, const LiveServerOptions& o) {
    const std::string name = host.substr(
            0, host.rfind(':') == std::string::npos || host.find(']') != std::string::npos
                       ? host.size()
                       : host.rfind(':'));
    return name == o.address.host || name == "localhost" || name == "127.0.0.1";
}

}  // namespace

ServeAddress parse_serve_address(const std::string& text) {
    const auto fail = [&]() -> ServeAddress {
        throw fap::UsageError(
                "--serve must be PORT, :PORT or HOST:PORT (HOST an IPv4 address or "
                "localhost, PORT 0..65535; 0 picks a free one), got '" +
                text + "'");
    };
    ServeAddress a;
    std::string_view port = text;
    if (const auto colon = text.rfind(':'); colon != std::string::npos) {
        port = std::string_view(text).substr(colon + 1);
        if (colon > 0) {
            a.host = text.substr(0, colon);
        }
    }
    if (a.host == "localhost") {
        a.host = "127.0.0.1";
    }
    in_addr ip{};
    if (::inet_pton(AF_INET, a.host.c_str(), &ip) != 1) {
        return fail();
    }
    int value = -1;
    const auto r = std::from_chars(port.data(), port.data() + port.size(), value);
    if (port.empty() || r.ec != std::errc() || r.ptr != port.data() + port.size() || value < 0 ||
        value > 65535) {
        return fail();
    }
    a.port = value;
    return a;
}

struct LiveServer::State {
    explicit State(const LiveServerOptions& opts) : o(opts) {}

    LiveServerOptions o;
    httplib::Server http;
    std::thread listener;
    std::thread encoder;
    int port = 0;

    mutable std::mutex m;
    std::condition_variable parts_cv;   // viewers wait for a newer part
    std::condition_variable encode_cv;  // the encoder waits for a picture and a viewer
    bool stopping = false;
    cv::Mat pending;  // the newest picture, not encoded yet
    bool has_pending = false;
    std::optional<std::int64_t> pending_source;
    Part latest;
    std::uint64_t seq = 0;
    std::uint64_t pictures = 0;
    int viewers = 0;
    PlayerStatus status;
    ServeFigures figures;
    std::vector<double> served_ms;
    std::vector<double> encode_ms;
    std::deque<std::pair<Clock::time_point, double>> window;  // served_ms of the last 10 s
    std::optional<double> last_served_ms;
    std::vector<unsigned char> publish_jpeg;  // publish()'s buffer (the player's thread only)

    /// The JPEG of `picture` as a stream part's body, its encoding time in `ms`.
    std::shared_ptr<Picture> encode(const cv::Mat& picture, std::optional<std::int64_t> source,
                                    std::vector<unsigned char>& jpeg, double& ms) const {
        const auto t0 = Clock::now();
        if (!cv::imencode(".jpg", picture, jpeg, {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality})) {
            return nullptr;  // cannot happen for an 8-bit BGR picture; the viewers keep the last
        }
        auto p = std::make_shared<Picture>();
        p->source_ns = source;
        p->jpeg_size = jpeg.size();
        p->body.reserve(jpeg.size() + 2);
        p->body.append(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
        p->body.append("\r\n");
        ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        return p;
    }

    /// Makes `p` the newest part (with m held) and wakes the viewers.
    void put(std::shared_ptr<Picture> p, double ms) {
        p->id = ++pictures;
        latest = Part{std::move(p), ++seq};
        ++figures.parts_published;
        ++figures.pictures_encoded;
        encode_ms.push_back(ms);
        parts_cv.notify_all();
    }

    /// A picture that came while nobody watched is encoded here when a viewer arrives.
    void encode_loop() {
        std::vector<unsigned char> jpeg;
        for (;;) {
            std::unique_lock lock(m);
            encode_cv.wait(lock, [&] { return stopping || (has_pending && viewers > 0); });
            if (stopping) {
                return;
            }
            cv::Mat picture = std::move(pending);
            const auto source = pending_source;
            has_pending = false;
            lock.unlock();
            double ms = 0;
            auto p = encode(picture, source, jpeg, ms);
            lock.lock();
            if (p && !has_pending) {  // not when publish() has put a newer one meanwhile
                put(std::move(p), ms);
            }
        }
    }

    /// The viewer's next part, the newest one (nullptr: none within the wait; stop: false).
    bool next_part(Viewer& v, std::shared_ptr<const Picture>& out, std::uint64_t& seq_out) {
        std::unique_lock lock(m);
        const auto ready = [&] { return stopping || (latest.picture && latest.seq > v.last_seq); };
        parts_cv.wait_for(lock, std::chrono::milliseconds(200), ready);
        if (stopping) {
            return false;
        }
        out = nullptr;
        if (ready()) {
            if (v.last_seq > 0) {
                figures.parts_skipped += latest.seq - v.last_seq - 1;
            }
            v.last_seq = latest.seq;
            seq_out = latest.seq;
            out = latest.picture;
        }
        return true;
    }

    void served(Viewer& v, const Picture& p) {
        const auto now = Clock::now();
        std::optional<double> ms;
        if (p.id != v.last_picture && p.source_ns) {
            ms = fap::ms_since_source(*p.source_ns);
        }
        const std::lock_guard lock(m);
        ++figures.parts_served;
        if (p.id == v.last_picture) {
            return;
        }
        v.last_picture = p.id;
        if (ms) {
            served_ms.push_back(*ms);
            window.emplace_back(now, *ms);
            last_served_ms = *ms;
        }
    }

    void stream(const httplib::Request&, httplib::Response& res) {
        {
            const std::lock_guard lock(m);
            if (viewers >= o.max_viewers) {
                ++figures.viewers_refused;
                res.status = 503;
                res.set_header("Retry-After", "5");
                res.set_content("fapcast player: all " + std::to_string(o.max_viewers) +
                                        " viewer slots are taken (--max-viewers); try again "
                                        "later\n",
                                "text/plain");
                return;
            }
            ++viewers;
            ++figures.viewers_total;
            figures.viewers_peak = std::max(figures.viewers_peak, viewers);
            encode_cv.notify_one();
        }
        res.set_header("Cache-Control", "no-cache, no-store, must-revalidate");
        res.set_header("Pragma", "no-cache");
        auto viewer = std::make_shared<Viewer>();
        res.set_content_provider(
                "multipart/x-mixed-replace; boundary=" + std::string(kBoundary),
                [this, viewer](std::size_t, httplib::DataSink& sink) {
                    std::shared_ptr<const Picture> p;
                    std::uint64_t part_number = 0;
                    if (!next_part(*viewer, p, part_number)) {
                        return false;
                    }
                    if (!p) {
                        return true;  // nothing newer yet: asked again
                    }
                    const std::string head = part_head(*p, part_number);
                    if (!sink.write(head.data(), head.size()) ||
                        !sink.write(p->body.data(), p->body.size())) {
                        return false;  // gone, or its socket took nothing for write_timeout_s
                    }
                    served(*viewer, *p);
                    return true;
                },
                [this](bool) {
                    const std::lock_guard lock(m);
                    --viewers;
                });
    }

    nlohmann::ordered_json stats_json() {
        const std::lock_guard lock(m);
        const auto cutoff = Clock::now() - kLatencyWindow;
        while (!window.empty() && window.front().first < cutoff) {
            window.pop_front();
        }
        std::vector<double> recent;
        recent.reserve(window.size());
        for (const auto& [t, ms] : window) {
            recent.push_back(ms);
        }
        const fap::Percentiles w = fap::percentiles_of(std::move(recent));
        const fap::Percentiles run = fap::percentiles_of(served_ms);
        nlohmann::ordered_json j;
        j["width"] = o.width;
        j["height"] = o.height;
        j["fps"] = o.fps;
        j["frames"] = status.frames;
        j["frames_decoded"] = status.frames_decoded;
        j["frames_lost"] = status.frames_lost;
        j["faces"] = faces_json(status.faces);
        j["viewers"] = {{"now", viewers},
                        {"max", o.max_viewers},
                        {"peak", figures.viewers_peak},
                        {"total", figures.viewers_total},
                        {"refused", figures.viewers_refused}};
        j["stream"] = {{"parts_published", figures.parts_published},
                       {"pictures_encoded", figures.pictures_encoded},
                       {"parts_served", figures.parts_served},
                       {"parts_skipped", figures.parts_skipped}};
        j["latency_ms"] = {
                {"source_to_served",
                 {{"last", w.count > 0 && last_served_ms ? nlohmann::ordered_json(*last_served_ms)
                                                         : nlohmann::ordered_json()},
                  {"median", optional_ms(w, w.median)},
                  {"p99", optional_ms(w, w.p99)},
                  {"count", w.count},
                  {"window_s", kLatencyWindow.count()}}},
                {"source_to_served_run",
                 {{"median", optional_ms(run, run.median)},
                  {"p99", optional_ms(run, run.p99)},
                  {"max", optional_ms(run, run.max)},
                  {"count", run.count}}}};
        return j;
    }

    std::string page() {
        std::string faces;
        {
            const std::lock_guard lock(m);
            faces = faces_json(status.faces).dump();
        }
        std::string html = replace_all(std::string(detail::kPage), "@W@", std::to_string(o.width));
        html = replace_all(std::move(html), "@H@", std::to_string(o.height));
        // In a <script>: "</" must not close it (a face id is [A-Za-z0-9_.-], but still).
        return replace_all(std::move(html), "@FACES@", replace_all(faces, "</", "<\\/"));
    }
};

LiveServer::LiveServer(const LiveServerOptions& options)
    : state_(std::make_shared<State>(options)) {
    State& s = *state_;
    const std::string where = options.address.host + ":" + std::to_string(options.address.port);
    const std::size_t workers = static_cast<std::size_t>(options.max_viewers) * 2 + 4;
    // cpp-httplib's pool (8 threads on 2 cores) would hold at most 8 streams: each open stream
    // keeps a thread, and so may each page's keep-alive connection.
    s.http.new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
    s.http.set_write_timeout(options.write_timeout_s, 0);
    s.http.set_keep_alive_timeout(2);
    // Bound to loopback, only a request for a loopback name is served: a web page whose name was
    // made to resolve to 127.0.0.1 (DNS rebinding) must not read the faces from the user's
    // browser. A server bound elsewhere was asked for by name and checks nothing.
    if (options.address.host.rfind("127.", 0) == 0) {
        s.http.set_pre_routing_handler([&s](const httplib::Request& req, httplib::Response& res) {
            if (!req.has_header("Host") || loopback_name(req.get_header_value("Host"), s.o)) {
                return httplib::Server::HandlerResponse::Unhandled;
            }
            res.status = 403;
            res.set_content("fapcast player: Host '" + req.get_header_value("Host") +
                                    "' is not a name of this loopback server (use " +
                                    s.o.address.host + " or localhost)\n",
                            "text/plain");
            return httplib::Server::HandlerResponse::Handled;
        });
    }
    s.http.Get("/", [&s](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-cache");
        res.set_content(s.page(), "text/html; charset=utf-8");
    });
    s.http.Get("/stream.mjpg",
               [&s](const httplib::Request& req, httplib::Response& res) { s.stream(req, res); });
    s.http.Get("/stats.json", [&s](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-cache");
        res.set_content(s.stats_json().dump(2) + "\n", "application/json");
    });
    errno = 0;
    if (options.address.port == 0) {
        s.port = s.http.bind_to_any_port(options.address.host);
    } else {
        s.port = s.http.bind_to_port(options.address.host, options.address.port)
                         ? options.address.port
                         : -1;
    }
    if (s.port <= 0) {
        const int err = errno;
        throw fap::InputError("--serve " + where + ": cannot listen there (" +
                              (err == EADDRINUSE ? std::string("the port is in use")
                               : err == EADDRNOTAVAIL
                                       ? std::string("not an address of this machine")
                               : err != 0 ? std::string(std::strerror(err))
                                          : std::string("bind failed")) +
                              ")");
    }
    s.encoder = std::thread([&s] { s.encode_loop(); });
    s.listener = std::thread([&s] { s.http.listen_after_bind(); });
    // stop() before listen has started would be lost, and the listener would never end.
    for (int i = 0; i < 2000 && !s.http.is_running(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
}

LiveServer::~LiveServer() {
    State& s = *state_;
    {
        const std::lock_guard lock(s.m);
        s.stopping = true;
    }
    s.parts_cv.notify_all();
    s.encode_cv.notify_all();
    s.http.stop();
    if (s.listener.joinable()) {
        s.listener.join();
    }
    if (s.encoder.joinable()) {
        s.encoder.join();
    }
}

int LiveServer::port() const { return state_->port; }

std::string LiveServer::url() const {
    return "http://" + state_->o.address.host + ":" + std::to_string(state_->port) + "/";
}

void LiveServer::publish(const cv::Mat& bgr, std::optional<std::int64_t> source_ns) {
    State& s = *state_;
    std::unique_lock lock(s.m);
    if (s.viewers > 0) {
        // Watched: encoded here, at once. Handing it to an encoder thread cost more than the
        // encoding (1 ms at 640x480): served p50 +3-4 ms on a loaded 2-core machine.
        s.has_pending = false;
        lock.unlock();
        double ms = 0;
        auto p = s.encode(bgr, source_ns, s.publish_jpeg, ms);
        lock.lock();
        if (p) {
            s.put(std::move(p), ms);
        }
        return;
    }
    lock.unlock();
    cv::Mat copy = bgr.clone();
    lock.lock();
    s.pending = std::move(copy);
    s.pending_source = source_ns;
    s.has_pending = true;
    if (s.viewers == 0) {
        s.latest = Part{};  // a viewer who comes later waits for this picture, not an old one
    }
    s.encode_cv.notify_one();
}

void LiveServer::repeat() {
    State& s = *state_;
    const std::lock_guard lock(s.m);
    if (s.has_pending || !s.latest.picture) {
        return;  // the new picture is on its way
    }
    s.latest.seq = ++s.seq;
    ++s.figures.parts_published;
    s.parts_cv.notify_all();
}

void LiveServer::set_status(PlayerStatus status) {
    const std::lock_guard lock(state_->m);
    state_->status = std::move(status);
}

ServeFigures LiveServer::figures() const {
    const std::lock_guard lock(state_->m);
    ServeFigures f = state_->figures;
    f.served_latency_ms = fap::percentiles_of(state_->served_ms);
    f.encode_ms = fap::percentiles_of(state_->encode_ms);
    return f;
}

}  // namespace player
