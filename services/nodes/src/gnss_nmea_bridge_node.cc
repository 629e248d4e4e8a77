// A GNSS receiver from another source: a bridge to a unit that speaks NMEA 0183 on a serial line
// (devices/nmea.h: GGA, RMC, VTG, GSA, PUBX,00 for the vertical velocity, PASHR for the attitude). It opens
// the line with termios (`tty`, `baud`, `framing`), assembles each epoch's sentences into a fix and publishes
// it on the GNSS topic in E, exactly as the emulated receiver would. Lockstep: at each of its steps it waits
// up to answer_timeout_s for the fix whose UTC time is the step's (scenario epoch + sim time), skipping
// older ones; paced: it publishes the newest fix that has come, without waiting.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "device_kinds.h"
#include "satsim/astro/epoch.h"
#include "satsim/devices/nmea.h"
#include "satsim/devices/serial_port.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
namespace nmea = satsim::devices::nmea;

namespace {

class GnssNmeaBridgeNode final : public Node {
 public:
  GnssNmeaBridgeNode(const NodeSpec& spec, const Scenario& sc)
      : Node(spec.name, spec.spacecraft_id), epoch_unix_ns_(astro::Epoch::FromIsoUtc(sc.epoch_utc).UnixTimeNs()),
        paced_(sc.mode == TimeMode::kPaced) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = static_cast<int64_t>(std::llround(1e9 / r.Number("rate_hz", 1e-3, 100.0, 1.0)));
    tty_ = r.String("tty");
    const int baud = static_cast<int>(r.Integer("baud", 50, 4000000, 115200));
    try {
      serial_ = devices::ParseFraming(r.String("framing", "8N1"), baud);
    } catch (const std::invalid_argument& e) {
      r.Fail("framing", e.what());
    }
    timeout_ms_ = static_cast<int>(r.Number("answer_timeout_s", 0.01, 60.0, 2.0) * 1000);
    open_wait_ms_ = static_cast<int>(r.Number("open_wait_s", 0.0, 600.0, 10.0) * 1000);
    decoder_ = nmea::Decoder(r.Bool("require_vertical_velocity", true), r.Bool("require_attitude", true));
    device_id_ = static_cast<uint16_t>(r.Integer("device_id", 0, 65535, 0));
    r.Finish();
    out_ = &DeclareOutput<msg::GnssMeasurement>(GnssNmeaBridgePorts(), "meas");
  }

  void Initialize(const InitContext&) override {
    // A line that a pseudo-terminal or a hot-plugged adapter makes may appear a moment later.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(open_wait_ms_);
    std::error_code ec;
    while (!std::filesystem::exists(tty_, ec) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    link_ = devices::SerialPort::Open(tty_, serial_);
    spdlog::info("{}: GNSS receiver (NMEA 0183) on the serial line {} ({} baud, {}{}{})", name(), tty_, serial_.baud,
                 serial_.data_bits, serial_.parity, serial_.stop_bits);
  }

  int64_t Step(const StepContext& ctx) override {
    const int64_t due = epoch_unix_ns_ + ctx.t_ns;
    std::optional<nmea::Fix> fix;
    if (paced_) {
      Drain(0);
      while (!fixes_.empty()) fix = Take();
      if (!fix || fix->unix_ns <= last_published_) return ctx.t_ns + period_ns_;   // nothing new: nothing to say
    } else {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms_);
      while (!fix) {
        while (!fixes_.empty() && !fix) {
          nmea::Fix f = Take();
          if (f.unix_ns == due) fix = f;
          else if (f.unix_ns < due) ++stale_;
          else throw std::runtime_error("the GNSS receiver on " + tty_ + " sent a fix for " + Iso(f.unix_ns) +
                                        ", after this step's time " + Iso(due) + ": it runs ahead of the simulation");
        }
        if (fix) break;
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
          throw std::runtime_error("the GNSS receiver on " + tty_ + " sent no fix for " + Iso(due) + " within " +
                                   std::to_string(timeout_ms_) + " ms (" + std::to_string(decoder_.sentences()) +
                                   " sentences so far, " + std::to_string(decoder_.checksum_errors()) + " bad checksums" +
                                   (decoder_.last_error().empty() ? "" : "; last: " + decoder_.last_error()) + ")");
        }
        Drain(static_cast<int>(left.count()));
      }
    }
    msg::GnssMeasurement m;
    m.device_id(device_id_);
    for (int i = 0; i < 3; ++i) {
      m.p_EB_E()[i] = fix->p_EB_E[i];
      m.v_EB_E()[i] = fix->v_EB_E[i];
    }
    m.q_EB() = {fix->q_EB.w(), fix->q_EB.x(), fix->q_EB.y(), fix->q_EB.z()};
    m.fix_time_ns(fix->unix_ns - epoch_unix_ns_);
    m.valid(fix->valid);
    m.health(msg::HEALTH_NOMINAL);
    out_->Write(m);
    last_published_ = fix->unix_ns;
    ++published_;
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& metrics) override {
    metrics["nmea_fixes"] = published_;
    metrics["nmea_sentences"] = decoder_.sentences();
    metrics["nmea_checksum_errors"] = decoder_.checksum_errors();
    metrics["nmea_malformed"] = decoder_.malformed();
    metrics["nmea_stale_fixes"] = stale_;
  }

 private:
  // Reads what the line has (waiting up to timeout_ms for the first bytes) into the decoder.
  void Drain(int timeout_ms) {
    uint8_t buf[1024];
    size_t n = link_.Read(buf, sizeof buf, timeout_ms);
    while (n > 0) {
      decoder_.Feed(buf, n);
      n = link_.Read(buf, sizeof buf, 0);
    }
    while (auto f = decoder_.Next()) fixes_.push_back(*f);
  }
  nmea::Fix Take() {
    nmea::Fix f = fixes_.front();
    fixes_.erase(fixes_.begin());
    return f;
  }
  static std::string Iso(int64_t unix_ns) {
    const astro::CivilUtc c = astro::CivilFromUnixNs(unix_ns);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02lld:%02lld:%06.3fZ", c.year, c.month, c.day,
                  static_cast<long long>(c.ns_of_day / 3600000000000LL), static_cast<long long>(c.ns_of_day / 60000000000LL % 60),
                  static_cast<double>(c.ns_of_day % 60000000000LL) * 1e-9);
    return buf;
  }

  int64_t epoch_unix_ns_;
  bool paced_;
  int64_t period_ns_ = 0;
  std::string tty_;
  devices::SerialSettings serial_;
  int timeout_ms_ = 2000, open_wait_ms_ = 10000;
  uint16_t device_id_ = 0;
  devices::SerialPort link_;
  nmea::Decoder decoder_;
  std::vector<nmea::Fix> fixes_;
  int64_t last_published_ = INT64_MIN;
  uint64_t published_ = 0, stale_ = 0;
  Output<msg::GnssMeasurement>* out_;
};

}  // namespace

const runtime::PortTable& GnssNmeaBridgePorts() {
  static const runtime::PortTable table = {
      runtime::OutPort<msg::GnssMeasurement>("meas", topics::kGnssMeas),
  };
  return table;
}

std::unique_ptr<Node> MakeGnssNmeaBridgeNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<GnssNmeaBridgeNode>(spec, scenario);
}

}  // namespace satsim::nodes
