#include "satsim/console/web_server.h"

#include <civetweb.h>
#include <spdlog/spdlog.h>

#include <cstring>
#include <mutex>

namespace satsim::console {

namespace {

std::once_flag g_init;

const char* kSubprotocols[] = {kFoxgloveSubprotocol, kPageSubprotocol};
mg_websocket_subprotocols g_subprotocols = {2, kSubprotocols};

struct Connection {
  int client = 0;
};

}  // namespace

void AppendWebSocketFrame(std::string& out, bool binary, const std::string& payload) {
  out.push_back(static_cast<char>(0x80 | (binary ? 0x2 : 0x1)));   // FIN + opcode
  const uint64_t n = payload.size();
  if (n < 126) {
    out.push_back(static_cast<char>(n));
  } else if (n <= 0xffff) {
    out.push_back(126);
    out.push_back(static_cast<char>(n >> 8));
    out.push_back(static_cast<char>(n & 0xff));
  } else {
    out.push_back(127);
    for (int i = 7; i >= 0; --i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  }
  out += payload;
}

namespace {

int OnHttp(mg_connection* conn, void* data) {
  auto* server = static_cast<WebServer*>(data);
  const mg_request_info* ri = mg_get_request_info(conn);
  const std::string uri = ri->local_uri ? ri->local_uri : "/";
  const WebFile* f = server->File(uri);
  if (!f || std::strcmp(ri->request_method, "GET") != 0) {
    const std::string body = f ? "only GET\n" : "no such page: " + uri + "\n";
    mg_printf(conn, "HTTP/1.1 %d %s\r\nContent-Type: text/plain\r\nContent-Length: %zu\r\nConnection: close\r\n\r\n%s",
              f ? 405 : 404, f ? "Method Not Allowed" : "Not Found", body.size(), body.c_str());
    return f ? 405 : 404;
  }
  mg_printf(conn, "HTTP/1.1 200 OK\r\nContent-Type: %s\r\nContent-Length: %zu\r\nCache-Control: no-store\r\n"
            "X-Content-Type-Options: nosniff\r\n\r\n", f->content_type.c_str(), f->body.size());
  mg_write(conn, f->body.data(), f->body.size());
  return 200;
}

int OnWsConnect(const mg_connection* conn, void* data) {
  auto* server = static_cast<WebServer*>(data);
  const mg_request_info* ri = mg_get_request_info(conn);
  const char* proto = ri->acceptedWebSocketSubprotocol;
  if (!proto) {
    spdlog::warn("a WebSocket client from {}:{} asked for none of the subprotocols {} and {}: refused", ri->remote_addr,
                 ri->remote_port, kFoxgloveSubprotocol, kPageSubprotocol);
    return 1;
  }
  if (std::strcmp(proto, kPageSubprotocol) == 0) {
    const char* origin = mg_get_header(conn, "Origin");
    if (!server->OriginAllowed(origin ? origin : "")) {
      spdlog::warn("a page connection from origin '{}' refused: only the console's own page may connect as {}",
                   origin ? origin : "", kPageSubprotocol);
      return 1;
    }
  }
  return 0;
}

void OnWsReady(mg_connection* conn, void* data) {
  auto* server = static_cast<WebServer*>(data);
  const mg_request_info* ri = mg_get_request_info(conn);
  auto* c = new Connection;
  // A batch of frames as RFC 6455 server frames (FIN, opcode, length, no mask) in one buffer: one write.
  auto buffer = std::make_shared<std::string>();
  c->client = server->hub().Connect(ri->acceptedWebSocketSubprotocol, [conn, buffer](const std::vector<ClientQueue::Frame>& frames) {
    std::string& out = *buffer;
    out.clear();
    for (const auto& [binary, payload] : frames) AppendWebSocketFrame(out, binary, payload);
    mg_lock_connection(conn);
    const int r = mg_write(conn, out.data(), out.size());
    mg_unlock_connection(conn);
    return r == static_cast<int>(out.size());
  });
  mg_set_user_connection_data(conn, c);
  spdlog::info("client {} connected from {}:{} ({})", c->client, ri->remote_addr, ri->remote_port,
               ri->acceptedWebSocketSubprotocol);
}

int OnWsData(mg_connection* conn, int bits, char* data, size_t len, void* cbdata) {
  auto* server = static_cast<WebServer*>(cbdata);
  auto* c = static_cast<Connection*>(mg_get_user_connection_data(conn));
  const int opcode = bits & 0x0f;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  if (c && opcode == MG_WEBSOCKET_OPCODE_TEXT) server->hub().OnText(c->client, std::string(data, len));
  // (Binary frames from clients: the console advertises no clientPublish or services: ignored.)
  return 1;
}

void OnWsClose(const mg_connection* conn, void* cbdata) {
  auto* server = static_cast<WebServer*>(cbdata);
  auto* c = static_cast<Connection*>(mg_get_user_connection_data(conn));
  if (!c) return;
  server->hub().Disconnect(c->client);
  spdlog::info("client {} disconnected", c->client);
  delete c;
}

}  // namespace

WebServer::WebServer(Hub& hub, const std::string& host, int port, std::map<std::string, WebFile> files)
    : hub_(hub), files_(std::move(files)) {
  if (host != "127.0.0.1") {
    throw std::invalid_argument("console host '" + host + "': only 127.0.0.1 (loopback) is allowed");
  }
  if (port < 0 || port > 65535) throw std::invalid_argument("console port " + std::to_string(port) + ": 0..65535");
  std::call_once(g_init, [] { mg_init_library(0); });
  const std::string listen = host + ":" + std::to_string(port);
  const char* options[] = {"listening_ports", listen.c_str(), "num_threads", "24", "enable_websocket_ping_pong", "yes",
                           "websocket_timeout_ms", "30000", "request_timeout_ms", "10000", nullptr};
  mg_callbacks cb{};
  cb.log_message = [](const mg_connection*, const char* message) {
    spdlog::warn("web server: {}", message);
    return 1;
  };
  ctx_ = mg_start(&cb, this, options);
  if (!ctx_) {
    throw std::runtime_error("the console cannot listen on " + listen + " (port in use? choose another with --console PORT)");
  }
  mg_set_request_handler(ctx_, "/", OnHttp, this);
  mg_set_websocket_handler_with_subprotocols(ctx_, "/", &g_subprotocols, OnWsConnect, OnWsReady, OnWsData, OnWsClose, this);
  mg_server_port ports[4];
  const int n = mg_get_server_ports(ctx_, 4, ports);
  port_ = n > 0 ? ports[0].port : port;
}

WebServer::~WebServer() {
  if (ctx_) mg_stop(ctx_);
}

bool WebServer::OriginAllowed(const std::string& origin) const {
  if (origin.empty()) return true;
  const std::string p = ":" + std::to_string(port_);
  return origin == "http://127.0.0.1" + p || origin == "http://localhost" + p;
}

const WebFile* WebServer::File(const std::string& uri) const {
  auto it = files_.find(uri == "/" ? "/index.html" : uri);
  return it == files_.end() ? nullptr : &it->second;
}

}  // namespace satsim::console
