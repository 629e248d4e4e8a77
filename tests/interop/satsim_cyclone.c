/* See satsim_cyclone.h. Every setting here is one docs/hardware.md and docs/icd.md state. */
#include "satsim_cyclone.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Loopback only, like the project's Fast DDS profile: unicast discovery to 127.0.0.1 (participant indices
 * 0..64, the ports Fast DDS's initial peers use), no multicast. A short SPDP interval lets it catch a fast start.
 * A 2 s lease: satsim's writers wait at the end of the run for this participant's acknowledgement of their
 * last samples, which it no longer sends once it has left; they stop waiting when its lease has run out
 * (Cyclone's default lease, 10 s, kept every satsim process 10 s longer). */
static const char* kLoopbackConfig =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers><SPDPInterval>100ms</SPDPInterval><LeaseDuration>2s</LeaseDuration></Discovery>"
    "</Domain></CycloneDDS>";

static const char* Partition(const satsim_ext* x, char* buf, size_t n) {
  snprintf(buf, n, "satsim.run.%s", x->cfg.run_id);
  return buf;
}

int satsim_ext_open(satsim_ext* x, const satsim_ext_config* cfg) {
  memset(x, 0, sizeof *x);
  x->cfg = *cfg;
  if (dds_create_domain((dds_domainid_t)cfg->domain_id, kLoopbackConfig) < 0) {
    fprintf(stderr, "cannot create Cyclone DDS domain %d\n", cfg->domain_id);
    return -1;
  }
  /* Who we are, for satsim: "satsim.run=<id>;process=<p>;scenario=<s>". */
  char claim[256];
  snprintf(claim, sizeof claim, "satsim.run=%s;process=%s;scenario=%s", cfg->run_id, cfg->process, cfg->scenario);
  dds_qos_t* q = dds_create_qos();
  dds_qset_userdata(q, claim, strlen(claim));
  x->participant = dds_create_participant((dds_domainid_t)cfg->domain_id, q, NULL);
  dds_delete_qos(q);
  if (x->participant < 0) {
    fprintf(stderr, "cannot create the participant: %s\n", dds_strretcode(x->participant));
    return -1;
  }
  char part[128];
  q = dds_create_qos();
  dds_qset_partition1(q, Partition(x, part, sizeof part));
  x->publisher = dds_create_publisher(x->participant, q, NULL);
  x->subscriber = dds_create_subscriber(x->participant, q, NULL);
  dds_delete_qos(q);
  x->waitset = dds_create_waitset(x->participant);
  if (x->publisher < 0 || x->subscriber < 0 || x->waitset < 0) {
    fprintf(stderr, "cannot create the publisher, subscriber or waitset\n");
    return -1;
  }
  x->begin_reader = satsim_ext_reader(x, &satsim_msg_StepBegin_desc, "satsim/clock/step_begin", SATSIM_QOS_CLOCK);
  x->done_writer = 0;
  if (!cfg->paced) {
    char topic[96];
    snprintf(topic, sizeof topic, "satsim/clock/step_done/%s", cfg->process);
    x->done_writer = satsim_ext_writer(x, &satsim_msg_StepDone_desc, topic, SATSIM_QOS_CLOCK);
  }
  return x->begin_reader > 0 && x->done_writer >= 0 ? 0 : -1;
}

void satsim_ext_close(satsim_ext* x) {
  if (x->participant > 0) dds_delete(x->participant);
  x->participant = 0;
}

/* satsim's QoS kinds (docs/icd.md): clock and command RELIABLE KEEP_ALL VOLATILE; data the same in lockstep,
 * BEST_EFFORT KEEP_LAST 4 in paced mode; state RELIABLE KEEP_LAST 1 TRANSIENT_LOCAL. XCDR1 always. */
static dds_qos_t* KindQos(const satsim_ext* x, satsim_qos_kind kind) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(30));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  if (kind == SATSIM_QOS_DATA && x->cfg.paced) {
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 4);
  }
  if (kind == SATSIM_QOS_STATE) {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  }
  const dds_data_representation_id_t xcdr1[1] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  return q;
}

static dds_entity_t Topic(satsim_ext* x, const dds_topic_descriptor_t* type, const char* name) {
  dds_entity_t t = dds_create_topic(x->participant, type, name, NULL, NULL);
  if (t < 0) fprintf(stderr, "cannot create topic %s: %s\n", name, dds_strretcode(t));
  return t;
}

static dds_entity_t Endpoint(satsim_ext* x, const dds_topic_descriptor_t* type, const char* topic, satsim_qos_kind kind,
                             int writer) {
  dds_entity_t t = Topic(x, type, topic);
  if (t < 0) return t;
  dds_qos_t* q = KindQos(x, kind);
  dds_entity_t e = writer ? dds_create_writer(x->publisher, t, q, NULL) : dds_create_reader(x->subscriber, t, q, NULL);
  dds_delete_qos(q);
  if (e < 0) fprintf(stderr, "cannot create a %s of %s: %s\n", writer ? "writer" : "reader", topic, dds_strretcode(e));
  return e;
}

dds_entity_t satsim_ext_reader(satsim_ext* x, const dds_topic_descriptor_t* type, const char* topic, satsim_qos_kind kind) {
  const dds_entity_t r = Endpoint(x, type, topic, kind, 0);
  if (r > 0 && x->n_readers < (int)(sizeof x->readers / sizeof x->readers[0])) x->readers[x->n_readers++] = r;
  return r;
}

