#include "satsim/console/hub.h"

#include <chrono>
#include <algorithm>
#include <cstdlib>

namespace satsim::console {

using nlohmann::json;

// ------------------------------------------------------------------------------------------ ClientQueue
ClientQueue::ClientQueue(WriteFn write, size_t max_bytes) : write_(std::move(write)), max_bytes_(max_bytes) {
  thread_ = std::thread([this] { Run(); });
}

ClientQueue::~ClientQueue() { Close(); }

bool ClientQueue::Push(bool binary, std::string frame, bool control) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_ || gone_) return false;
  if (!control && bytes_ + frame.size() > max_bytes_) {
    ++dropped_;
    return false;
  }
  bytes_ += frame.size();
  frames_.emplace_back(binary, std::move(frame));
  cv_.notify_one();
  return true;
}

void ClientQueue::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    cv_.notify_one();
  }
  if (thread_.joinable()) thread_.join();
}

uint64_t ClientQueue::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

uint64_t ClientQueue::sent() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_;
}

void ClientQueue::Run() {
  constexpr size_t kBatchBytes = 256u << 10;
  std::vector<Frame> batch;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    cv_.wait(lock, [this] { return closed_ || !frames_.empty(); });
    if (closed_) return;
    batch.clear();
    size_t batch_bytes = 0;
    while (!frames_.empty() && (batch.empty() || batch_bytes + frames_.front().second.size() <= kBatchBytes)) {
      batch_bytes += frames_.front().second.size();
      batch.push_back(std::move(frames_.front()));
      frames_.pop_front();
    }
    lock.unlock();
    const bool ok = write_(batch);   // (may block on a slow client: only this thread)
    lock.lock();
    bytes_ -= batch_bytes;
    if (!ok) {
      gone_ = true;
      frames_.clear();
      bytes_ = 0;
      cv_.wait(lock, [this] { return closed_; });
      return;
    }
    sent_ += batch.size();
  }
}

// ------------------------------------------------------------------------------------------ Hub
struct Hub::Client {
  bool foxglove = false;
  std::unique_ptr<ClientQueue> queue;
  std::map<uint32_t, uint32_t> subscription_of_channel;   // channel id -> subscription id
  std::map<uint32_t, uint32_t> channel_of_subscription;
};

namespace {
double WallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// The key every satsim type starts with (docs/icd.md): spacecraft_id, the first 2 bytes after the header.
uint16_t SpacecraftOf(const uint8_t* cdr, size_t size) {
  if (size < 6) return 0;
  return cdr[1] == 1 ? static_cast<uint16_t>(cdr[4] | cdr[5] << 8) : static_cast<uint16_t>(cdr[4] << 8 | cdr[5]);
}
// A decoded value as the page reads it: a number when the text is one, else the text (enum names, strings).
json ValueOf(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  char* end = nullptr;
  const double d = std::strtod(text.c_str(), &end);
  if (!text.empty() && end && *end == '\0') return d;
  return text;
}
}  // namespace

Hub::Hub(const recorder::IdlSchema& schema, HubOptions options) : schema_(schema), options_(std::move(options)) {}

Hub::~Hub() {
  std::map<int, std::unique_ptr<Client>> clients;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    clients.swap(clients_);
  }
  for (auto& [id, c] : clients) c->queue->Close();
}

uint32_t Hub::AddChannel(const std::string& topic, const std::string& type_name) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = channel_of_topic_.find(topic); it != channel_of_topic_.end()) return it->second;
  Channel c;
  c.id = static_cast<uint32_t>(channels_.size() + 1);
  c.topic = topic;
  c.schema_name = schema_.ScopedName(type_name);
  c.schema = schema_.SelfContainedIdl(type_name);
  channels_.push_back(c);
  type_names_.push_back(type_name);
  channel_of_topic_[topic] = c.id;
  const std::string adv = AdvertiseJson({c});
  for (auto& [id, cl] : clients_) {
    if (cl->foxglove) cl->queue->Push(false, adv, true);
  }
  return c.id;
}

