// The console's HTTP and WebSocket server on one port, loopback only (civetweb, Debian's libcivetweb:
// HTTP and WebSocket with subprotocol negotiation in one small C library, a thread per connection; see
// docs/console.md for why it and not Boost.Beast, websocketpp or libwebsockets).
//   GET /, /console.js, ...      the page's files (compiled in) and Debian's Chart.js
//   WebSocket on /               subprotocol foxglove.websocket.v1 (any origin: read-only) or
//                                satsim.console.v1 (the page: only from the console's own origin, since it
//                                can uplink; a page of another site in the same browser is refused)
#pragma once

#include <map>
#include <stdexcept>
#include <string>

#include "satsim/console/hub.h"

struct mg_context;

namespace satsim::console {

struct WebFile {
  std::string content_type;
  std::string body;
};

// One server-to-client WebSocket frame (RFC 6455 5.2: FIN, text or binary opcode, 7-, 16- or 64-bit
// length in network order, unmasked), appended to `out`.
void AppendWebSocketFrame(std::string& out, bool binary, const std::string& payload);

class WebServer {
 public:
  // port 0: any free port (port() tells). std::runtime_error naming the address when it cannot listen
  // (in use, say). `host` must be 127.0.0.1 (std::invalid_argument otherwise).
  WebServer(Hub& hub, const std::string& host, int port, std::map<std::string, WebFile> files);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;
  int port() const { return port_; }
  // Whether an Origin header may open a page connection ("" = no header: not a browser).
  bool OriginAllowed(const std::string& origin) const;

  // (civetweb's callbacks)
  Hub& hub() { return hub_; }
  const WebFile* File(const std::string& uri) const;

 private:
  Hub& hub_;
  std::map<std::string, WebFile> files_;
  mg_context* ctx_ = nullptr;
  int port_ = 0;
};

}  // namespace satsim::console
