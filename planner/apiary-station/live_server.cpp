#include "live_server.hpp"

#include <algorithm>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include "apiary/log.hpp"

namespace apiary::service {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using namespace std::chrono_literals;

namespace {

using Message = std::shared_ptr<const std::string>;

// A list that keeps at most `cap` entries by dropping every other one (the first and the
// newest stay): a track thinned evenly, however long the flight.
class Thinned {
 public:
  explicit Thinned(std::size_t cap) : cap_(cap) {}
  void Push(Json j) {
    ++pushed_;
    v_.push_back(std::move(j));
    if (v_.size() <= cap_) return;
    std::vector<Json> kept;
    for (std::size_t i = 0; i < v_.size(); ++i) {
      if (i % 2 == 0 || i + 1 == v_.size()) kept.push_back(std::move(v_[i]));
    }
    v_.swap(kept);
  }
  void AppendTo(Json& a) const {
    for (const Json& j : v_) a.push_back(j);
  }
  long dropped() const { return pushed_ - static_cast<long>(v_.size()); }

 private:
  std::size_t cap_;
  std::vector<Json> v_;
  long pushed_ = 0;
};

// The newest `cap` entries, the older ones dropped and counted: a list of events.
class Recent {
 public:
  explicit Recent(std::size_t cap) : cap_(cap) {}
  void Push(Json j) {
    v_.push_back(std::move(j));
    if (v_.size() > cap_) {
      v_.pop_front();
      ++dropped_;
    }
  }
  void AppendTo(Json& a) const {
    for (const Json& j : v_) a.push_back(j);
  }
  long dropped() const { return dropped_; }

 private:
  std::size_t cap_;
  std::deque<Json> v_;
  long dropped_ = 0;
};

class WsSession;

// Every client and what a new one is told first. Touched only on the I/O thread.
class Hub {
 public:
  explicit Hub(std::size_t queue_bytes) : queue_bytes_(queue_bytes) {}
  std::size_t queue_bytes() const { return queue_bytes_; }
  void SetHeader(Json h) { header_ = std::move(h); }
  // What the station says about itself (a silence: SilenceWatch), sent to every client now
  // and to each new one in its snapshot.
  void SetStation(Json station);
  void Join(const std::shared_ptr<WsSession>& s);
  void Leave(WsSession* s);
  // Keeps what a late joiner needs and sends the batch to every client.
  void Publish(std::vector<Json> records, const Message& batch);
  void CloseAll();
  std::size_t clients() const { return sessions_.size(); }

 private:
  Message Snapshot() const;
  std::size_t queue_bytes_;
  Json header_, station_;
  std::map<std::pair<std::string, int>, Json> latest_;  // (type, key) -> its newest record
  std::map<int, Thinned> states_;
  // The planner's statuses: those while it optimises (the convergence) thinned, every other
  // one (its phases and messages) the newest 2,000, and each job's last optimising status
  // (its evaluations; the 64 newest jobs).
  Thinned optimising_{1000}, tracks_{500};
  Recent phases_{2000}, reports_{5000}, notes_{1000};
  std::deque<Json> last_optimising_;
  std::map<WsSession*, std::shared_ptr<WsSession>> sessions_;
};

std::atomic<int> g_connections{0};

class Counted {
 public:
  Counted() { ++g_connections; }
  ~Counted() { --g_connections; }
  Counted(const Counted&) = delete;
  Counted& operator=(const Counted&) = delete;
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Hub& hub) : ws_(std::move(socket)), hub_(hub) {}