std::vector<Channel> Hub::Channels() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return channels_;
}

uint64_t Hub::Stamp(int64_t sim_time_ns) const {
  const int64_t t = options_.epoch_unix_ns + sim_time_ns;
  return t < 0 ? 0 : static_cast<uint64_t>(t);
}

json Hub::DecodeItem(const Channel& c, uint16_t sc, int64_t t_ns, const uint8_t* cdr, size_t size) {
  json v = json::object();
  try {
    for (const auto& f : schema_.Decode(type_names_[c.id - 1], cdr, size)) v[f.column] = ValueOf(f.text);
  } catch (const recorder::IdlError& e) {
    ++stats_.decode_errors;
    v["decode_error"] = e.what();
  }
  return json{{"topic", c.topic}, {"sc", sc}, {"t", t_ns * 1e-9}, {"v", std::move(v)}};
}

void Hub::Publish(uint32_t channel, int64_t sim_time_ns, const uint8_t* cdr, size_t size) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (channel == 0 || channel > channels_.size()) return;
  ++stats_.published;
  const Channel& c = channels_[channel - 1];
  const uint16_t sc = SpacecraftOf(cdr, size);
  bool any_page = false;
  for (auto& [id, cl] : clients_) {
    if (!cl->foxglove) {
      any_page = true;
      continue;
    }
    const auto sub = cl->subscription_of_channel.find(channel);
    if (sub == cl->subscription_of_channel.end()) continue;
    if (cl->queue->Push(true, MessageDataFrame(sub->second, Stamp(sim_time_ns), cdr, size))) ++stats_.foxglove_frames;
  }
  if (options_.event_topics.count(c.topic)) {
    json item = DecodeItem(c, sc, sim_time_ns, cdr, size);
    for (auto it = item["v"].begin(); it != item["v"].end(); ++it) {
      if (!it.value().is_number()) continue;
      double& m = event_max_[{c.topic, it.key()}];
      m = std::max(m, it.value().get<double>());
    }
    events_.push_back(item);
    while (events_.size() > options_.event_history) events_.pop_front();
    if (any_page) {
      const std::string msg = json{{"op", "events"}, {"items", json::array({item})}}.dump();
      for (auto& [id, cl] : clients_) {
        if (!cl->foxglove) cl->queue->Push(false, msg, true);
      }
    }
  }
  Latest& l = latest_[{channel, sc}];
  l.sim_time_ns = sim_time_ns;
  l.cdr.assign(cdr, cdr + size);
  l.dirty = true;
}

void Hub::PublishDerived(const std::string& name, uint16_t spacecraft_id, int64_t sim_time_ns,
                         const std::map<std::string, double>& values) {
  std::lock_guard<std::mutex> lock(mutex_);
  json v = json::object();
  for (const auto& [k, x] : values) v[k] = x;
  derived_[{name, spacecraft_id}] = {{"topic", name}, {"sc", spacecraft_id}, {"t", sim_time_ns * 1e-9}, {"v", v}};
  derived_dirty_.insert({name, spacecraft_id});
}

void Hub::SetTime(int64_t sim_time_ns, uint64_t step) {
  std::lock_guard<std::mutex> lock(mutex_);
  sim_time_ns_ = sim_time_ns;
  step_ = step;
}

void Hub::SetStatusExtra(const json& extra) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_extra_ = extra;
}

void Hub::SendToPages(const json& message, bool control) {
  const std::string text = message.dump();
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [id, cl] : clients_) {
    if (!cl->foxglove) cl->queue->Push(false, text, control);
  }
}

void Hub::SendTo(int client, const json& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = clients_.find(client);
  if (it != clients_.end()) it->second->queue->Push(false, message.dump(), true);
}

