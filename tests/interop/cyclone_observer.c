/* satsim-cyclone-observer: an observer node (kind observer, external: true) written with Cyclone DDS. At each
 * step it takes the plant truth of that step, writes it as a row of the plant's own truth.csv format, and
 * says the step is done. The run waits for it, so it gets every sample; the file must equal truth.csv byte
 * for byte (tests/integration/interop_test.cc).
 *   satsim-cyclone-observer --domain D --run-id R --scenario NAME --process P --node N --out FILE */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "satsim_cyclone.h"

int main(int argc, char** argv) {
  satsim_ext_config cfg = {atoi(satsim_ext_arg(argc, argv, "--domain", NULL)), satsim_ext_arg(argc, argv, "--run-id", NULL),
                           satsim_ext_arg(argc, argv, "--scenario", NULL), satsim_ext_arg(argc, argv, "--process", NULL),
                           satsim_ext_arg(argc, argv, "--node", NULL), 1, 0};
  const char* out_path = satsim_ext_arg(argc, argv, "--out", NULL);
  const double timeout_s = atof(satsim_ext_arg(argc, argv, "--timeout-s", "120"));
  FILE* out = fopen(out_path, "w");
  if (!out) {
    perror(out_path);
    return 1;
  }
  satsim_ext x;
  if (satsim_ext_open(&x, &cfg) != 0) return 1;
  const dds_entity_t truth = satsim_ext_reader(&x, &satsim_msg_PlantTruth_desc, "satsim/plant/truth", SATSIM_QOS_DATA);
  if (truth < 0) return 1;
  fprintf(out, "step,t_ns,p_x,p_y,p_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,w_x,w_y,w_z\n");
  static satsim_msg_StepBegin sb;   /* (zeroed: Cyclone reuses its sequences' buffers) */
  static satsim_msg_PlantTruth s;
  if (satsim_ext_start(&x, &sb, timeout_s) != 0) return 1;
  uint64_t rows = 0;
  int rc = 1;
  while (1) {
    if (satsim_ext_active(&x, &sb)) {
      /* The plant has run this step when it is announced: its truth of the step is on the way. */
      if (satsim_ext_take_step(&x, truth, &s, &s.header, &sb, "truth") != 0) goto end;
      fprintf(out, "%" PRIu64 ",%" PRId64 ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
              s.header.step, s.header.sim_time_ns, s.p_NB_N[0], s.p_NB_N[1], s.p_NB_N[2], s.v_NB_N[0], s.v_NB_N[1],
              s.v_NB_N[2], s.q_NB[0], s.q_NB[1], s.q_NB[2], s.q_NB[3], s.w_NB_B[0], s.w_NB_B[1], s.w_NB_B[2]);
      ++rows;
      if (satsim_ext_done(&x, &sb, INT64_MAX, NULL, 0) != 0) goto end;
    }
    const int next = satsim_ext_next_step(&x, &sb, timeout_s);
    if (next < 0) goto end;
    if (next == 0) break;
  }
  rc = 0;
end:
  if (fclose(out) != 0) {
    perror(out_path);
    rc = 1;
  }
  fprintf(stderr, "satsim-cyclone-observer: %" PRIu64 " truth rows, %s\n", rows, rc == 0 ? "run completed" : "FAILED");
  satsim_ext_close(&x);
  return rc;
}