  void Run(http::request<http::string_body> req) {
    beast::error_code ec;
    // A small kernel send buffer, so that a client that does not read shows in our queue.
    beast::get_lowest_layer(ws_).socket().set_option(asio::socket_base::send_buffer_size(65536),
                                                     ec);
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = 10s;
    t.idle_timeout = 20s;  // a half-open client: pinged at 10 s, dropped at 20 s
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.read_message_max(4096);
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::OnAccept, shared_from_this()));
  }

  void Send(const Message& m) {
    if (closed_) return;
    // The limit holds for what waits behind the message being written (the first, a
    // snapshot, may be larger than the limit itself).
    const std::size_t waiting = queue_.empty() ? 0 : queued_ - queue_.front()->size();
    if (!queue_.empty() && waiting + m->size() > hub_.queue_bytes()) {
      log::Warning("live view: dropped a client that does not keep up (" +
                   std::to_string((waiting + m->size()) / 1024) + " KB waiting, limit " +
                   std::to_string(hub_.queue_bytes() / 1024) + " KB)");
      Close();
      return;
    }
    queued_ += m->size();
    queue_.push_back(m);
    if (queue_.size() == 1) Write();
  }

  void Leave(const char* when, const beast::error_code& ec) {
    if (!closed_ && ec != websocket::error::closed) {
      log::Info(std::string("live view: a client left (") + when + ": " + ec.message() + ")");
    }
    Close();
  }
  void Close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
    hub_.Leave(this);
  }

 private:
  void OnAccept(beast::error_code ec) {
    if (ec) return Leave("the WebSocket handshake failed", ec);
    hub_.Join(shared_from_this());
    Read();
  }
  void Read() {
    ws_.async_read(in_, beast::bind_front_handler(&WsSession::OnRead, shared_from_this()));
  }
  void OnRead(beast::error_code ec, std::size_t) {
    // Closed, garbage, too large, or silent past the idle timeout.
    if (ec) return Leave("reading", ec);
    in_.consume(in_.size());  // the page sends nothing we use
    Read();
  }
  void Write() {
    ws_.text(true);
    ws_.async_write(asio::buffer(*queue_.front()),
                    beast::bind_front_handler(&WsSession::OnWrite, shared_from_this()));
  }
  void OnWrite(beast::error_code ec, std::size_t) {
    if (ec) return Leave("writing", ec);
    queued_ -= queue_.front()->size();
    queue_.pop_front();
    if (!queue_.empty() && !closed_) Write();
  }

  Counted counted_;
  websocket::stream<beast::tcp_stream> ws_;
  Hub& hub_;
  beast::flat_buffer in_;
  std::deque<Message> queue_;
  std::size_t queued_ = 0;
  bool closed_ = false;
};

void Hub::Join(const std::shared_ptr<WsSession>& s) {
  sessions_[s.get()] = s;
  s->Send(Snapshot());
}

void Hub::Leave(WsSession* s) { sessions_.erase(s); }

void Hub::CloseAll() {
  auto all = sessions_;
  for (auto& [p, s] : all) s->Close();
}

void Hub::Publish(std::vector<Json> records, const Message& batch) {
  for (Json& r : records) {
    const std::string kind = r["record"].get<std::string>();
    if (kind == "planned_track") {
      tracks_.Push(std::move(r));
    } else if (kind == "note") {
      notes_.Push(std::move(r));
    } else if (kind == "sample") {
      const std::string type = r["type"].get<std::string>();
      const Json& s = r["sample"];
      if (type == "UavState_") {
        const int id = s.value("uav_id", 0);
        states_.try_emplace(id, 1000).first->second.Push(std::move(r));
      } else if (type == "PlannerStatus_") {
        if (s.value("phase", 0) == 2) {  // optimising
          const auto job = s.value("job_id", 0u);
          if (!last_optimising_.empty() &&
              last_optimising_.back()["sample"].value("job_id", 0u) == job) {
            last_optimising_.back() = r;
          } else {
            last_optimising_.push_back(r);
            if (last_optimising_.size() > 64) last_optimising_.pop_front();
          }
          optimising_.Push(std::move(r));
        } else {
          phases_.Push(std::move(r));
        }
      } else if (type == "AgentReport_") {
        reports_.Push(std::move(r));
      } else if (type == "ControlPlan_") {
        latest_[{type, s.value("uav_id", 0)}] = std::move(r);
      } else if (type != "EvalBatch_" && type != "EvalResult_") {
        latest_[{type, 0}] = std::move(r);
      }
    }
  }
  auto all = sessions_;
  for (auto& [p, s] : all) s->Send(batch);
}

void Hub::SetStation(Json station) {
  station_ = std::move(station);
  Json m;
  m["kind"] = "station";
  m["station"] = station_;
  const auto text =
      std::make_shared<const std::string>(m.dump(-1, ' ', false, Json::error_handler_t::replace));
  auto all = sessions_;
  for (auto& [p, s] : all) s->Send(text);
}

