#include "cli/view_server.h"

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>  // before Boost 1.74's asio, which uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "cli/view_protocol.h"
#include "cli/viewer_assets.h"
#include "wire/frame_proto.h"

namespace mpm::cli {

void ViewStats::Hold(std::int64_t bytes) {
  frames_held++;
  const std::int64_t now = bytes_held += bytes;
  std::int64_t seen = max_bytes_held.load();
  while (now > seen && !max_bytes_held.compare_exchange_weak(seen, now)) {
  }
}

void ViewStats::Release(std::int64_t bytes) {
  frames_held--;
  bytes_held -= bytes;
}

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// Frames above this many particles travel as the daemon's uint16 quantisation (6 bytes a
// particle instead of 12).
constexpr std::int64_t kQuantizeAbove = 500000;

// One message for the page: text (JSON) or a binary frame, whose bytes count as held.
struct Outgoing {
  std::shared_ptr<const std::string> data;
  bool binary = false;
};

// The gRPC side of one page (view_server.h): a thread that answers its requests.
class Viewer : public std::enable_shared_from_this<Viewer> {
 public:
  using SendFn = std::function<void(Outgoing)>;
  Viewer(Connection& connection, ViewStats& stats, SendFn send)
      : connection_(connection), stats_(stats), send_(std::move(send)) {}

  void Start() {
    stats_.viewers++;
    std::thread([self = shared_from_this()] {
      self->Run();
      self->stats_.viewers--;
    }).detach();
  }

  // A text message from the page (io thread). Bad JSON is answered with an error.
  void OnMessage(const std::string& text) {
    Json op = Json::parse(text, nullptr, false);
    if (op.is_discarded() || !op.is_object() || !op.contains("op")) {
      Send(view::ErrorMessage("request", "INVALID_ARGUMENT", "not a viewer request: " + text.substr(0, 80)));
      return;
    }
    std::lock_guard<std::mutex> lock(mu_);
    inbox_.push_back(std::move(op));
    cv_.notify_one();
  }

  void Close() {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
    if (active_) active_->TryCancel();
    cv_.notify_one();
  }

 private:
  void Send(std::string text) { send_({std::make_shared<const std::string>(std::move(text)), false}); }

  void SendError(const std::string& scope, const grpc::Status& st) {
    Send(view::ErrorMessage(scope, GrpcCodeName(st.error_code()), st.error_message()));
  }

  // The worker: requests from the page, then what is due (lists, status, the next frame).
  void Run() {
    auto list_due = Clock::now(), status_due = Clock::now();
    for (;;) {
      std::deque<Json> ops;
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait_for(lock, std::chrono::milliseconds(40), [&] { return closed_ || !inbox_.empty(); });
        if (closed_) return;
        ops.swap(inbox_);
      }
      for (const Json& op : ops) Handle(op, &list_due, &status_due);
      const auto now = Clock::now();
      if (now >= list_due) {
        List();
        list_due = now + std::chrono::seconds(1);
      }
      if (!session_.empty() && now >= status_due) {
        Refresh(true);
        Send(view::GatewayMessage(following_, awaiting_ack_, last_sent_, seek_));
        status_due = now + std::chrono::seconds(1);
      }
      if (!session_.empty() && !awaiting_ack_) NextFrame();
    }
  }

  void Handle(const Json& op, Clock::time_point* list_due, Clock::time_point* status_due) {
    const std::string name = op.value("op", "");
    if (name == "list") {
      *list_due = Clock::now();
    } else if (name == "open" && op.contains("session") && op["session"].is_string()) {
      session_ = op["session"].get<std::string>();
      particles_ = op.value("particles", true);
      meshes_ = op.value("meshes", true);
      following_ = true;
      seek_ = -1;
      last_sent_ = -1;
      awaiting_ack_ = false;
      have_info_ = false;
      *status_due = Clock::now();
    } else if (name == "content") {
      particles_ = op.value("particles", particles_);
      meshes_ = op.value("meshes", meshes_);
      if (!following_ && last_sent_ >= 0) seek_ = last_sent_;  // show the same frame anew
      last_sent_ = -1;
    } else if (name == "follow") {
      following_ = true;
      seek_ = -1;
    } else if (name == "seek" && op.contains("frame") && op["frame"].is_number_integer()) {
      following_ = false;
      seek_ = op["frame"].get<std::int64_t>();
    } else if (name == "ack") {
      awaiting_ack_ = false;
    } else if (name == "control") {
      Control(op.value("action", ""));
    } else {
      Send(view::ErrorMessage("request", "INVALID_ARGUMENT", "unknown viewer request \"" + name + "\""));
    }
  }

