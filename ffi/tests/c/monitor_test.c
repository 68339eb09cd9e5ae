/* The soleguard C API, exercised from C: the same file runs on the host (gcc) and on an emulated
 * Cortex-M4F (arm-none-eabi-gcc, QEMU netduinoplus2, semihosting). Exit status 0 = all checks held.
 *
 * Part 1 checks every error path (null, misaligned, too-small storage, uninitialised handles,
 * rejected configurations). Part 2 replays a synthetic 1 kHz trace whose states follow from the
 * physics alone (paper: 18 kg robot, circular sole R = 0.12 m, mu = 0.6, Fz = 176.4 N):
 * no contact -> stable -> rotational slip (yaw moment 15 N*m above the pure-spin limit
 * (2/3) mu Fz R = 8.47 N*m) -> stable -> translational slip (|F| = 130 N > mu Fz = 105.8 N)
 * -> stable -> tipping (ZMP 0.14 m from the centre of a 0.12 m sole) -> faults.
 * Part 3 replays the bundled traces (traces/NAME.csv) and checks that slip is found exactly in the
 * ones where the exact model finds it. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "soleguard.h"

static int failures;
static int checks;

#define CHECK(cond)                                                              \
  do {                                                                           \
    checks++;                                                                    \
    if (!(cond)) {                                                               \
      failures++;                                                                \
      printf("FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                     \
    }                                                                            \
  } while (0)

#define CHECK_RESULT(call, expected)                                             \
  do {                                                                           \
    SoleguardResult r_ = (call);                                                 \
    checks++;                                                                    \
    if (r_ != (expected)) {                                                      \
      failures++;                                                                \
      printf("FAIL %s:%d: %s returned %s, expected %s\n", __FILE__, __LINE__,    \
             #call, soleguard_result_name(r_), soleguard_result_name(expected)); \
    }                                                                            \
  } while (0)

#define CHECK_NEAR(a, b, tol) CHECK(fabsf((float)(a) - (float)(b)) <= (float)(tol))

static const char *kind_name(SoleguardStateKind k) {
  static const char *const names[] = {"NO_CONTACT", "STABLE",   "TIP_RISK", "TIPPING",
                                      "SLIP_RISK",  "SLIPPING", "FAULT"};
  return k < sizeof names / sizeof names[0] ? names[k] : "?";
}

/* The paper's robot on its circular foot; sensor axes = sole axes at the sole centre. */
#define FZ 176.4f
#define RADIUS 0.12f
#define MU 0.6f

static SoleguardConfig paper_config(void) {
  SoleguardConfig c;
  if (soleguard_config_default(&c) != SOLEGUARD_RESULT_OK) memset(&c, 0, sizeof c);
  c.sole_shape = SOLEGUARD_SOLE_SHAPE_CIRCLE;
  c.sole_size[0] = RADIUS;
  c.mu = MU;
  return c;
}

/* The sensor reading for a ground-reaction wrench (force N, moment N*m about the sole centre):
 * with the identity mounting at the sole centre and no mass below, the sensor reads its negative. */
static SoleguardSample reading(uint32_t t_us, const float f[3], const float m[3]) {
  SoleguardSample s;
  memset(&s, 0, sizeof s);
  s.t_us = t_us;
  for (int i = 0; i < 3; i++) {
    s.force[i] = -f[i];
    s.moment[i] = -m[i];
  }
  return s;
}

static SoleguardMonitorStorage storage;

/* The bundled traces (traces/NAME.csv), converted by traces2c.sh. */
struct trace_row {
  uint32_t t_us;
  float force[3];
  float moment[3];
};
struct bundled_trace {
  const char *name;
  const struct trace_row *rows;
  size_t len;
  uint32_t sole_shape;
  float sole_size[2];
  float mu;
  SoleguardMounting mounting;
  int slip_expected;
};
#include "bundled_traces.h"