Message Hub::Snapshot() const {
  Json records = Json::array();
  for (const auto& [key, r] : latest_) records.push_back(r);
  // The statuses in the order they came (each job's last optimising one may also be in the
  // thinned list: once).
  Json statuses = Json::array();
  optimising_.AppendTo(statuses);
  phases_.AppendTo(statuses);
  for (const Json& r : last_optimising_) statuses.push_back(r);
  std::stable_sort(statuses.begin(), statuses.end(), [](const Json& a, const Json& b) {
    return a.value("t_recv_ns", std::int64_t{0}) < b.value("t_recv_ns", std::int64_t{0});
  });
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    if (i > 0 && statuses[i] == statuses[i - 1]) continue;
    records.push_back(std::move(statuses[i]));
  }
  tracks_.AppendTo(records);
  reports_.AppendTo(records);
  notes_.AppendTo(records);
  long states_dropped = 0;
  for (const auto& [id, v] : states_) {
    v.AppendTo(records);
    states_dropped += v.dropped();
  }
  Json m;
  m["kind"] = "snapshot";
  m["header"] = header_;
  m["station"] = station_;
  // What the snapshot leaves out of what the station has seen (records, by kind).
  m["omitted"] = {{"optimising_statuses", optimising_.dropped()},
                  {"other_statuses", phases_.dropped()},
                  {"reports", reports_.dropped()},
                  {"notes", notes_.dropped()},
                  {"states", states_dropped},
                  {"planned_tracks", tracks_.dropped()}};
  m["records"] = std::move(records);
  return std::make_shared<const std::string>(
      m.dump(-1, ' ', false, Json::error_handler_t::replace));
}

// One HTTP connection: the page, or the upgrade to the WebSocket.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Hub& hub) : stream_(std::move(socket)), hub_(hub) {}
  void Run() { Read(); }

 private:
  void Read() {
    parser_.emplace();
    parser_->header_limit(8192);
    parser_->body_limit(4096);
    stream_.expires_after(10s);  // a half-open or dribbling client is cut off
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
  }
  void OnRead(beast::error_code ec, std::size_t) {
    if (ec) return Shut();  // closed, timed out, or not HTTP: nothing to answer
    http::request<http::string_body> req = parser_->release();
    if (websocket::is_upgrade(req)) {
      if (req.target() != "/ws") return Reply(Text(req, http::status::not_found, "not found\n"));
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), hub_)->Run(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return Reply(Text(req, http::status::method_not_allowed, "only GET\n"));
    }
    const beast::string_view target = req.target();
    if (target == "/" || target == "/index.html") {
      auto res = Text(req, http::status::ok, LivePage());
      res.set(http::field::content_type, "text/html; charset=utf-8");
      return Reply(std::move(res));
    }
    if (target == "/healthz") {
      return Reply(Text(req, http::status::ok, std::to_string(hub_.clients()) + " clients\n"));
    }
    return Reply(Text(req, http::status::not_found, "not found\n"));
  }
  static http::response<http::string_body> Text(const http::request<http::string_body>& req,
                                                http::status status, const std::string& body) {
    http::response<http::string_body> res{status, req.version()};
    res.set(http::field::server, "apiary-station");
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    res.body() = req.method() == http::verb::head ? std::string() : body;
    res.prepare_payload();
    if (req.method() == http::verb::head) {
      res.content_length(body.size());
    }
    return res;
  }
  void Reply(http::response<http::string_body>&& res) {
    auto sp = std::make_shared<http::response<http::string_body>>(std::move(res));
    stream_.expires_after(10s);
    http::async_write(stream_, *sp,
                      [self = shared_from_this(), sp](beast::error_code ec, std::size_t) {
                        if (ec || !sp->keep_alive()) return self->Shut();
                        self->Read();
                      });
  }
  void Shut() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
  }

  Counted counted_;
  beast::tcp_stream stream_;
  Hub& hub_;
  beast::flat_buffer buffer_{8192};
  std::optional<http::request_parser<http::string_body>> parser_;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(asio::io_context& ioc, const tcp::endpoint& at, Hub& hub, int max_clients)
      : ioc_(ioc), acceptor_(ioc), hub_(hub), max_clients_(max_clients) {
    acceptor_.open(at.protocol());
    acceptor_.set_option(asio::socket_base::reuse_address(true));
    acceptor_.bind(at);
    acceptor_.listen(asio::socket_base::max_listen_connections);
  }
  void Run() { Accept(); }
  void Stop() {
    beast::error_code ec;
    acceptor_.close(ec);
  }
  unsigned short port() const { return acceptor_.local_endpoint().port(); }

 private:
  void Accept() {
    acceptor_.async_accept(asio::make_strand(ioc_),
                           beast::bind_front_handler(&Listener::OnAccept, shared_from_this()));
  }
  void OnAccept(beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) {
      if (g_connections >= max_clients_) {
        beast::error_code ignored;
        socket.close(ignored);  // over the limit: refused, not queued
      } else {
        std::make_shared<HttpSession>(std::move(socket), hub_)->Run();
      }
    }
    Accept();
  }
  asio::io_context& ioc_;
  tcp::acceptor acceptor_;
  Hub& hub_;
  int max_clients_;
};