  void List() {
    v1::ListSessionsRequest req;
    req.set_page_size(200);
    v1::ListSessionsResponse resp;
    const grpc::Status st = connection_.sim().ListSessions(connection_.Context().get(), req, &resp);
    if (!st.ok()) return SendError("daemon", st);
    Send(view::SessionsMessage(resp));
  }

  // GetSession into info_; with `send`, the page gets it too. False (and an error for the
  // page) when it failed; a deleted session closes.
  bool Refresh(bool send) {
    v1::GetSessionRequest req;
    req.set_session_id(session_);
    const grpc::Status st = connection_.sim().GetSession(connection_.SessionContext(session_).get(), req, &info_);
    if (!st.ok()) {
      SendError("session", st);
      if (st.error_code() == grpc::StatusCode::NOT_FOUND) session_.clear();
      return false;
    }
    have_info_ = true;
    if (send) Send(view::SessionMessage(info_));
    return true;
  }

  void Control(const std::string& action) {
    if (session_.empty()) return Send(view::ErrorMessage("control", "FAILED_PRECONDITION", "no session open"));
    v1::SessionRequest req;
    req.set_session_id(session_);
    v1::Session out;
    grpc::Status st;
    auto ctx = connection_.SessionContext(session_);
    if (action == "pause") st = connection_.sim().PauseSession(ctx.get(), req, &out);
    else if (action == "resume") st = connection_.sim().ResumeSession(ctx.get(), req, &out);
    else if (action == "cancel") st = connection_.sim().CancelSession(ctx.get(), req, &out);
    else return Send(view::ErrorMessage("control", "INVALID_ARGUMENT", "unknown action \"" + action + "\""));
    if (!st.ok()) return SendError("control", st);
    info_ = out;
    Send(view::ControlMessage(action, out));
    Send(view::SessionMessage(out));
  }

  // Sends the frame due, if any: a seek's, or the newest one when following and newer than
  // the last sent.
  void NextFrame() {
    std::int64_t frame = -1;
    bool live = false;
    if (seek_ >= 0) {
      frame = seek_;
    } else if (following_) {
      if (!Refresh(false)) return;
      if (info_.newest_frame() > last_sent_) frame = info_.newest_frame(), live = true;
    }
    if (frame < 0 || !have_info_) return;
    seek_ = -1;
    std::string message;
    const grpc::Status st = Fetch(frame, live, &message);
    if (!st.ok()) return SendError("frame", st);
    last_sent_ = frame;
    awaiting_ack_ = true;
    const std::int64_t bytes = std::int64_t(message.size());
    stats_.Hold(bytes);
    send_({std::make_shared<const std::string>(std::move(message)), true});
  }

