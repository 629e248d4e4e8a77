/* A satsim node outside satsim, written against Eclipse Cyclone DDS's C API (not Fast DDS): the driver
 * contract of docs/hardware.md in about 300 lines, the way a device team with another vendor's DDS would
 * write it. The participant joins a run as an external process: the project's loopback-only transport,
 * the run's partition and USER_DATA, satsim's QoS kinds (docs/icd.md), XCDR1 data, and the lockstep step
 * protocol (READY until step 0, then a step-done for every step at which its node is active). */
#ifndef SATSIM_CYCLONE_H
#define SATSIM_CYCLONE_H

#include <stdint.h>

#include "dds/dds.h"
#include "satsim.h"

typedef enum { SATSIM_QOS_CLOCK, SATSIM_QOS_COMMAND, SATSIM_QOS_DATA, SATSIM_QOS_STATE } satsim_qos_kind;

typedef struct {
  int domain_id;
  const char* run_id;     /* the run (satsim run prints it; --run-id chooses it) */
  const char* scenario;   /* the scenario's name */
  const char* process;    /* the external process's name in the scenario */
  const char* node;       /* the node it speaks for */
  uint16_t instance_id;   /* the node's `instance` (1 by default) */
  int paced;              /* runtime.mode paced: data topics best effort, no step protocol */
} satsim_ext_config;

typedef struct {
  satsim_ext_config cfg;
  dds_entity_t participant, publisher, subscriber, waitset;
  dds_entity_t begin_reader, done_writer;
  /* Every reader it made (satsim_ext_reader): READY waits until each has matched a writer. */
  dds_entity_t readers[16];
  int n_readers;
} satsim_ext;

/* Joins the run: 0, or -1 with the reason on stderr. */
int satsim_ext_open(satsim_ext* x, const satsim_ext_config* cfg);
void satsim_ext_close(satsim_ext* x);
/* A reader or writer on one of satsim's topics, with its QoS kind's settings. */
dds_entity_t satsim_ext_reader(satsim_ext* x, const dds_topic_descriptor_t* type, const char* topic, satsim_qos_kind kind);
dds_entity_t satsim_ext_writer(satsim_ext* x, const dds_topic_descriptor_t* type, const char* topic, satsim_qos_kind kind);
/* Takes one sample from `reader` into `sample` (a caller's struct of the reader's type), waiting at most
 * timeout_s: 1 taken, 0 timed out, -1 error. Samples without data (disposals) are skipped. */
int satsim_ext_take(satsim_ext* x, dds_entity_t reader, void* sample, double timeout_s);
/* Once every reader has matched a writer of the run (a VOLATILE reader misses what is written before it matched,
 * and satsim writes step 0 once the clock has every READY), sends READY every 200 ms until the clock announces
 * step 0; *first gets that StepBegin. 0, or -1. */
int satsim_ext_start(satsim_ext* x, satsim_msg_StepBegin* first, double timeout_s);
/* The next StepBegin (steps come in order): 1 running, 0 the run completed, -1 aborted or silent. */
int satsim_ext_next_step(satsim_ext* x, satsim_msg_StepBegin* sb, double timeout_s);
/* Whether the node is among the step's active nodes. */
int satsim_ext_active(const satsim_ext* x, const satsim_msg_StepBegin* sb);
/* The node's step-done for a step: next_time_ns (INT64_MAX: no time of its own), and the cumulative number of
 * samples it has written on `topic` (NULL: none). */
int satsim_ext_done(satsim_ext* x, const satsim_msg_StepBegin* sb, int64_t next_time_ns, const char* topic, uint64_t count);
/* Takes samples from `reader` until the one of the step `sb` announces (`header`: that sample's header field):
 * 0, or -1 (none within 10 s, or the step was skipped) with `what` named on stderr. */
int satsim_ext_take_step(satsim_ext* x, dds_entity_t reader, void* sample, const satsim_msg_MsgHeader* header,
                         const satsim_msg_StepBegin* sb, const char* what);
/* Command-line helpers: the value after `name` (exits 2 if missing and fallback is NULL); whether a flag is given. */
const char* satsim_ext_arg(int argc, char** argv, const char* name, const char* fallback);
int satsim_ext_flag(int argc, char** argv, const char* name);
/* A header for this node's samples of a step. */
void satsim_ext_header(const satsim_ext* x, const satsim_msg_StepBegin* sb, satsim_msg_MsgHeader* h);

#endif