int Hub::Connect(const std::string& subprotocol, ClientQueue::WriteFn write) {
  auto c = std::make_unique<Client>();
  c->foxglove = subprotocol == kFoxgloveSubprotocol;
  c->queue = std::make_unique<ClientQueue>(std::move(write), options_.client_queue_bytes);
  std::lock_guard<std::mutex> lock(mutex_);
  const int id = next_client_++;
  if (c->foxglove) {
    std::map<std::string, std::string> meta;
    for (auto it = options_.page_hello.begin(); it != options_.page_hello.end(); ++it) {
      if (it.value().is_string()) meta[it.key()] = it.value().get<std::string>();
    }
    c->queue->Push(false, ServerInfoJson(options_.server_name, {"time"}, meta, std::to_string(options_.epoch_unix_ns)), true);
    c->queue->Push(false, AdvertiseJson(channels_), true);
  } else {
    json hello = options_.page_hello;
    hello["op"] = "hello";
    json topics = json::array();
    for (size_t i = 0; i < channels_.size(); ++i) topics.push_back({{"topic", channels_[i].topic}, {"type", type_names_[i]}});
    hello["topics"] = topics;
    c->queue->Push(false, hello.dump(), true);
    // What has happened so far: the events, the newest sample of everything, the figures.
    json items = json::array();
    for (const auto& e : events_) items.push_back(e);
    if (!items.empty()) c->queue->Push(false, json{{"op", "events"}, {"items", items}}.dump(), true);
    json latest = json::array();
    for (const auto& [key, l] : latest_) {
      latest.push_back(DecodeItem(channels_[key.first - 1], key.second, l.sim_time_ns, l.cdr.data(), l.cdr.size()));
    }
    for (const auto& [key, item] : derived_) latest.push_back(item);
    if (!latest.empty()) c->queue->Push(false, json{{"op", "samples"}, {"items", latest}}.dump(), true);
  }
  clients_[id] = std::move(c);
  return id;
}

void Hub::OnText(int client, const std::string& text) {
  std::unique_lock<std::mutex> lock(mutex_);
  auto it = clients_.find(client);
  if (it == clients_.end()) return;
  Client& c = *it->second;
  if (!c.foxglove) {
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      c.queue->Push(false, json{{"op", "error"}, {"message", "a page request must be a JSON object with a string \"op\""}}.dump(), true);
      return;
    }
    auto handler = page_handler_;
    lock.unlock();
    if (handler) handler(client, j);
    return;
  }
  try {
    const ClientRequest r = ParseClientRequest(text);
    if (r.op == ClientRequest::kSubscribe) {
      for (const auto& [sub, channel] : r.subscriptions) {
        if (channel == 0 || channel > channels_.size()) {
          c.queue->Push(false, StatusJson(1, "subscribe: channel " + std::to_string(channel) + " is not advertised"), true);
        } else if (c.channel_of_subscription.count(sub)) {
          c.queue->Push(false, StatusJson(1, "subscribe: subscription id " + std::to_string(sub) + " is in use"), true);
        } else if (c.subscription_of_channel.count(channel)) {
          c.queue->Push(false, StatusJson(1, "subscribe: channel " + std::to_string(channel) + " is subscribed already"), true);
        } else {
          c.subscription_of_channel[channel] = sub;
          c.channel_of_subscription[sub] = channel;
        }
      }
    } else if (r.op == ClientRequest::kUnsubscribe) {
      for (uint32_t sub : r.subscription_ids) {
        auto s = c.channel_of_subscription.find(sub);
        if (s == c.channel_of_subscription.end()) continue;
        c.subscription_of_channel.erase(s->second);
        c.channel_of_subscription.erase(s);
      }
    } else {
      c.queue->Push(false, StatusJson(1, "op \"" + r.name + "\" is not supported by this server"), true);
    }
  } catch (const ProtocolError& e) {
    c.queue->Push(false, StatusJson(2, e.what()), true);
  }
}

void Hub::Disconnect(int client) {
  std::unique_ptr<Client> c;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = clients_.find(client);
    if (it == clients_.end()) return;
    stats_.dropped += it->second->queue->dropped();
    c = std::move(it->second);
    clients_.erase(it);
  }
  c->queue->Close();
}

