// The emulated GNSS node (docs/hardware.md: its topics, rate, units and frames). With `nmea:` it also speaks
// as a real receiver does: each fix as NMEA 0183 sentences (devices/nmea.h) on a serial line or on a
// pseudo-terminal it creates, for a gnss_nmea_bridge or any NMEA reader on the other end.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "device_node.h"
#include "device_kinds.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/epoch.h"
#include "satsim/devices/gnss.h"
#include "satsim/devices/nmea.h"
#include "satsim/devices/serial_port.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

class GnssNode final : public DeviceNode {
 public:
  GnssNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc), paced_(sc.mode == TimeMode::kPaced) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 1.0);
    AsksFixedInterval();   // (Step returns t + period_ns_, or kNever at every step: docs/runtime.md "Completion implied by the data")
    c_.rate_hz = 1e9 / period_ns_;
    c_.position_sigma = r.Number("position_sigma_m", 0.0, 1e5, 0.0);
    c_.velocity_sigma = r.Number("velocity_sigma_mps", 0.0, 1e3, 0.0);
    c_.attitude_sigma = r.Number("attitude_sigma_arcsec", 0.0, 1e6, 0.0) * kDeg / 3600.0;
    c_.failure_position_bias_E = r.Vector3("failure_position_bias_m", -1e7, 1e7, Vector3d::Zero());
    c_.failure_noise_factor = r.Number("failure_noise_factor", 1.0, 1e6, 10.0);
    c_.seed = static_cast<uint64_t>(r.Integer("seed", 0, INT64_MAX, 1));
    if (r.Has("outages")) {
      for (ConfigReader& o : r.Sequence("outages")) {
        devices::GnssOutage g{o.Number("start_s", 0, 1e10), o.Number("end_s", 0, 1e10)};
        if (!(g.end_s > g.start_s)) o.Fail("end_s", "must be later than start_s");
        o.Finish();
        c_.outages.push_back(g);
      }
    }
    schedule_ = ReadFailureSchedule(r, &c_.health);
    device_id_ = static_cast<uint16_t>(r.Integer("device_id", 0, 65535, 0));
    // every_step: a fix at every step of the run (whatever its length) instead of at rate_hz.
    every_step_ = r.Bool("every_step", false);
    if (every_step_ && r.Has("rate_hz")) r.Fail("rate_hz", "and every_step both given: give one");
    if (every_step_) RunEveryStep();
    if (r.Has("nmea")) {
      ConfigReader n = r.Child("nmea");
      nmea_pty_ = n.String("pty", "");
      nmea_tty_ = n.String("tty", "");
      if (nmea_pty_.empty() == nmea_tty_.empty()) n.Fail("pty", "or tty: give exactly one (the line the sentences go to)");
      try {
        nmea_serial_ = devices::ParseFraming(n.String("framing", "8N1"), static_cast<int>(n.Integer("baud", 50, 4000000, 115200)));
      } catch (const std::invalid_argument& e) {
        n.Fail("framing", e.what());
      }
      nmea_satellites_ = static_cast<int>(n.Integer("satellites", 0, 99, 12));
      nmea_dop_ = n.Number("dop", 0.1, 99.0, 1.0);
      n.Finish();
      epoch_unix_ns_ = astro::Epoch::FromIsoUtc(sc.epoch_utc).UnixTimeNs();
    }
    r.Finish();
    model_ = std::make_unique<devices::GnssReceiver>(c_);
    truth_ = &DeclareInput<msg::PlantTruth>(GnssPorts(), "truth");
    env_ = &DeclareInput<msg::Environment>(GnssPorts(), "environment");
    out_ = &DeclareOutput<msg::GnssMeasurement>(GnssPorts(), "meas");
  }

  void Initialize(const InitContext&) override {
    if (!nmea_tty_.empty()) {
      nmea_line_ = devices::SerialPort::Open(nmea_tty_, nmea_serial_);
    } else if (!nmea_pty_.empty()) {
      devices::PtyPair pty = devices::OpenPtyPair();
      std::error_code ec;
      std::filesystem::remove(nmea_pty_, ec);
      std::filesystem::create_symlink(pty.terminal_path, nmea_pty_, ec);
      if (ec) throw std::runtime_error("cannot make " + nmea_pty_ + " a link to " + pty.terminal_path + ": " + ec.message());
      nmea_line_ = std::move(pty.controller);
      nmea_terminal_fd_ = pty.terminal_fd;   // (held open: the receiver talks whether anyone listens)
      nmea_tty_ = nmea_pty_;
    }
    if (nmea_line_.is_open()) spdlog::info("{}: NMEA 0183 sentences on {}", name(), nmea_tty_);
  }

  ~GnssNode() override {
    if (nmea_terminal_fd_ >= 0) ::close(nmea_terminal_fd_);
    if (!nmea_pty_.empty()) {
      std::error_code ec;
      std::filesystem::remove(nmea_pty_, ec);
    }
  }

  int64_t Step(const StepContext& ctx) override {
    ApplyFailures(ctx, [&](devices::Health h) { return model_->SetHealth(h); });
    const msg::PlantTruth* t = truth_->latest();
    const msg::Environment* e = env_->latest();
    if (paced_) {
      // Paced (docs/runtime.md): the newest truth that has come, measured at its own time; none yet or nothing
      // new since the last fix: nothing to say at this step.
      if (!t || !e || t->header().sim_time_ns() != e->header().sim_time_ns() || t->header().sim_time_ns() <= last_fix_ns_) {
        ++paced_skipped_;
        return ctx.t_ns + period_ns_;
      }
      last_fix_ns_ = t->header().sim_time_ns();
    } else if (!t || !e || t->header().sim_time_ns() != ctx.t_ns || e->header().sim_time_ns() != ctx.t_ns) {
      throw std::runtime_error("no plant truth and environment for this step");
    }
    const int64_t fix_ns = t->header().sim_time_ns();
    const auto truth = devices::GnssTruth::FromInertial(
        Vector3d(t->p_NB_N().data()), Vector3d(t->v_NB_N().data()),
        Eigen::Quaterniond(t->q_NB()[0], t->q_NB()[1], t->q_NB()[2], t->q_NB()[3]), e->gmst(),
        constants::kIers2010_EarthRate);
    const devices::GnssFix f = model_->Measure(fix_ns * 1e-9, truth);
    msg::GnssMeasurement m;
    m.device_id(device_id_);
    for (int i = 0; i < 3; ++i) {
      m.p_EB_E()[i] = f.p_EB_E[i];
      m.v_EB_E()[i] = f.v_EB_E[i];
    }
    m.q_EB() = {f.q_EB.w(), f.q_EB.x(), f.q_EB.y(), f.q_EB.z()};
    m.fix_time_ns(fix_ns);
    m.valid(f.valid);
    m.health(HealthToMsg(model_->health()));
    out_->Write(m);
    if (nmea_line_.is_open()) WriteNmea(fix_ns, f);
    ++fixes_;
    if (!f.valid) ++invalid_;
    return every_step_ ? kNever : ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    FinalizeCommon(m);
    m["gnss_fixes"] = fixes_;
    m["gnss_invalid_fixes"] = invalid_;
    if (paced_) m["gnss_paced_steps_without_new_truth"] = paced_skipped_;
    if (!nmea_tty_.empty()) {
      m["gnss_nmea_sentences"] = nmea_sentences_;
      m["gnss_nmea_dropped_epochs"] = nmea_dropped_;
    }
  }

 private:
  // The fix as a receiver's sentences, written at once without waiting (the lockstep loop must not wait for a
  // line): when the line is full the rest of the epoch is dropped and counted, as a real receiver's output
  // would be lost, and a reader resynchronises at the next sentence. The run goes on.
  void WriteNmea(int64_t t_ns, const devices::GnssFix& f) {
    devices::nmea::Fix n;
    n.unix_ns = epoch_unix_ns_ + t_ns;
    n.p_EB_E = f.p_EB_E;
    n.v_EB_E = f.v_EB_E;
    n.q_EB = f.q_EB;
    n.valid = f.valid;
    n.satellites = f.valid ? nmea_satellites_ : 0;
    n.pdop = n.hdop = n.vdop = nmea_dop_;
    std::string epoch;
    const std::vector<std::string> sentences = devices::nmea::EncodeEpoch(n);
    for (const std::string& s : sentences) epoch += s;
    try {
      nmea_line_.WriteAll(reinterpret_cast<const uint8_t*>(epoch.data()), epoch.size(), 0);
      nmea_sentences_ += sentences.size();
    } catch (const std::runtime_error& e) {
      if (nmea_dropped_++ == 0) spdlog::warn("{}: NMEA epochs dropped from now on when the line is full: {}", name(), e.what());
    }
  }

  devices::GnssConfig c_;
  std::string nmea_pty_, nmea_tty_;
  devices::SerialSettings nmea_serial_;
  devices::SerialPort nmea_line_;
  int nmea_terminal_fd_ = -1;
  int nmea_satellites_ = 12;
  double nmea_dop_ = 1.0;
  int64_t epoch_unix_ns_ = 0;
  uint64_t nmea_sentences_ = 0, nmea_dropped_ = 0;
  std::unique_ptr<devices::GnssReceiver> model_;
  int64_t period_ns_;
  bool every_step_ = false;
  uint16_t device_id_ = 0;
  uint64_t fixes_ = 0, invalid_ = 0;
  bool paced_ = false;
  int64_t last_fix_ns_ = INT64_MIN;   // paced: the truth time of the last fix
  uint64_t paced_skipped_ = 0;
  Input<msg::PlantTruth>* truth_;
  Input<msg::Environment>* env_;
  Output<msg::GnssMeasurement>* out_;
};

}  // namespace

const runtime::PortTable& GnssPorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::InPort<msg::Environment>("environment", topics::kEnvironment),
      runtime::OutPort<msg::GnssMeasurement>("meas", topics::kGnssMeas, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeGnssNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<GnssNode>(s, sc); }

}  // namespace satsim::nodes
