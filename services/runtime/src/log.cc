#include "satsim/runtime/log.h"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <atomic>
#include <cstdio>

namespace satsim::runtime {
namespace {

std::atomic<int64_t> g_sim_time_ns{-1};
std::atomic<uint64_t> g_step{0};

class SimTimeFlag : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg&, const std::tm&, spdlog::memory_buf_t& dest) override {
    char buf[64];
    const int64_t t = g_sim_time_ns.load(std::memory_order_relaxed);
    int n;
    if (t < 0) {
      n = std::snprintf(buf, sizeof buf, "t=-- step=--");
    } else {
      n = std::snprintf(buf, sizeof buf, "t=%.3fs step=%llu", static_cast<double>(t) * 1e-9,
                        static_cast<unsigned long long>(g_step.load(std::memory_order_relaxed)));
    }
    dest.append(buf, buf + n);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override { return std::make_unique<SimTimeFlag>(); }
};

}  // namespace

void InitLogging(const std::string& process_name, const std::string& log_file, spdlog::level::level_enum level) {
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  if (!log_file.empty()) sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file, true));
  auto logger = std::make_shared<spdlog::logger>(process_name, sinks.begin(), sinks.end());
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  formatter->add_flag<SimTimeFlag>('*').set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%n] [%*] [%l] %v");
  logger->set_formatter(std::move(formatter));
  logger->set_level(level);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

void SetLogSimTime(int64_t sim_time_ns, uint64_t step) {
  g_step.store(step, std::memory_order_relaxed);
  g_sim_time_ns.store(sim_time_ns, std::memory_order_relaxed);
}

}  // namespace satsim::runtime
