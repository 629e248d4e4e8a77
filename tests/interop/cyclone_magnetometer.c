/* satsim-cyclone-magnetometer: the magnetometer of a lockstep run (kind magnetometer, external: true), written
 * with Cyclone DDS. At each of its steps (every 1/rate s) it takes the plant's environment of that step and
 * publishes the field b_B as the measurement (a perfect unit: no noise, bias or quantization), then says the
 * step is done with its next time and its count of measurements. In paced mode (--paced) it speaks no step
 * protocol: it publishes whenever an environment sample arrives.
 *   satsim-cyclone-magnetometer --domain D --run-id R --scenario NAME --process P --node N [--rate-hz 1] [--paced] */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "satsim_cyclone.h"

static const char* kMeasTopic = "satsim/dev/magnetometer/meas";

static int Publish(dds_entity_t w, const satsim_msg_MsgHeader* h, const satsim_msg_Environment* env) {
  satsim_msg_MagnetometerMeasurement m;
  memset(&m, 0, sizeof m);
  m.spacecraft_id = env->spacecraft_id;
  m.header = *h;
  for (int i = 0; i < 3; ++i) m.b_meas_B[i] = env->b_B[i];
  m.valid = true;
  m.health = satsim_msg_HEALTH_NOMINAL;
  return dds_write(w, &m) < 0 ? -1 : 0;
}

int main(int argc, char** argv) {
  satsim_ext_config cfg = {atoi(satsim_ext_arg(argc, argv, "--domain", NULL)), satsim_ext_arg(argc, argv, "--run-id", NULL),
                           satsim_ext_arg(argc, argv, "--scenario", NULL), satsim_ext_arg(argc, argv, "--process", NULL),
                           satsim_ext_arg(argc, argv, "--node", NULL), 1, satsim_ext_flag(argc, argv, "--paced")};
  const double rate_hz = atof(satsim_ext_arg(argc, argv, "--rate-hz", "1"));
  const double timeout_s = atof(satsim_ext_arg(argc, argv, "--timeout-s", "120"));
  const int64_t period_ns = (int64_t)llround(1e9 / rate_hz);
  satsim_ext x;
  if (satsim_ext_open(&x, &cfg) != 0) return 1;
  const dds_entity_t env_reader =
      satsim_ext_reader(&x, &satsim_msg_Environment_desc, "satsim/plant/environment", SATSIM_QOS_DATA);
  const dds_entity_t meas = satsim_ext_writer(&x, &satsim_msg_MagnetometerMeasurement_desc, kMeasTopic, SATSIM_QOS_DATA);
  if (env_reader < 0 || meas < 0) return 1;
  static satsim_msg_StepBegin sb;
  static satsim_msg_Environment env;
  uint64_t written = 0;
  int rc = 1;
  if (cfg.paced) {
    /* Paced: no clock protocol. The environment comes at the plant's pace; a measurement per due time. */
    int64_t next_ns = 0;
    while (1) {
      const int got = satsim_ext_take(&x, env_reader, &env, timeout_s);
      if (got != 1) break;   /* the run has ended (or never started) */
      if (env.header.sim_time_ns < next_ns) continue;
      satsim_msg_MsgHeader h = env.header;
      snprintf(h.source_node, sizeof h.source_node, "%s", cfg.node);
      h.instance_id = cfg.instance_id;
      if (Publish(meas, &h, &env) != 0) goto end;
      ++written;
      next_ns = env.header.sim_time_ns + period_ns;
    }
    rc = written > 0 ? 0 : 1;
    goto end;
  }
  if (satsim_ext_start(&x, &sb, timeout_s) != 0) goto end;
  while (1) {
    if (satsim_ext_active(&x, &sb)) {
      if (satsim_ext_take_step(&x, env_reader, &env, &env.header, &sb, "environment") != 0) goto end;
      satsim_msg_MsgHeader h;
      satsim_ext_header(&x, &sb, &h);
      if (Publish(meas, &h, &env) != 0) goto end;
      ++written;
      if (satsim_ext_done(&x, &sb, sb.header.sim_time_ns + period_ns, kMeasTopic, written) != 0) goto end;
    }
    const int next = satsim_ext_next_step(&x, &sb, timeout_s);
    if (next < 0) goto end;
    if (next == 0) break;
  }
  rc = 0;
end:
  fprintf(stderr, "satsim-cyclone-magnetometer: %" PRIu64 " measurements, %s\n", written, rc == 0 ? "run completed" : "FAILED");
  satsim_ext_close(&x);
  return rc;
}