/* Whether every reader has matched at least one writer. */
static int AllReadersMatched(const satsim_ext* x) {
  for (int i = 0; i < x->n_readers; ++i) {
    dds_subscription_matched_status_t st;
    if (dds_get_subscription_matched_status(x->readers[i], &st) < 0 || st.current_count < 1) return 0;
  }
  return 1;
}

dds_entity_t satsim_ext_writer(satsim_ext* x, const dds_topic_descriptor_t* type, const char* topic, satsim_qos_kind kind) {
  return Endpoint(x, type, topic, kind, 1);
}

int satsim_ext_take(satsim_ext* x, dds_entity_t reader, void* sample, double timeout_s) {
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (cond < 0 || dds_waitset_attach(x->waitset, cond, cond) < 0) return -1;
  int result = 0;
  while (result == 0) {
    void* samples[1] = {sample};
    dds_sample_info_t info;
    const dds_return_t n = dds_take(reader, samples, &info, 1, 1);
    if (n < 0) {
      result = -1;
    } else if (n == 1 && info.valid_data) {
      result = 1;
    } else if (n == 0) {
      const dds_time_t now = dds_time();
      if (now >= deadline) break;
      if (dds_waitset_wait_until(x->waitset, NULL, 0, deadline) < 0) result = -1;
    }
  }
  dds_waitset_detach(x->waitset, cond);
  dds_delete(cond);
  return result;
}

int satsim_ext_start(satsim_ext* x, satsim_msg_StepBegin* first, double timeout_s) {
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (dds_time() < deadline) {
    if (!AllReadersMatched(x)) {
      dds_sleepfor(DDS_MSECS(20));
      continue;
    }
    if (x->done_writer > 0) {
      satsim_msg_StepDone d;
      memset(&d, 0, sizeof d);
      snprintf(d.header.source_node, sizeof d.header.source_node, "%s", x->cfg.node);
      d.header.instance_id = x->cfg.instance_id;
      d.state = satsim_msg_NODE_READY;
      if (dds_write(x->done_writer, &d) < 0) return -1;
    }
    const int got = satsim_ext_take(x, x->begin_reader, first, 0.2);
    if (got < 0) return -1;
    if (got == 1) return first->state == satsim_msg_RUN_RUNNING ? 0 : -1;
  }
  fprintf(stderr, "no StepBegin of step 0 within %.0f s: is the run started, on domain %d, run %s?\n", timeout_s,
          x->cfg.domain_id, x->cfg.run_id);
  return -1;
}

int satsim_ext_next_step(satsim_ext* x, satsim_msg_StepBegin* sb, double timeout_s) {
  const int got = satsim_ext_take(x, x->begin_reader, sb, timeout_s);
  if (got != 1) {
    fprintf(stderr, "the clock is silent: no StepBegin within %.0f s\n", timeout_s);
    return -1;
  }
  if (sb->state == satsim_msg_RUN_COMPLETE) return 0;
  if (sb->state == satsim_msg_RUN_ABORTED) {
    fprintf(stderr, "the run was aborted: %s\n", sb->reason);
    return -1;
  }
  return 1;
}

int satsim_ext_active(const satsim_ext* x, const satsim_msg_StepBegin* sb) {
  for (uint32_t i = 0; i < sb->active_nodes._length; ++i) {
    if (strcmp(sb->active_nodes._buffer[i], x->cfg.node) == 0) return 1;
  }
  return 0;
}

void satsim_ext_header(const satsim_ext* x, const satsim_msg_StepBegin* sb, satsim_msg_MsgHeader* h) {
  memset(h, 0, sizeof *h);
  h->sim_time_ns = sb->header.sim_time_ns;
  h->step = sb->header.step;
  snprintf(h->source_node, sizeof h->source_node, "%s", x->cfg.node);
  h->instance_id = x->cfg.instance_id;
}

int satsim_ext_done(satsim_ext* x, const satsim_msg_StepBegin* sb, int64_t next_time_ns, const char* topic, uint64_t count) {
  satsim_msg_StepDone d;
  memset(&d, 0, sizeof d);
  satsim_ext_header(x, sb, &d.header);
  d.next_time_ns = next_time_ns;
  d.state = satsim_msg_NODE_OK;
  satsim_msg_TopicCount c;
  memset(&c, 0, sizeof c);
  if (topic) {
    snprintf(c.topic, sizeof c.topic, "%s", topic);
    c.count = count;
    d.written._buffer = &c;
    d.written._length = d.written._maximum = 1;
  }
  return dds_write(x->done_writer, &d) < 0 ? -1 : 0;
}

int satsim_ext_take_step(satsim_ext* x, dds_entity_t reader, void* sample, const satsim_msg_MsgHeader* header,
                         const satsim_msg_StepBegin* sb, const char* what) {
  do {
    if (satsim_ext_take(x, reader, sample, 10.0) != 1) {
      fprintf(stderr, "no %s for step %" PRIu64 "\n", what, sb->header.step);
      return -1;
    }
  } while (header->step < sb->header.step);
  if (header->step != sb->header.step) {
    fprintf(stderr, "%s of step %" PRIu64 " arrived at step %" PRIu64 "\n", what, header->step, sb->header.step);
    return -1;
  }
  return 0;
}

const char* satsim_ext_arg(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (strcmp(argv[i], name) == 0) return argv[i + 1];
  }
  if (!fallback) {
    fprintf(stderr, "missing %s\n", name);
    exit(2);
  }
  return fallback;
}

int satsim_ext_flag(int argc, char** argv, const char* name) {
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], name) == 0) return 1;
  }
  return 0;
}