// The newest state per UAV of a batch (and every flagged one): what the page draws.
std::vector<Json> ThinStates(std::vector<Json> batch) {
  std::map<int, std::size_t> newest;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const Json& r = batch[i];
    if (r.value("type", "") == "UavState_" && !r.contains("flags")) {
      newest[r["sample"].value("uav_id", 0)] = i;
    }
  }
  std::vector<Json> out;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    Json& r = batch[i];
    if (r.value("type", "") == "UavState_" && !r.contains("flags") &&
        newest[r["sample"].value("uav_id", 0)] != i) {
      continue;
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

Json StationJson(const SilenceWatch& silence, double elapsed_s) {
  Json j;
  j["silent"] = silence.silent();
  j["since_s"] = silence.silent() ? Json(elapsed_s) : Json(nullptr);
  j["hint"] = silence.hint();
  return j;
}

int Serve(TapOptions tap_options, const ServeOptions& o, const std::atomic<bool>& stop) {
  beast::error_code ec;
  const auto address = asio::ip::make_address(o.bind, ec);
  if (ec) throw std::invalid_argument("--bind = '" + o.bind + "': not an IP address");
  SilenceWatch silence(tap_options.connection, DomainTap::Reads(tap_options));
  DomainTap tap(std::move(tap_options));
  asio::io_context ioc{1};
  Hub hub(o.client_queue_bytes);
  hub.SetHeader(tap.Header());
  hub.SetStation(StationJson(silence, 0));
  std::shared_ptr<Listener> listener;
  try {
    listener = std::make_shared<Listener>(
        ioc, tcp::endpoint{address, static_cast<unsigned short>(o.port)}, hub, o.max_clients);
  } catch (const boost::system::system_error& e) {
    throw std::runtime_error("cannot listen on " + o.bind + ":" + std::to_string(o.port) + ": " +
                             e.code().message());
  }
  listener->Run();
  auto work = asio::make_work_guard(ioc);
  std::thread io([&] {
    for (;;) {
      try {
        ioc.run();
        return;
      } catch (const std::exception& e) {  // one client's trouble never stops the server
        log::Warning(std::string("live view: ") + e.what());
      }
    }
  });
  std::printf("apiary-station: live view on http://%s:%u/ (%zu topics)\n", o.bind.c_str(),
              listener->port(), tap.topics().size());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  while (!stop && (o.seconds <= 0 || elapsed() < o.seconds)) {
    std::this_thread::sleep_for(100ms);
    std::vector<Json> batch;
    tap.Drain([&](const Json& r) { batch.push_back(r); });
    if (auto said = silence.Update(elapsed(), tap.samples(), [&] { return tap.Sight(); })) {
      SilenceWatch::Log(said);
      asio::post(ioc, [&hub, station = StationJson(silence, elapsed())]() mutable {
        hub.SetStation(std::move(station));
      });
    }
    if (batch.empty()) continue;
    batch = ThinStates(std::move(batch));
    Json m;
    m["kind"] = "records";
    m["records"] = batch;
    auto text =
        std::make_shared<const std::string>(m.dump(-1, ' ', false, Json::error_handler_t::replace));
    asio::post(ioc, [&hub, records = std::move(batch), text]() mutable {
      hub.Publish(std::move(records), text);
    });
  }
  asio::post(ioc, [&] {
    listener->Stop();
    hub.CloseAll();
  });
  work.reset();
  // Closed sessions finish their handlers and the I/O thread runs out of work.
  const auto give_up = std::chrono::steady_clock::now() + 2s;
  while (!ioc.stopped() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(20ms);
  }
  ioc.stop();
  io.join();
  std::fprintf(stderr, "apiary-station: served %ld samples (%ld flagged, %ld dropped)\n",
               tap.samples(), tap.flagged(), tap.dropped());
  return 0;
}

}  // namespace apiary::service