static void error_paths(void) {
  SoleguardConfig good = paper_config();
  SoleguardConfig bad;
  SoleguardConfigError why = SOLEGUARD_CONFIG_ERROR_NONE;
  SoleguardMonitor *m = NULL;
  SoleguardStatus st;
  SoleguardEvent ev;
  SoleguardSample s;
  uint32_t n;
  memset(&s, 0, sizeof s);

  CHECK(strcmp(soleguard_result_name(SOLEGUARD_RESULT_NULL_POINTER),
               "SOLEGUARD_RESULT_NULL_POINTER") == 0);
  CHECK(strcmp(soleguard_result_name(12345), "(unknown SoleguardResult)") == 0);
  CHECK(sizeof storage >= SOLEGUARD_MONITOR_SIZE);
  CHECK(_Alignof(SoleguardMonitorStorage) >= SOLEGUARD_MONITOR_ALIGN);

  /* Configuration checks: the defaults alone leave the sole and mu unset. */
  CHECK_RESULT(soleguard_config_default(NULL), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_config_default(&bad), SOLEGUARD_RESULT_OK);
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_SOLE_SHAPE);
  CHECK_RESULT(soleguard_config_check(&good, &why), SOLEGUARD_RESULT_OK);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_NONE);
  CHECK_RESULT(soleguard_config_check(&good, NULL), SOLEGUARD_RESULT_OK);
  CHECK_RESULT(soleguard_config_check(NULL, &why), SOLEGUARD_RESULT_NULL_POINTER);
  bad = good;
  bad.sole_shape = 7;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_SOLE_SHAPE);
  bad = good;
  bad.mu = NAN;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_MU);
  bad = good;
  bad.sole_size[0] = -0.1f;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_SOLE_NON_POSITIVE);
  /* A polygon sole: the shipped shoe hexagon's table serves the shoe; the same outline about
     another origin has none; a clockwise one is named as such. */
  {
    static const float shoe[6][2] = {{-0.06f, -0.035f}, {0.08f, -0.05f}, {0.19f, -0.03f},
                                     {0.19f, 0.03f},    {0.08f, 0.05f},  {-0.06f, 0.035f}};
    bad = good;
    bad.sole_shape = SOLEGUARD_SOLE_SHAPE_POLYGON;
    bad.sole_vertex_count = 6;
    for (int k = 0; k < 6; k++) {
      bad.sole_vertices[k][0] = shoe[k][0];
      bad.sole_vertices[k][1] = shoe[k][1];
    }
    CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_OK);
    CHECK(why == SOLEGUARD_CONFIG_ERROR_NONE);
    for (int k = 0; k < 6; k++) {
      bad.sole_vertices[k][0] = shoe[k][0] - 0.02f;
    }
    CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
    CHECK(why == SOLEGUARD_CONFIG_ERROR_NO_TABLE);
    for (int k = 0; k < 6; k++) {
      bad.sole_vertices[k][0] = shoe[5 - k][0];
      bad.sole_vertices[k][1] = shoe[5 - k][1];
    }
    CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
    CHECK(why == SOLEGUARD_CONFIG_ERROR_POLYGON_CLOCKWISE);
    bad.sole_vertex_count = SOLEGUARD_MAX_VERTICES + 1;
    CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
    CHECK(why == SOLEGUARD_CONFIG_ERROR_POLYGON_VERTEX_COUNT);
  }
  bad = good;
  bad.mounting.rotation[0][0] = -1.0f;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_MOUNTING_NOT_A_ROTATION);
  bad = good;
  bad.mu = 1e30f; /* not a friction coefficient (at most 10) */
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_MU);
  bad.mu = 10.0f;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_OK);
  /* Debounce in microseconds: the defaults, and 0 or more than 1 s refused. */
  CHECK(good.debounce.enter_us == 3000 && good.debounce.leave_us == 5000 &&
        good.debounce.hold_us == 20000);
  bad = good;
  bad.debounce.enter_us = 0;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_DEBOUNCE);
  bad = good;
  bad.debounce.hold_us = 1000001u;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_DEBOUNCE);
  bad = good;
  bad.contact.fz_leave = bad.contact.fz_enter + 1.0f;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_CONTACT);
  /* The forecast in seconds: the defaults, and a zero horizon or a NaN time constant refused. */
  CHECK(good.forecast.time_constant_s == 0.010f && good.forecast.horizon_s == 0.040f &&
        good.forecast.min_utilization == 0.5f);
  bad = good;
  bad.forecast.horizon_s = 0.0f;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_FORECAST);
  bad = good;
  bad.forecast.time_constant_s = NAN;
  CHECK_RESULT(soleguard_config_check(&bad, &why), SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_FORECAST);

  /* Storage checks, in the order null -> alignment -> size. */
  CHECK_RESULT(soleguard_monitor_init(NULL, sizeof storage, &good, &m, NULL),
               SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_init(&storage, sizeof storage, NULL, &m, NULL),
               SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_init(&storage, sizeof storage, &good, NULL, NULL),
               SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_init(storage.bytes + 1, sizeof storage - 1, &good, &m, NULL),
               SOLEGUARD_RESULT_MISALIGNED);
  CHECK_RESULT(soleguard_monitor_init(&storage, SOLEGUARD_MONITOR_SIZE - 1, &good, &m, NULL),
               SOLEGUARD_RESULT_STORAGE_TOO_SMALL);
  CHECK(m == NULL);

  /* A handle to storage that init never set up is refused. */
  memset(&storage, 0, sizeof storage);
  CHECK_RESULT(soleguard_monitor_update((SoleguardMonitor *)(void *)&storage, &s, &st),
               SOLEGUARD_RESULT_NOT_INITIALIZED);
  CHECK_RESULT(soleguard_monitor_status((SoleguardMonitor *)(void *)&storage, &st),
               SOLEGUARD_RESULT_NOT_INITIALIZED);
  CHECK_RESULT(soleguard_monitor_update(NULL, &s, &st), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_pop_event(NULL, &ev), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_reset(NULL), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_deinit(NULL), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_deinit((SoleguardMonitor *)(void *)&storage),
               SOLEGUARD_RESULT_NOT_INITIALIZED);
  CHECK_RESULT(soleguard_monitor_update((SoleguardMonitor *)(void *)(storage.bytes + 2), &s, &st),
               SOLEGUARD_RESULT_MISALIGNED);

  /* A good init; then a rejected one on the same storage leaves the first monitor working. */
  CHECK_RESULT(soleguard_monitor_init(&storage, sizeof storage, &good, &m, &why),
               SOLEGUARD_RESULT_OK);
  CHECK(m == (SoleguardMonitor *)(void *)&storage);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_NONE);
  SoleguardMonitor *m2 = NULL;
  bad = good;
  bad.mu = -1.0f;
  CHECK_RESULT(soleguard_monitor_init(&storage, sizeof storage, &bad, &m2, &why),
               SOLEGUARD_RESULT_INVALID_CONFIG);
  CHECK(why == SOLEGUARD_CONFIG_ERROR_MU);
  CHECK(m2 == NULL);
  CHECK_RESULT(soleguard_monitor_status(m, &st), SOLEGUARD_RESULT_OK);
  CHECK(st.state.kind == SOLEGUARD_STATE_KIND_NO_CONTACT);
  CHECK_RESULT(soleguard_monitor_update(m, NULL, &st), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_status(m, NULL), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_pop_event(m, NULL), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_dropped_events(m, NULL), SOLEGUARD_RESULT_NULL_POINTER);
  CHECK_RESULT(soleguard_monitor_pop_event(m, &ev), SOLEGUARD_RESULT_NO_EVENT);
  CHECK_RESULT(soleguard_monitor_dropped_events(m, &n), SOLEGUARD_RESULT_OK);
  CHECK(n == 0);
  /* The status output is optional. */
  CHECK_RESULT(soleguard_monitor_update(m, &s, NULL), SOLEGUARD_RESULT_OK);
  CHECK_RESULT(soleguard_monitor_status(m, &st), SOLEGUARD_RESULT_OK);
  CHECK(st.state.kind == SOLEGUARD_STATE_KIND_NO_CONTACT);

  /* Deinit releases the handle: every later call says so, and the storage can be reused. */
  CHECK_RESULT(soleguard_monitor_deinit(m), SOLEGUARD_RESULT_OK);
  CHECK_RESULT(soleguard_monitor_update(m, &s, &st), SOLEGUARD_RESULT_RELEASED);
  CHECK_RESULT(soleguard_monitor_status(m, &st), SOLEGUARD_RESULT_RELEASED);
  CHECK_RESULT(soleguard_monitor_pop_event(m, &ev), SOLEGUARD_RESULT_RELEASED);
  CHECK_RESULT(soleguard_monitor_dropped_events(m, &n), SOLEGUARD_RESULT_RELEASED);
  CHECK_RESULT(soleguard_monitor_reset(m), SOLEGUARD_RESULT_RELEASED);
  CHECK_RESULT(soleguard_monitor_deinit(m), SOLEGUARD_RESULT_RELEASED);
  CHECK(strcmp(soleguard_result_name(SOLEGUARD_RESULT_RELEASED), "SOLEGUARD_RESULT_RELEASED") == 0);
  CHECK_RESULT(soleguard_monitor_init(&storage, sizeof storage, &good, &m, &why),
               SOLEGUARD_RESULT_OK);
  CHECK_RESULT(soleguard_monitor_update(m, &s, &st), SOLEGUARD_RESULT_OK);
  CHECK_RESULT(soleguard_monitor_deinit(m), SOLEGUARD_RESULT_OK);
}