  // One frame through StreamFrames (chunked, any size), verified, as the page's message.
  grpc::Status Fetch(std::int64_t frame, bool live, std::string* message) {
    v1::StreamFramesRequest req;
    req.set_session_id(session_);
    req.set_from_frame(frame);
    req.set_to_frame(frame);
    v1::FrameContent* c = req.mutable_content();
    c->set_particles(particles_);
    if (particles_)
      for (int a : info_.attributes())
        if (a == v1::Output::OBJECT) c->add_attributes(v1::Output::OBJECT);
    c->set_meshes(meshes_ && info_.meshing());
    c->set_colliders(true);
    c->set_position_encoding(info_.particle_count() > kQuantizeAbove ? v1::UINT16 : v1::FLOAT32);
    auto ctx = connection_.SessionContext(session_, false);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (closed_) return grpc::Status::CANCELLED;
      active_ = ctx.get();
    }
    auto reader = connection_.sim().StreamFrames(ctx.get(), req);
    FrameAssembler assembler;
    bool done = false;
    v1::FrameChunk chunk;
    while (!done && reader->Read(&chunk))
      if (Status s = AddChunk(chunk, &assembler, nullptr, &done); !s.ok()) {
        ctx->TryCancel();
        reader->Finish();
        std::lock_guard<std::mutex> lock(mu_);
        active_ = nullptr;
        return {grpc::StatusCode::DATA_LOSS, s.message()};
      }
    if (done) ctx->TryCancel();  // one frame asked for: nothing else is coming
    grpc::Status st = reader->Finish();
    {
      std::lock_guard<std::mutex> lock(mu_);
      active_ = nullptr;
    }
    if (!done) return st.ok() ? grpc::Status(grpc::StatusCode::NOT_FOUND, "frame " + std::to_string(frame) + " is not held") : st;
    if (!view::SectionsFit(assembler.header(), assembler.data().size()))
      return {grpc::StatusCode::DATA_LOSS, "frame " + std::to_string(frame) + ": sections outside its data"};
    *message = view::EncodeFrameMessage(assembler.header(), assembler.data(), info_, live);
    return grpc::Status::OK;
  }

  Connection& connection_;
  ViewStats& stats_;
  SendFn send_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Json> inbox_;        // guarded by mu_
  bool closed_ = false;           // guarded by mu_
  grpc::ClientContext* active_ = nullptr;  // the frame stream under way, guarded by mu_
  // The worker's own state.
  std::string session_;
  v1::Session info_;
  bool have_info_ = false;
  bool particles_ = true, meshes_ = true, following_ = true, awaiting_ack_ = false;
  std::int64_t seek_ = -1, last_sent_ = -1;
};

// A page's WebSocket: reads its requests into a Viewer, writes the Viewer's messages in order.
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(tcp::socket socket, Connection& connection, ViewStats& stats)
      : ws_(std::move(socket)), connection_(connection), stats_(stats) {}

  void Run(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(1 << 16);
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      std::weak_ptr<WebSocketSession> weak = self;
      self->viewer_ = std::make_shared<Viewer>(self->connection_, self->stats_,
                                               [weak, &stats = self->stats_](Outgoing m) {
                                                 if (auto s = weak.lock()) return s->Send(std::move(m));
                                                 if (m.binary) stats.Release(std::int64_t(m.data->size()));
                                               });
      self->viewer_->Start();
      self->Read();
    });
  }

  // Any thread: queues a message; frames dropped on a closed socket release their bytes.
  void Send(Outgoing m) {
    net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(m)]() mutable {
      if (self->closed_) {
        if (m.binary) self->stats_.Release(std::int64_t(m.data->size()));
        return;
      }
      self->queue_.push_back(std::move(m));
      if (self->queue_.size() == 1) self->Write();
    });
  }

 private:
  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->Closed();
      self->viewer_->OnMessage(beast::buffers_to_string(self->buffer_.data()));
      self->buffer_.consume(self->buffer_.size());
      self->Read();
    });
  }

  void Write() {
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(*queue_.front().data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      const Outgoing done = std::move(self->queue_.front());
                      self->queue_.pop_front();
                      if (done.binary) self->stats_.Release(std::int64_t(done.data->size()));
                      if (ec) return self->Closed();
                      if (!self->queue_.empty()) self->Write();
                    });
  }

  void Closed() {
    if (closed_) return;
    closed_ = true;
    if (viewer_) viewer_->Close();
    for (const Outgoing& m : queue_)
      if (m.binary && &m != &queue_.front()) stats_.Release(std::int64_t(m.data->size()));
    if (!queue_.empty()) queue_.erase(queue_.begin() + 1, queue_.end());  // the front is in flight
  }

  websocket::stream<beast::tcp_stream> ws_;
  Connection& connection_;
  ViewStats& stats_;
  std::shared_ptr<Viewer> viewer_;
  beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;  // front: being written
  bool closed_ = false;
};

