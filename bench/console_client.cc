// satsim-bench-console-client: a lean Foxglove WebSocket client for bench/console_overhead.sh. It subscribes
// to every advertised channel and counts the Message Data frames until the console closes the connection (or
// --seconds), reading the socket in 256 KiB gulps: what a client costs the machine at its least, so that the
// benchmark measures the console, not a client's decoding (tests/console/console_client.py decodes; a
// browser's Foxglove would cost whatever it costs, on whatever machine it runs).
//   satsim-bench-console-client PORT [--seconds S] [--stall-s X]
// Loopback only (127.0.0.1). Prints "N message frames, B bytes".
#include <CLI/CLI.hpp>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

namespace {

bool SendAll(int fd, const std::string& s) {
  size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return false;
    off += static_cast<size_t>(n);
  }
  return true;
}

// A client's text frame: masked, as RFC 6455 requires of clients (the mask need not be secret here).
std::string ClientTextFrame(const std::string& text) {
  std::string f;
  f.push_back(static_cast<char>(0x81));
  const uint8_t mask[4] = {0x12, 0x34, 0x56, 0x78};
  if (text.size() < 126) {
    f.push_back(static_cast<char>(0x80 | text.size()));
  } else if (text.size() <= 0xffff) {
    f.push_back(static_cast<char>(0x80 | 126));
    f.push_back(static_cast<char>(text.size() >> 8));
    f.push_back(static_cast<char>(text.size() & 0xff));
  } else {
    f.push_back(static_cast<char>(0x80 | 127));
    for (int i = 7; i >= 0; --i) f.push_back(static_cast<char>((static_cast<uint64_t>(text.size()) >> (8 * i)) & 0xff));
  }
  f.append(reinterpret_cast<const char*>(mask), 4);
  for (size_t i = 0; i < text.size(); ++i) f.push_back(static_cast<char>(text[i] ^ mask[i % 4]));
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"satsim-bench-console-client: subscribe to every channel of a console and count frames"};
  int port = 0;
  double seconds = 600, stall_s = 0;
  app.add_option("port", port, "the console's port on 127.0.0.1")->required()->check(CLI::Range(1, 65535));
  app.add_option("--seconds", seconds, "stop after this long");
  app.add_option("--stall-s", stall_s, "read nothing for this long after subscribing (a slow client)");
  CLI11_PARSE(app, argc, argv);
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    std::fprintf(stderr, "cannot connect to 127.0.0.1:%d: %s\n", port, std::strerror(errno));
    return 1;
  }
  SendAll(fd, "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                  "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                  "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n");
  std::string buf;
  std::vector<char> chunk(256 << 10);
  const auto read_more = [&]() {
    const ssize_t n = recv(fd, chunk.data(), chunk.size(), 0);
    if (n <= 0) return false;
    buf.append(chunk.data(), static_cast<size_t>(n));
    return true;
  };
  while (buf.find("\r\n\r\n") == std::string::npos) {
    if (!read_more()) return std::fprintf(stderr, "no handshake answer\n"), 1;
  }
  if (buf.rfind("HTTP/1.1 101", 0) != 0) return std::fprintf(stderr, "handshake refused: %s\n", buf.c_str()), 1;
  buf.erase(0, buf.find("\r\n\r\n") + 4);
  uint64_t frames = 0, bytes = 0;
  bool subscribed = false;
  const auto start = std::chrono::steady_clock::now();
  size_t pos = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds) {
    // Every complete frame in the buffer.
    while (true) {
      if (buf.size() - pos < 2) break;
      const auto* p = reinterpret_cast<const uint8_t*>(buf.data() + pos);
      uint64_t len = p[1] & 0x7f;
      size_t head = 2;
      if (len == 126) {
        if (buf.size() - pos < 4) break;
        len = (uint64_t{p[2]} << 8) | p[3];
        head = 4;
      } else if (len == 127) {
        if (buf.size() - pos < 10) break;
        len = 0;
        for (int i = 0; i < 8; ++i) len = (len << 8) | p[2 + i];
        head = 10;
      }
      if (buf.size() - pos < head + len) break;
      const int opcode = p[0] & 0x0f;
      if (opcode == 0x8) {
        std::printf("the console closed the connection\n%llu message frames, %llu bytes\n",
                    static_cast<unsigned long long>(frames), static_cast<unsigned long long>(bytes));
        return 0;
      }
      if (opcode == 0x2 && len > 0 && p[head] == 0x01) {
        ++frames;
        bytes += len;
      } else if (opcode == 0x1 && !subscribed) {
        const auto j = nlohmann::json::parse(buf.substr(pos + head, len), nullptr, false);
        if (j.is_object() && j.value("op", "") == "advertise") {
          nlohmann::json subs = nlohmann::json::array();
          for (const auto& c : j["channels"]) subs.push_back({{"id", c["id"]}, {"channelId", c["id"]}});
          SendAll(fd, ClientTextFrame(nlohmann::json{{"op", "subscribe"}, {"subscriptions", subs}}.dump()));
          subscribed = true;
          if (stall_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(stall_s));
        }
      }
      pos += head + len;
    }
    buf.erase(0, pos);
    pos = 0;
    if (!read_more()) break;
  }
  std::printf("%llu message frames, %llu bytes\n", static_cast<unsigned long long>(frames),
              static_cast<unsigned long long>(bytes));
  return 0;
}