/* One phase of the trace: `samples` samples of one ground-reaction wrench; the state must have
 * settled to `want` by the end and stay there from the first sample that reached it. */
struct phase {
  const char *name;
  int samples;
  float force[3];
  float moment[3];
  SoleguardStateKind want;
  SoleguardSlipKind want_slip;
};

static uint32_t t_us;

static SoleguardStateKind current = SOLEGUARD_STATE_KIND_NO_CONTACT;

static SoleguardStatus run_phase(SoleguardMonitor *m, const struct phase *p) {
  SoleguardStatus st;
  memset(&st, 0, sizeof st);
  const SoleguardStateKind before = current;
  int reached = -1, left_after_reaching = 0;
  for (int i = 0; i < p->samples; i++) {
    SoleguardSample s = reading(t_us, p->force, p->moment);
    t_us += 1000;
    CHECK_RESULT(soleguard_monitor_update(m, &s, &st), SOLEGUARD_RESULT_OK);
    if (st.state.kind == p->want) {
      if (reached < 0) reached = i;
    } else if (reached >= 0) {
      left_after_reaching++;
    }
  }
  printf("%-22s %-10s from sample %2d  zmp=(%+.4f, %+.4f) m  margin=%+.3f  u_t=%.3f  u=%.3f  "
         "mu_req=%.3f\n",
         p->name, kind_name(st.state.kind), reached, (double)st.zmp[0], (double)st.zmp[1],
         (double)st.tip_margin_normalized, (double)st.translational_utilization,
         (double)st.utilization, (double)st.mu_required);
  CHECK(reached >= 0);
  CHECK(left_after_reaching == 0);
  CHECK(st.state.kind == p->want);
  CHECK(st.state.slip == p->want_slip);
  CHECK(st.state.fault == SOLEGUARD_FAULT_NONE);
  /* A slipping foot is warned about; without contact there is no forecast. */
  if (p->want == SOLEGUARD_STATE_KIND_SLIPPING) CHECK(st.slip_imminent == 1);
  if (p->want == SOLEGUARD_STATE_KIND_NO_CONTACT) {
    CHECK(st.slip_imminent == 0 && st.time_to_slip_s == SOLEGUARD_NO_FORECAST);
  }
  CHECK(st.time_to_slip_s == SOLEGUARD_NO_FORECAST || st.time_to_slip_s >= 0.0f);

  current = st.state.kind;

  /* The queue holds the transitions of this phase; the last one enters `want`. */
  SoleguardEvent ev, last;
  int events = 0;
  while (soleguard_monitor_pop_event(m, &ev) == SOLEGUARD_RESULT_OK) {
    last = ev;
    events++;
  }
  CHECK(events >= 1 || before == p->want);
  if (events >= 1) {
    CHECK(last.to.kind == p->want);
    CHECK(last.to.slip == p->want_slip);
    CHECK(last.t_us <= st.t_us);
  }
  return st;
}