// The reply to a plain HTTP request: an embedded page file, /stats, or 404.
http::response<http::string_body> Respond(const http::request<http::string_body>& req,
                                          const ViewStats& stats) {
  http::response<http::string_body> res{http::status::ok, req.version()};
  res.keep_alive(req.keep_alive());
  res.set(http::field::server, "mpmctl-view");
  res.set(http::field::cache_control, "no-cache");
  std::string target(req.target());
  if (const std::size_t q = target.find('?'); q != std::string::npos) target.resize(q);
  if (target == "/stats") {
    res.set(http::field::content_type, "application/json");
    res.body() = Json{{"viewers", stats.viewers.load()}, {"frames_held", stats.frames_held.load()},
                      {"bytes_held", stats.bytes_held.load()},
                      {"max_bytes_held", stats.max_bytes_held.load()}}.dump();
  } else if (const ViewerAsset* a = FindViewerAsset(target == "/" ? "/index.html" : target)) {
    res.set(http::field::content_type, a->content_type);
    res.body().assign(reinterpret_cast<const char*>(a->data), a->size);
  } else {
    res.result(http::status::not_found);
    res.set(http::field::content_type, "text/plain");
    res.body() = "not found: " + target + "\n";
  }
  res.prepare_payload();
  return res;
}

// One HTTP connection: requests answered in turn until it upgrades to a WebSocket at /ws.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Connection& connection, ViewStats& stats)
      : stream_(std::move(socket)), connection_(connection), stats_(stats) {}

  void Read() {
    request_ = {};
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, request_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return;
      if (websocket::is_upgrade(self->request_) && self->request_.target().starts_with("/ws")) {
        std::make_shared<WebSocketSession>(self->stream_.release_socket(), self->connection_, self->stats_)
            ->Run(std::move(self->request_));
        return;
      }
      auto res = std::make_shared<http::response<http::string_body>>(Respond(self->request_, self->stats_));
      http::async_write(self->stream_, *res, [self, res](beast::error_code write_ec, std::size_t) {
        if (write_ec || !res->keep_alive()) {
          beast::error_code ignored;
          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
          return;
        }
        self->Read();
      });
    });
  }

 private:
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  Connection& connection_;
  ViewStats& stats_;
};

void Accept(tcp::acceptor& acceptor, Connection& connection, ViewStats& stats) {
  acceptor.async_accept([&](beast::error_code ec, tcp::socket socket) {
    if (!ec) std::make_shared<HttpSession>(std::move(socket), connection, stats)->Read();
    Accept(acceptor, connection, stats);
  });
}

bool SplitHostPort(const std::string& listen, std::string* host, unsigned short* port) {
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos) return false;
  *host = listen.substr(0, colon);
  if (host->size() > 1 && host->front() == '[' && host->back() == ']') *host = host->substr(1, host->size() - 2);
  try {
    const int p = std::stoi(listen.substr(colon + 1));
    if (p < 0 || p > 65535) return false;
    *port = static_cast<unsigned short>(p);
  } catch (...) {
    return false;
  }
  return true;
}

}  // namespace

int RunView(Connection& connection, const ViewOptions& options) {
  std::string host;
  unsigned short port = 0;
  if (!SplitHostPort(options.listen, &host, &port)) {
    std::fprintf(stderr, "mpmctl view: --listen: \"%s\" is not host:port\n", options.listen.c_str());
    return kExitUsage;
  }
  net::io_context ioc;
  beast::error_code ec;
  const auto address = net::ip::make_address(host == "localhost" ? "127.0.0.1" : host, ec);
  if (ec) {
    std::fprintf(stderr, "mpmctl view: --listen: \"%s\" is not an IP address\n", host.c_str());
    return kExitUsage;
  }
  tcp::acceptor acceptor(ioc);
  const tcp::endpoint endpoint(address, port);
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    std::fprintf(stderr, "mpmctl view: --listen %s: %s\n", options.listen.c_str(), ec.message().c_str());
    return kExitUsage;
  }
  ViewStats stats;
  Accept(acceptor, connection, stats);
  const auto bound = acceptor.local_endpoint();
  std::string url = "http://" + (bound.address().is_v6() ? "[" + bound.address().to_string() + "]"
                                                         : bound.address().to_string()) +
                    ":" + std::to_string(bound.port()) + "/";
  if (!options.session_id.empty()) url += "?session=" + options.session_id;
  std::printf("mpmctl view: %s (daemon %s)\n", url.c_str(), connection.options().server.c_str());
  std::fflush(stdout);
  net::signal_set signals(ioc, SIGINT, SIGTERM);
  signals.async_wait([&](beast::error_code, int) { ioc.stop(); });
  ioc.run();
  return kExitOk;
}

}  // namespace mpm::cli
