// The magnetometer from another source: a bridge to a unit that speaks the framed serial protocol of
// devices/serial_frame.h. Each period the bridge sends the unit the field to apply (a STIMULUS frame, the
// way a simulator drives a Helmholtz cage around a real magnetometer), waits for the unit's MEASUREMENT
// frame with the same sequence number, converts counts to tesla and publishes it on the magnetometer
// topic, exactly as the emulator would. The unit is on a serial line (`tty`: a path such as /dev/ttyUSB0,
// opened with termios: raw, `baud`, `framing`), or a program the bridge starts with a socket pair on its
// stdin/stdout (`hardware`). A unit that does not answer within answer_timeout_s fails the step with a
// clear error.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "device_kinds.h"
#include "satsim/devices/serial_frame.h"
#include "satsim/devices/serial_port.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
namespace serial_frame = satsim::devices::serial_frame;

namespace {

std::string ResolveNextToSelf(const std::string& exe) {
  if (exe.find('/') != std::string::npos) return exe;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto candidate = self.parent_path() / exe;
    if (std::filesystem::exists(candidate)) return candidate.string();
  }
  return exe;   // execvp searches PATH
}

class MagnetometerBridgeNode final : public Node {
 public:
  MagnetometerBridgeNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = static_cast<int64_t>(std::llround(1e9 / r.Number("rate_hz", 1e-3, 1000.0, 1.0)));
    AsksFixedInterval();   // (Step returns t + period_ns_: docs/runtime.md "Completion implied by the data")
    tty_ = r.String("tty", "");
    if (!tty_.empty()) {
      if (r.Has("hardware") || r.Has("hardware_args")) r.Fail("tty", "and hardware are exclusive: the unit is on a line or a program");
      const int baud = static_cast<int>(r.Integer("baud", 50, 4000000, 115200));
      try {
        serial_ = devices::ParseFraming(r.String("framing", "8N1"), baud);
      } catch (const std::invalid_argument& e) {
        r.Fail("framing", e.what());
      }
    } else {
      hardware_ = r.String("hardware", "satsim-fake-magnetometer");
      if (r.Has("hardware_args")) {
        for (const auto& a : r.node()["hardware_args"]) args_.push_back(a.as<std::string>());
      }
    }
    lsb_ = r.Number("lsb_nT", 1e-6, 1e6, 1.0) * 1e-9;
    timeout_ms_ = static_cast<int>(r.Number("answer_timeout_s", 0.01, 60.0, 2.0) * 1000);
    device_id_ = static_cast<uint16_t>(r.Integer("device_id", 0, 65535, 0));
    r.Finish();
    env_ = &DeclareInput<msg::Environment>(MagnetometerBridgePorts(), "environment");
    out_ = &DeclareOutput<msg::MagnetometerMeasurement>(MagnetometerBridgePorts(), "meas");
  }

  ~MagnetometerBridgeNode() override {
    link_ = devices::SerialPort();
    if (child_ > 0) {
      ::kill(child_, SIGTERM);
      ::waitpid(child_, nullptr, 0);
    }
  }

  void Initialize(const InitContext&) override {
    if (!tty_.empty()) {
      link_ = devices::SerialPort::Open(tty_, serial_);
      spdlog::info("{}: magnetometer on the serial line {} ({} baud, {}{}{})", name(), tty_, serial_.baud, serial_.data_bits,
                   serial_.parity, serial_.stop_bits);
      return;
    }
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) throw std::runtime_error("socketpair failed");
    const std::string exe = ResolveNextToSelf(hardware_);
    std::vector<std::string> argv_s = {exe};
    argv_s.insert(argv_s.end(), args_.begin(), args_.end());
    child_ = ::fork();
    if (child_ < 0) throw std::runtime_error("fork failed");
    if (child_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      ::dup2(sv[1], 0);
      ::dup2(sv[1], 1);
      std::vector<char*> argv;
      for (auto& a : argv_s) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execvp(argv[0], argv.data());
      std::fprintf(stderr, "cannot start magnetometer hardware '%s'\n", argv[0]);
      ::_exit(127);
    }
    ::close(sv[1]);
    link_ = devices::SerialPort::Adopt(sv[0], "the socket pair to " + exe);
    spdlog::info("{}: magnetometer hardware '{}' started (pid {})", name(), exe, child_);
  }

  int64_t Step(const StepContext& ctx) override {
    const msg::Environment* env = env_->latest();
    if (!env || env->header().sim_time_ns() != ctx.t_ns) throw std::runtime_error("no environment sample for this step");
    serial_frame::Stimulus st;
    st.seq = ++seq_;
    st.sim_time_ns = ctx.t_ns;
    st.b_B = Eigen::Vector3d(env->b_B().data());
    const auto bytes = serial_frame::Encode(serial_frame::EncodeStimulus(st));
    try {
      link_.WriteAll(bytes.data(), bytes.size(), timeout_ms_);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("magnetometer hardware link is down: ") + e.what());
    }
    const serial_frame::Measurement m = AwaitMeasurement(st.seq);
    msg::MagnetometerMeasurement out;
    out.device_id(device_id_);
    for (int i = 0; i < 3; ++i) out.b_meas_B()[i] = m.counts[i] * lsb_;
    out.valid((m.status & 1) != 0);
    out.health(msg::HEALTH_NOMINAL);
    out_->Write(out);
    ++samples_;
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& metrics) override {
    metrics["bridge_samples"] = samples_;
    metrics["bridge_crc_errors"] = decoder_.crc_errors();
    metrics["bridge_stale_frames"] = stale_;
  }

 private:
  serial_frame::Measurement AwaitMeasurement(uint32_t seq) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms_);
    while (true) {
      while (auto f = decoder_.Next()) {
        auto m = serial_frame::DecodeMeasurement(*f);
        if (m && m->seq == seq) return *m;
        ++stale_;   // an old answer or another frame type: skipped
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        throw std::runtime_error("magnetometer hardware did not answer frame " + std::to_string(seq) + " within " +
                                 std::to_string(timeout_ms_) + " ms");
      }
      uint8_t buf[256];
      size_t n = 0;
      try {
        n = link_.Read(buf, sizeof buf, static_cast<int>(left.count()));
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string("magnetometer hardware closed the link: ") + e.what());
      }
      decoder_.Feed(buf, n);
    }
  }

  int64_t period_ns_ = 0;
  std::string hardware_;
  std::vector<std::string> args_;
  double lsb_ = 1e-9;
  int timeout_ms_ = 2000;
  uint16_t device_id_ = 0;
  std::string tty_;
  devices::SerialSettings serial_;
  devices::SerialPort link_;
  pid_t child_ = -1;
  uint32_t seq_ = 0;
  uint64_t samples_ = 0, stale_ = 0;
  serial_frame::Decoder decoder_;
  Input<msg::Environment>* env_;
  Output<msg::MagnetometerMeasurement>* out_;
};

}  // namespace

const runtime::PortTable& MagnetometerBridgePorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::Environment>("environment", topics::kEnvironment),
      runtime::OutPort<msg::MagnetometerMeasurement>("meas", topics::kMagnetometerMeas, QosKind::kData, OutputRate::kEveryStep),
  };
  return table;
}

std::unique_ptr<Node> MakeMagnetometerBridgeNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<MagnetometerBridgeNode>(spec, scenario);
}

}  // namespace satsim::nodes