static void trace(void) {
  SoleguardConfig c = paper_config();
  SoleguardMonitor *m = NULL;
  CHECK_RESULT(soleguard_monitor_init(&storage, sizeof storage, &c, &m, NULL), SOLEGUARD_RESULT_OK);
  if (m == NULL) return;

  /* ZMP at (0.01, 0) m: the ground moment about o is (py Fz, -px Fz, Mz). */
  const float px = 0.01f;
  const struct phase phases[] = {
      {"swing (no load)", 50, {0, 0, 0}, {0, 0, 0}, SOLEGUARD_STATE_KIND_NO_CONTACT,
       SOLEGUARD_SLIP_KIND_NONE},
      {"stance", 100, {0, 0, FZ}, {0, -px * FZ, 0}, SOLEGUARD_STATE_KIND_STABLE,
       SOLEGUARD_SLIP_KIND_NONE},
      {"yaw moment 15 N*m", 100, {0, 0, FZ}, {0, -px * FZ, 15.0f}, SOLEGUARD_STATE_KIND_SLIPPING,
       SOLEGUARD_SLIP_KIND_ROTATIONAL},
      {"stance again", 100, {0, 0, FZ}, {0, -px * FZ, 0}, SOLEGUARD_STATE_KIND_STABLE,
       SOLEGUARD_SLIP_KIND_NONE},
      {"push 130 N forward", 100, {130.0f, 0, FZ}, {0, -px * FZ, 0},
       SOLEGUARD_STATE_KIND_SLIPPING, SOLEGUARD_SLIP_KIND_TRANSLATIONAL},
      {"stance again", 100, {0, 0, FZ}, {0, -px * FZ, 0}, SOLEGUARD_STATE_KIND_STABLE,
       SOLEGUARD_SLIP_KIND_NONE},
      /* Unloading onto the toe: 120 N with the ZMP 0.14 m forward (My = 16.8 N*m, within the
       * sensor's 20 N*m full scale). */
      {"ZMP 0.14 m forward", 100, {0, 0, 120.0f}, {0, -0.14f * 120.0f, 0},
       SOLEGUARD_STATE_KIND_TIPPING, SOLEGUARD_SLIP_KIND_NONE},
  };
  SoleguardStatus st[sizeof phases / sizeof phases[0]];
  for (size_t i = 0; i < sizeof phases / sizeof phases[0]; i++) st[i] = run_phase(m, &phases[i]);

  /* The numbers behind the states. */
  CHECK_NEAR(st[1].force[2], FZ, 1e-3);
  CHECK_NEAR(st[1].zmp[0], px, 1e-5);
  CHECK_NEAR(st[1].zmp[1], 0.0f, 1e-6);
  CHECK_NEAR(st[1].tip_margin, RADIUS - px, 1e-4);
  CHECK_NEAR(st[1].tip_margin_normalized, 1.0f - px / RADIUS, 1e-3);
  CHECK(st[1].utilization < 0.1f);
  CHECK(st[2].utilization > 1.0f && st[2].coupled == 1);
  CHECK_NEAR(st[2].moment[2], 15.0f, 1e-4);
  CHECK_NEAR(st[2].translational_utilization, 0.0f, 1e-6);
  CHECK_NEAR(st[2].mu_required, st[2].utilization * MU, 1e-3);
  CHECK_NEAR(st[4].translational_utilization, 130.0f / (MU * FZ), 2e-3);
  CHECK(st[4].utilization >= st[4].translational_utilization - 1e-3f);
  CHECK_NEAR(st[6].zmp[0], 0.14f, 1e-5);
  CHECK_NEAR(st[6].tip_margin, RADIUS - 0.14f, 1e-5);
  CHECK(st[6].tip_margin < 0.0f);

  /* Bad samples: each is a defined fault state, never an error code. */
  SoleguardStatus f;
  const float load[3] = {0, 0, FZ}, flat[3] = {0, 0, 0};
  SoleguardSample s = reading(t_us, load, flat);
  s.force[0] = NAN;
  CHECK_RESULT(soleguard_monitor_update(m, &s, &f), SOLEGUARD_RESULT_OK);
  CHECK(f.state.kind == SOLEGUARD_STATE_KIND_FAULT && f.state.fault == SOLEGUARD_FAULT_NON_FINITE);
  s = reading(t_us, load, flat); /* the same time stamp again */
  CHECK_RESULT(soleguard_monitor_update(m, &s, &f), SOLEGUARD_RESULT_OK);
  CHECK(f.state.kind == SOLEGUARD_STATE_KIND_FAULT && f.state.fault == SOLEGUARD_FAULT_TIMESTAMP);
  t_us += 1000;
  s = reading(t_us, load, flat);
  s.saturated = 1;
  CHECK_RESULT(soleguard_monitor_update(m, &s, &f), SOLEGUARD_RESULT_OK);
  CHECK(f.state.kind == SOLEGUARD_STATE_KIND_FAULT && f.state.fault == SOLEGUARD_FAULT_SATURATED);
  CHECK(isfinite(f.zmp[0]) && isfinite(f.utilization) && isfinite(f.force[0]));
  printf("faults                 NON_FINITE, TIMESTAMP, SATURATED as expected: %s\n",
         failures == 0 ? "yes" : "no");

  /* Overflow: alternate fault / no-contact samples without draining; 8 events stay queued,
   * the rest are counted as dropped. */
  SoleguardEvent ev;
  while (soleguard_monitor_pop_event(m, &ev) == SOLEGUARD_RESULT_OK) {
  }
  uint32_t transitions = 0, dropped = 0, queued = 0;
  SoleguardState prev = f.state;
  for (int i = 0; i < 20; i++) {
    t_us += 1000;
    s = reading(t_us, flat, flat);
    if (i % 2 == 0) s.moment[2] = INFINITY;
    CHECK_RESULT(soleguard_monitor_update(m, &s, &f), SOLEGUARD_RESULT_OK);
    if (f.state.kind != prev.kind || f.state.fault != prev.fault) transitions++;
    prev = f.state;
  }
  CHECK_RESULT(soleguard_monitor_dropped_events(m, &dropped), SOLEGUARD_RESULT_OK);
  while (soleguard_monitor_pop_event(m, &ev) == SOLEGUARD_RESULT_OK) queued++;
  CHECK(queued == SOLEGUARD_EVENT_CAPACITY);
  CHECK(transitions > SOLEGUARD_EVENT_CAPACITY && dropped == transitions - queued);
  printf("event queue            %u transitions: %u queued, %u dropped (counted)\n",
         (unsigned)transitions, (unsigned)queued, (unsigned)dropped);

  /* Contact chatter (the load on and off every sample) becomes one persistent fault. */
  int chatter_from = -1, chatter_left = 0;
  for (int i = 0; i < 30; i++) {
    t_us += 1000;
    s = reading(t_us, (i % 2 == 0) ? load : flat, flat);
    CHECK_RESULT(soleguard_monitor_update(m, &s, &f), SOLEGUARD_RESULT_OK);
    if (f.state.kind == SOLEGUARD_STATE_KIND_FAULT && f.state.fault == SOLEGUARD_FAULT_CHATTER) {
      if (chatter_from < 0) chatter_from = i;
    } else if (chatter_from >= 0) {
      chatter_left++;
    }
  }
  CHECK(chatter_from >= 0 && chatter_from <= 5 && chatter_left == 0);
  printf("chatter                FAULT_CHATTER from sample %d, persistent: %s\n", chatter_from,
         chatter_left == 0 ? "yes" : "no");
  while (soleguard_monitor_pop_event(m, &ev) == SOLEGUARD_RESULT_OK) {
  }

  /* After a reset the next sample is judged as the first one. */
  CHECK_RESULT(soleguard_monitor_reset(m), SOLEGUARD_RESULT_OK);
  s = reading(t_us, load, flat); /* a repeated time stamp is fine right after a reset */
  CHECK_RESULT(soleguard_monitor_update(m, &s, &f), SOLEGUARD_RESULT_OK);
  CHECK(f.state.kind != SOLEGUARD_STATE_KIND_FAULT);
}