void Hub::SetPageRequestHandler(std::function<void(int, const json&)> handler) {
  std::lock_guard<std::mutex> lock(mutex_);
  page_handler_ = std::move(handler);
}

void Hub::FlushPages() {
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = WallNow();
  rtf_window_.emplace_back(now, sim_time_ns_);
  while (rtf_window_.size() > 2 && now - rtf_window_.front().first > 2.0) rtf_window_.pop_front();
  double rtf = 0;
  if (rtf_window_.size() >= 2 && now > rtf_window_.front().first) {
    rtf = (sim_time_ns_ - rtf_window_.front().second) * 1e-9 / (now - rtf_window_.front().first);
  }
  bool any_page = false;
  uint64_t dropped = stats_.dropped;
  for (auto& [id, cl] : clients_) {
    any_page |= !cl->foxglove;
    dropped += cl->queue->dropped();
    if (cl->foxglove) cl->queue->Push(true, TimeFrame(Stamp(sim_time_ns_)));
  }
  if (!any_page) return;
  json items = json::array();
  for (auto& [key, l] : latest_) {
    if (!l.dirty) continue;
    l.dirty = false;
    items.push_back(DecodeItem(channels_[key.first - 1], key.second, l.sim_time_ns, l.cdr.data(), l.cdr.size()));
  }
  for (const auto& key : derived_dirty_) items.push_back(derived_[key]);
  derived_dirty_.clear();
  json status = status_extra_;
  status["op"] = "status";
  status["sim_time_s"] = sim_time_ns_ * 1e-9;
  status["utc_ns"] = Stamp(sim_time_ns_);
  status["step"] = step_;
  status["rtf"] = rtf;
  status["dropped"] = dropped;
  status["clients"] = clients_.size();
  status["published"] = stats_.published;
  const std::string samples = items.empty() ? "" : json{{"op", "samples"}, {"items", items}}.dump();
  const std::string st = status.dump();
  for (auto& [id, cl] : clients_) {
    if (cl->foxglove) continue;
    if (!samples.empty()) cl->queue->Push(false, samples);
    cl->queue->Push(false, st);
  }
}

bool Hub::LatestValues(const std::string& topic, uint16_t sc, std::map<std::string, double>* out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto ch = channel_of_topic_.find(topic);
  if (ch == channel_of_topic_.end()) return false;
  auto it = latest_.find({ch->second, sc});
  if (it == latest_.end()) return false;
  out->clear();
  try {
    for (const auto& f : schema_.Decode(type_names_[ch->second - 1], it->second.cdr.data(), it->second.cdr.size())) {
      const json v = ValueOf(f.text);
      if (v.is_number()) (*out)[f.column] = v.get<double>();
    }
  } catch (const recorder::IdlError&) {
    return false;
  }
  return true;
}

double Hub::MaxEventValue(const std::string& topic, const std::string& column) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = event_max_.find({topic, column});
  return it == event_max_.end() ? 0 : it->second;
}

std::set<uint16_t> Hub::SpacecraftSeen(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::set<uint16_t> out;
  auto ch = channel_of_topic_.find(topic);
  if (ch == channel_of_topic_.end()) return out;
  for (auto it = latest_.lower_bound({ch->second, 0}); it != latest_.end() && it->first.first == ch->second; ++it) {
    out.insert(it->first.second);
  }
  return out;
}

void Hub::ResetPageState(double t_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  latest_.clear();
  events_.clear();
  derived_.clear();
  derived_dirty_.clear();
  rtf_window_.clear();
  const std::string msg = json{{"op", "reset"}, {"t", t_s}}.dump();
  for (auto& [id, cl] : clients_) {
    if (!cl->foxglove) cl->queue->Push(false, msg, true);
  }
}

Hub::Stats Hub::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Stats s = stats_;
  s.clients = clients_.size();
  for (const auto& [id, cl] : clients_) s.dropped += cl->queue->dropped();
  return s;
}

}  // namespace satsim::console
