// The console's core (docs/console.md), free of sockets and of DDS: the channels (one per topic), the
// connected clients and what each has subscribed to, and the page's state. A source (the live run's taps or
// topics, or a recording played back) hands every sample to Publish(); each client gets its frames through
// its own bounded queue, so a slow client loses frames (counted) and never slows the source.
//
// Two kinds of client on the same port, told apart by the WebSocket subprotocol they asked for:
//   foxglove.websocket.v1  the Foxglove protocol (foxglove.h): every sample of the channels it subscribed to,
//                          as CDR, stamped with its UTC time (the scenario's epoch + sim time) in ns
//   satsim.console.v1      the console's own page: JSON, the newest decoded sample of each (topic, spacecraft)
//                          at most every page period, every sample of the event topics (telecommands, ACKs,
//                          failures, plans, orbit events, contacts) and the derived figures
#pragma once

#include <nlohmann/json.hpp>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idl_schema.h"
#include "satsim/console/foxglove.h"

namespace satsim::console {

inline constexpr const char* kPageSubprotocol = "satsim.console.v1";

// One connection's outgoing frames, written by a thread of its own. A frame that would take the queue past
// its byte limit is dropped (counted), unless it is a control frame (serverInfo, advertise, status: small).
// The thread hands over what has queued since its last write, in order, as one batch (up to 256 KiB): one
// system call for many small frames, for the console and for the client.
class ClientQueue {
 public:
  using Frame = std::pair<bool, std::string>;   // (binary, payload)
  // write: sends the frames in order; false when the connection is gone (the queue then drops everything).
  using WriteFn = std::function<bool(const std::vector<Frame>& frames)>;
  ClientQueue(WriteFn write, size_t max_bytes);
  ~ClientQueue();
  ClientQueue(const ClientQueue&) = delete;
  ClientQueue& operator=(const ClientQueue&) = delete;
  // Whether the frame was queued.
  bool Push(bool binary, std::string frame, bool control = false);
  // Stops the thread (what is still queued is dropped, uncounted). Idempotent.
  void Close();
  uint64_t dropped() const;
  uint64_t sent() const;

 private:
  void Run();
  WriteFn write_;
  size_t max_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Frame> frames_;
  size_t bytes_ = 0;
  uint64_t dropped_ = 0, sent_ = 0;
  bool closed_ = false, gone_ = false;
  std::thread thread_;
};

struct HubOptions {
  std::string server_name = "satsim-console";
  int64_t epoch_unix_ns = 0;           // the scenario's epoch as UTC ns since 1970 (message timestamps)
  size_t client_queue_bytes = 16u << 20;
  std::set<std::string> event_topics;  // every sample goes to the pages (rare topics)
  size_t event_history = 1000;         // the newest events a page gets when it connects
  nlohmann::json page_hello;           // what a page gets first (scenario, spacecraft, figures, mode, ...)
};

class Hub {
 public:
  Hub(const recorder::IdlSchema& schema, HubOptions options);
  ~Hub();

  // A channel for a topic (the same id for the same topic); new ones are advertised to connected clients.
  // Unknown type: IdlError.
  uint32_t AddChannel(const std::string& topic, const std::string& type_name);
  std::vector<Channel> Channels() const;
  // A sample as on the wire (encapsulation + payload). Any thread.
  void Publish(uint32_t channel, int64_t sim_time_ns, const uint8_t* cdr, size_t size);
  // Values the console derives itself (the scenario's figures), for the pages: `name` is a pseudo-topic.
  void PublishDerived(const std::string& name, uint16_t spacecraft_id, int64_t sim_time_ns,
                      const std::map<std::string, double>& values);
  // The source's sim time (Time frames, the pages' clock); `extra` goes into the pages' status.
  void SetTime(int64_t sim_time_ns, uint64_t step);
  void SetStatusExtra(const nlohmann::json& extra);
  // A message to every page (a playback state, an uplink's answer).
  void SendToPages(const nlohmann::json& message, bool control = true);

  // Connections (from the web server's threads). Returns the client's id.
  int Connect(const std::string& subprotocol, ClientQueue::WriteFn write);
  void OnText(int client, const std::string& text);
  void Disconnect(int client);
  // Requests from pages (op other than the console's own), handed to the application with the client's id.
  void SetPageRequestHandler(std::function<void(int client, const nlohmann::json&)> handler);
  void SendTo(int client, const nlohmann::json& message);

  // Every page period (the caller's thread): the newest sample of each changed (topic, spacecraft), decoded,
  // and the status (sim time, real-time factor, drops); Time frames to Foxglove clients.
  void FlushPages();

  // The newest sample of a topic from one spacecraft, decoded to its numeric columns; false if none.
  bool LatestValues(const std::string& topic, uint16_t spacecraft_id, std::map<std::string, double>* out) const;
  // The largest value of a numeric column over every sample of an event topic so far (0 if none).
  double MaxEventValue(const std::string& topic, const std::string& column) const;
  // The spacecraft ids seen on a topic.
  std::set<uint16_t> SpacecraftSeen(const std::string& topic) const;
  // Forgets the newest samples and the events (a recording's seek: what comes next replaces them) and tells
  // the pages to clear theirs.
  void ResetPageState(double t_s);

  struct Stats {
    uint64_t published = 0, foxglove_frames = 0, dropped = 0, clients = 0, decode_errors = 0;
  };
  Stats stats() const;

 private:
  struct Client;
  struct Latest {
    int64_t sim_time_ns = 0;
    std::vector<uint8_t> cdr;
    bool dirty = false;
  };
  nlohmann::json DecodeItem(const Channel& c, uint16_t sc, int64_t t_ns, const uint8_t* cdr, size_t size);
  uint64_t Stamp(int64_t sim_time_ns) const;

  const recorder::IdlSchema& schema_;
  HubOptions options_;
  mutable std::mutex mutex_;
  std::vector<Channel> channels_;
  std::vector<std::string> type_names_;
  std::map<std::string, uint32_t> channel_of_topic_;
  std::map<int, std::unique_ptr<Client>> clients_;
  int next_client_ = 1;
  std::map<std::pair<uint32_t, uint16_t>, Latest> latest_;
  std::map<std::pair<std::string, uint16_t>, nlohmann::json> derived_;   // pseudo-topic -> newest item
  std::set<std::pair<std::string, uint16_t>> derived_dirty_;
  std::deque<nlohmann::json> events_;
  std::map<std::pair<std::string, std::string>, double> event_max_;   // (topic, column) -> largest value
  std::function<void(int, const nlohmann::json&)> page_handler_;
  int64_t sim_time_ns_ = 0;
  uint64_t step_ = 0;
  nlohmann::json status_extra_ = nlohmann::json::object();
  // Real-time factor: sim time against wall time over the last flushes.
  std::deque<std::pair<double, int64_t>> rtf_window_;
  Stats stats_;
};

}  // namespace satsim::console