/* Each bundled trace through the C API: clean data, so no fault and no lost event; slip found
 * exactly in the traces where the exact model finds it. */
static void bundled(void) {
  for (int i = 0; i < BUNDLED_TRACES; i++) {
    const struct bundled_trace *b = &bundled_traces[i];
    SoleguardConfig c = paper_config();
    SoleguardConfigError why = SOLEGUARD_CONFIG_ERROR_NONE;
    SoleguardMonitor *m = NULL;
    c.sole_shape = b->sole_shape;
    c.sole_size[0] = b->sole_size[0];
    c.sole_size[1] = b->sole_size[1];
    c.mu = b->mu;
    c.mounting = b->mounting;
    CHECK_RESULT(soleguard_monitor_init(&storage, sizeof storage, &c, &m, &why),
                 SOLEGUARD_RESULT_OK);
    if (m == NULL) {
      printf("%s: config rejected, reason %u\n", b->name, (unsigned)why);
      continue;
    }
    uint32_t count[7] = {0}, slip_events = 0, events = 0, dropped = 1;
    float u_max = 0.0f, mu_req_max = 0.0f;
    for (size_t k = 0; k < b->len; k++) {
      const struct trace_row *r = &b->rows[k];
      SoleguardSample s;
      SoleguardStatus st;
      SoleguardEvent e;
      memset(&s, 0, sizeof s);
      s.t_us = r->t_us;
      memcpy(s.force, r->force, sizeof s.force);
      memcpy(s.moment, r->moment, sizeof s.moment);
      CHECK_RESULT(soleguard_monitor_update(m, &s, &st), SOLEGUARD_RESULT_OK);
      if (st.state.kind < 7) count[st.state.kind]++;
      if (st.utilization > u_max) u_max = st.utilization;
      if (st.mu_required > mu_req_max) mu_req_max = st.mu_required;
      while (soleguard_monitor_pop_event(m, &e) == SOLEGUARD_RESULT_OK) {
        events++;
        if (e.to.kind == SOLEGUARD_STATE_KIND_SLIPPING) slip_events++;
      }
    }
    CHECK_RESULT(soleguard_monitor_dropped_events(m, &dropped), SOLEGUARD_RESULT_OK);
    printf("%-22s %5u samples: no-contact %u, stable %u, tip-risk %u, tipping %u, slip-risk %u, "
           "slipping %u, fault %u; %u events (%u into SLIPPING); max u %.3f, max mu_req %.3f; "
           "slip expected: %s\n",
           b->name, (unsigned)b->len, (unsigned)count[0], (unsigned)count[1], (unsigned)count[2],
           (unsigned)count[3], (unsigned)count[4], (unsigned)count[5], (unsigned)count[6],
           (unsigned)events, (unsigned)slip_events, (double)u_max, (double)mu_req_max,
           b->slip_expected ? "yes" : "no");
    CHECK(count[SOLEGUARD_STATE_KIND_FAULT] == 0);
    CHECK(dropped == 0);
    CHECK(count[SOLEGUARD_STATE_KIND_STABLE] > 0);
    CHECK((count[SOLEGUARD_STATE_KIND_SLIPPING] > 0) == (b->slip_expected != 0));
    CHECK((slip_events > 0) == (b->slip_expected != 0));
  }
  printf("bundled traces         %d replayed\n", BUNDLED_TRACES);
}

int main(void) {
  printf("soleguard C API test (monitor storage %u bytes, alignment %u)\n",
         (unsigned)SOLEGUARD_MONITOR_SIZE, (unsigned)SOLEGUARD_MONITOR_ALIGN);
  error_paths();
  trace();
  bundled();
  printf("%s: %d checks, %d failed\n", failures ? "FAILED" : "PASSED", checks, failures);
  return failures ? 1 : 0;
}
