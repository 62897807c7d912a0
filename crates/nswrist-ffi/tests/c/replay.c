/* The C test of the cycle API, compiled by gcc against the static library
 * (.ci/suites.d/ffi.sh):
 *   replay SMC.csv TRACK.csv [KIND KIND.csv]... [--predictive DROPOUT.csv]
 *       replays the limb lengths of `nswrist simulate --scenario robot-smc` (the default
 *       configuration: the hierarchical sliding mode), of `--scenario robot-plan-track`
 *       (the tracking law with its plan, set key by key) and of `--scenario robot-smc
 *       --set controller.kind=KIND` for each KIND given (the law chosen by name, with its
 *       defaults) through nswrist_cycle_step and checks the commanded limb rates (and the
 *       estimate and stage) against the simulator's at every sample, to 1e-12. With
 *       --predictive, the same for a run of robot-smc with `sensor.fk = "predictive"` and
 *       dropouts (`sensor.dropout`, `sensor.dropout_burst`): the samples the simulator's
 *       sensor dropped go through nswrist_cycle_step_missing, and the fault flags must
 *       be the trace's. Then a closed loop in C on the predictive estimator (ideal limbs)
 *       through a burst of 20 missing readings and an outage that loses the estimate;
 *       then every error code; then the stack high-water mark of the replay on a painted
 *       thread stack.
 * Prints one line per check and "N passed, M failed"; exits 1 on any failure. */
#define _GNU_SOURCE
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "nswrist.h"

static int passed, failed;

static void check(int ok, const char *what) {
  if (ok) {
    passed++;
    printf("ok     %s\n", what);
  } else {
    failed++;
    printf("FAILED %s\n", what);
  }
}

enum { MAX_ROWS = 200000, MAX_COLS = 64 };
typedef struct {
  double t, d[2], rate[2], est[3], truth[3];
  int stage;
  /* The estimation columns (0 when the trace has none). */
  int missing, outlier, lost;
  unsigned prediction_only;
} Row;
static Row rows[MAX_ROWS];
static size_t n_rows;
static Row track_rows[MAX_ROWS];
static size_t n_track_rows;
static Row kind_rows[MAX_ROWS];
static size_t n_kind_rows;

/* The predictive estimator's settings of a scenario whose sensor has no noise: its
 * resolved `estimator.length_std` is the floor 1e-9 m (nswrist_sim::LENGTH_STD_FLOOR). */
static const double NOISELESS_LENGTH_STD = 1e-9;

static int column(char *header, const char *name) {
  int i = 0;
  for (char *tok = strtok(header, ",\n"); tok; tok = strtok(NULL, ",\n"), i++)
    if (strcmp(tok, name) == 0) return i;
  return -1;
}

static int load(const char *path, Row *rows, size_t *count) {
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  static char line[8192], copy[8192];
  if (!fgets(line, sizeof line, f)) return 0;
  const char *names[] = {"t",         "d1",       "d2",    "d1_dot", "d2_dot",
                         "alpha_est", "beta_est", "gamma_est",
                         "alpha",     "beta",     "gamma",
                         /* optional from here */
                         "stage", "reading_missing", "outlier_rejected", "estimate_lost", "prediction_only"};
  enum { N_NAMES = sizeof names / sizeof names[0], FIRST_OPTIONAL = 11 };
  int col[N_NAMES];
  for (int k = 0; k < N_NAMES; k++) {
    strcpy(copy, line);
    col[k] = column(copy, names[k]);
    /* A law without stages writes no stage column, a run without faults or the
     * predictive estimator no estimation columns. */
    if (col[k] < 0 && k < FIRST_OPTIONAL) {
      fprintf(stderr, "no column %s in %s\n", names[k], path);
      return 0;
    }
  }
  size_t n_rows = 0;
  while (n_rows < MAX_ROWS && fgets(line, sizeof line, f)) {
    double v[MAX_COLS];
    int i = 0;
    char *p = line;
    while (i < MAX_COLS) {
      char *end;
      v[i++] = strtod(p, &end);
      if (*end != ',') break;
      p = end + 1;
    }
    Row *r = &rows[n_rows++];
    r->t = v[col[0]];
    r->d[0] = v[col[1]];
    r->d[1] = v[col[2]];
    r->rate[0] = v[col[3]];
    r->rate[1] = v[col[4]];
    for (int k = 0; k < 3; k++) r->est[k] = v[col[5 + k]];
    for (int k = 0; k < 3; k++) r->truth[k] = v[col[8 + k]];
#define OPTIONAL(i) (col[i] < 0 ? 0 : v[col[i]])
    r->stage = (int)OPTIONAL(11);
    r->missing = (int)OPTIONAL(12);
    r->outlier = (int)OPTIONAL(13);
    r->lost = (int)OPTIONAL(14);
    r->prediction_only = (unsigned)OPTIONAL(15);
#undef OPTIONAL
  }
  fclose(f);
  *count = n_rows;
  return n_rows > 0;
}

/* The replay, run on a thread whose stack we painted. */
typedef struct {
  const Row *rows;
  size_t n_rows;
  int tracking; /* robot-plan-track's law and plan, else the default configuration */
  const char *kind; /* a law by name with its defaults (when not tracking), or NULL */
  int predictive;   /* the predictive estimator, missing readings as the trace flags them */
  double worst_rate, worst_estimate;
  size_t stage_mismatches, errors;
  size_t flag_mismatches, missing; /* fault flags unlike the trace's; samples missing */
  unsigned longest_prediction_only;
} Replay;

/* robot-plan-track's controller and plan, by their scenario keys. */
static int set_tracking(NswristConfig *c) {
  const struct {
    const char *key;
    double value;
  } numbers[] = {
      {"controller.k1", 5.0},   {"controller.k2", 60.0}, {"controller.k3", 20.0},
      {"controller.ki", 900.0}, {"controller.integral_limit", 1.0},
      {"plan.duration", 6.0},   {"plan.c", 1.0},         {"plan.v1_max", 1.0},
      {"plan.v2_max", 1.0},     {"plan.margin", 0.01},
  };
  int ok = nswrist_config_set_text(c, "controller.kind", "tracking") == NSWRIST_ERROR_OK;
  for (size_t i = 0; i < sizeof numbers / sizeof numbers[0]; i++)
    ok &= nswrist_config_set(c, numbers[i].key, numbers[i].value) == NSWRIST_ERROR_OK;
  return ok;
}

static void *replay(void *arg) {
  Replay *out = arg;
  const Row *rows = out->rows;
  size_t n_rows = out->n_rows;
  NswristConfig config;
  NswristCycle *cycle = NULL;
  nswrist_config_default(&config);
  if ((out->tracking && !set_tracking(&config)) ||
      (out->kind && nswrist_config_set_text(&config, "controller.kind", out->kind) != NSWRIST_ERROR_OK)) {
    out->errors++;
    return NULL;
  }
  if (out->predictive) {
    config.fk = NSWRIST_FK_PREDICTIVE;
    if (nswrist_config_set(&config, "estimator.length_std", NOISELESS_LENGTH_STD) != NSWRIST_ERROR_OK) {
      out->errors++;
      return NULL;
    }
  }
  if (nswrist_cycle_new(&config, &cycle) != NSWRIST_ERROR_OK) {
    out->errors++;
    return NULL;
  }
  for (size_t k = 0; k < n_rows; k++) {
    double rates[2];
    NswristStatus status;
    NswristError e = rows[k].missing ? nswrist_cycle_step_missing(cycle, rows[k].t, rates, &status)
                                     : nswrist_cycle_step(cycle, rows[k].t, rows[k].d, rates, &status);
    if (e != NSWRIST_ERROR_OK) {
      out->errors++;
      break;
    }
    for (int i = 0; i < 2; i++) {
      double dr = fabs(rates[i] - rows[k].rate[i]);
      if (!(dr <= out->worst_rate)) out->worst_rate = dr; /* NaN propagates */
    }
    for (int i = 0; i < 3; i++) {
      double de = fabs(status.estimate[i] - rows[k].est[i]);
      if (!(de <= out->worst_estimate)) out->worst_estimate = de;
    }
    if (status.stage != rows[k].stage) out->stage_mismatches++;
    if (status.reading_missing != rows[k].missing || status.outlier_rejected != rows[k].outlier ||
        status.estimate_lost != rows[k].lost || status.prediction_only != rows[k].prediction_only)
      out->flag_mismatches++;
    out->missing += status.reading_missing;
    if (status.prediction_only > out->longest_prediction_only) out->longest_prediction_only = status.prediction_only;
  }
  nswrist_cycle_free(cycle);
  return NULL;
}

/* The predictive estimator in a closed loop of ideal limbs (each reading is the last one
 * plus rate * Ts) from the default configuration's start (`start`: its limb lengths):
 * readings missing at samples `from` .. `from + count - 1`, through
 * nswrist_cycle_step_missing. Checks the flags sample by sample and that the estimate
 * converges to the goal; with a `lost_bound`, also that the estimate is lost during the
 * outage and that a lost estimate commands zero rates, not NaN. */
static void dropout_loop(const double start[2], size_t from, size_t count, double lost_bound) {
  char what[300];
  NswristConfig c;
  nswrist_config_default(&c);
  c.fk = NSWRIST_FK_PREDICTIVE;
  if (lost_bound > 0 && nswrist_config_set(&c, "estimator.lost_bound", lost_bound) != NSWRIST_ERROR_OK) {
    check(0, "config_set(estimator.lost_bound)");
    return;
  }
  NswristCycle *cycle = NULL;
  if (nswrist_cycle_new(&c, &cycle) != NSWRIST_ERROR_OK) {
    check(0, "cycle_new(fk = PREDICTIVE)");
    return;
  }
  double d[2] = {start[0], start[1]}, rates[2];
  NswristStatus s, before = {0};
  size_t errors = 0, flags_wrong = 0, lost = 0, lost_not_zero = 0, not_finite = 0, stage_moved = 0;
  double peak_uncertainty = 0, uncertainty_before = 0;
  const size_t n = 20000; /* 20 s */
  for (size_t k = 0; k < n; k++) {
    double t = (double)k * c.sample_time;
    int missing = k >= from && k < from + count;
    NswristError e = missing ? nswrist_cycle_step_missing(cycle, t, rates, &s) : nswrist_cycle_step(cycle, t, d, rates, &s);
    if (e != NSWRIST_ERROR_OK) {
      errors++;
      break;
    }
    if (!isfinite(rates[0]) || !isfinite(rates[1])) not_finite++;
    unsigned want_count = missing ? (unsigned)(k - from + 1) : 0;
    if (s.reading_missing != missing || s.outlier_rejected || s.prediction_only != want_count) flags_wrong++;
    if (k + 1 == from) {
      before = s;
      uncertainty_before = s.uncertainty;
    }
    if (s.uncertainty > peak_uncertainty) peak_uncertainty = s.uncertainty;
    if (s.estimate_lost) {
      lost++;
      if (rates[0] != 0.0 || rates[1] != 0.0 || s.euler_rates[0] != 0.0 || s.euler_rates[1] != 0.0) lost_not_zero++;
      if (s.stage != before.stage) stage_moved++;
    }
    d[0] += rates[0] * c.sample_time;
    d[1] += rates[1] * c.sample_time;
  }
  nswrist_cycle_free(cycle);
  double worst = 0;
  for (int i = 0; i < 3; i++)
    if (!(fabs(s.estimate[i]) <= worst)) worst = fabs(s.estimate[i]);
  snprintf(what, sizeof what, "dropout loop, %zu missing from sample %zu%s: every sample OK, rates finite", count, from,
           lost_bound > 0 ? " (small lost_bound)" : "");
  check(errors == 0 && not_finite == 0, what);
  snprintf(what, sizeof what,
           "dropout loop, %zu missing: reading_missing, prediction_only = 1..%zu then 0, no outlier (%zu samples wrong)",
           count, count, flags_wrong);
  check(flags_wrong == 0, what);
  snprintf(what, sizeof what, "dropout loop, %zu missing: uncertainty %.3g rad before, %.3g at its peak (grows)", count,
           uncertainty_before, peak_uncertainty);
  check(peak_uncertainty > uncertainty_before && uncertainty_before > 0, what);
  if (lost_bound > 0) {
    snprintf(what, sizeof what,
             "dropout loop, lost_bound %.3g rad: lost for %zu samples, rates and Euler rates exactly 0 there (%zu not), "
             "stage held (%zu moved)",
             lost_bound, lost, lost_not_zero, stage_moved);
    check(lost > 0 && lost < count + 10 && lost_not_zero == 0 && stage_moved == 0, what);
  } else {
    snprintf(what, sizeof what, "dropout loop, %zu missing: never lost (%zu samples)", count, lost);
    check(lost == 0, what);
  }
  snprintf(what, sizeof what, "dropout loop, %zu missing: converges, stage %d and |estimate| %.3g rad <= 1e-2 at 20 s", count,
           s.stage, worst);
  check(s.stage == 4 && worst <= 1e-2, what);
}

static void *idle(void *arg) {
  (void)arg;
  return NULL;
}

enum { STACK = 1 << 20, PAINT = 0xA5 };

/* Run `fn` on a painted stack; return the bytes it touched (high-water mark). */
static size_t high_water(void *(*fn)(void *), void *arg) {
  unsigned char *stack = aligned_alloc(4096, STACK);
  if (!stack) return 0;
  memset(stack, PAINT, STACK);
  pthread_attr_t attr;
  pthread_t th;
  pthread_attr_init(&attr);
  pthread_attr_setstack(&attr, stack, STACK);
  if (pthread_create(&th, &attr, fn, arg) != 0) return 0;
  pthread_join(th, NULL);
  pthread_attr_destroy(&attr);
  size_t untouched = 0;
  while (untouched < STACK && stack[untouched] == PAINT) untouched++;
  free(stack);
  return STACK - untouched;
}

static void error_codes(void) {
  char what[200];
  NswristConfig good, c;
  NswristCycle *cycle = (NswristCycle *)&good; /* must be overwritten with NULL */
  double readings[2] = {0.3, 0.3}, rates[2] = {-7.0, -7.0};
  NswristStatus status;

  check(nswrist_config_default(NULL) == NSWRIST_ERROR_NULL_POINTER, "config_default(NULL) -> NULL_POINTER");
  check(nswrist_config_default(&good) == NSWRIST_ERROR_OK, "config_default -> OK");
  check(nswrist_cycle_new(NULL, &cycle) == NSWRIST_ERROR_NULL_POINTER && cycle == NULL,
        "cycle_new(NULL config) -> NULL_POINTER, *out = NULL");
  check(nswrist_cycle_new(&good, NULL) == NSWRIST_ERROR_NULL_POINTER, "cycle_new(out = NULL) -> NULL_POINTER");
  c = good;
  check(nswrist_config_set(&c, "controller.k1", NAN) == NSWRIST_ERROR_NOT_FINITE, "config_set(k1 = NaN) -> NOT_FINITE");
  check(nswrist_config_set(NULL, "controller.k1", 1) == NSWRIST_ERROR_NULL_POINTER, "config_set(NULL) -> NULL_POINTER");
  check(nswrist_config_set(&c, "sample_time", 1) == NSWRIST_ERROR_INVALID_PARAMETER,
        "config_set(sample_time: not a controller or plan key) -> INVALID_PARAMETER");
  check(nswrist_config_set_text(&c, "controller.kind", NULL) == NSWRIST_ERROR_NULL_POINTER,
        "config_set_text(text = NULL) -> NULL_POINTER");
  check(nswrist_abi_version() == NSWRIST_ABI_VERSION, "abi_version() == NSWRIST_ABI_VERSION of the header");
  check(NSWRIST_COMMAND_EXACT == NSWRIST_COMMAND_SECANT && NSWRIST_COMMAND_JACOBIAN == NSWRIST_COMMAND_TANGENT,
        "the rate commands' names before ABI 3 are the same values");

  struct {
    const char *name;
    void (*edit)(NswristConfig *);
    NswristError want;
  } cases[] = {
#define EDIT(body) ({ void f(NswristConfig *x) { body; } f; })
      {"start alpha = inf", EDIT(x->start[0] = INFINITY), NSWRIST_ERROR_NOT_FINITE},
      {"base joint at the centre", EDIT(x->base_joints[0][0] = 0; x->base_joints[0][1] = 0; x->base_joints[0][2] = 0),
       NSWRIST_ERROR_INVALID_GEOMETRY},
      {"coincident platform joints", EDIT(memcpy(x->platform_joints[1], x->platform_joints[0], sizeof x->platform_joints[0])),
       NSWRIST_ERROR_INVALID_GEOMETRY},
      {"controller.k3 = -1", EDIT(nswrist_config_set(x, "controller.k3", -1)), NSWRIST_ERROR_INVALID_PARAMETER},
      {"sample_time = 0", EDIT(x->sample_time = 0), NSWRIST_ERROR_INVALID_PARAMETER},
      {"controller.c = 2 (beyond pi/2)", EDIT(nswrist_config_set(x, "controller.c", 2)), NSWRIST_ERROR_INVALID_PARAMETER},
      {"controller.kind = sliding (no such law)", EDIT(nswrist_config_set_text(x, "controller.kind", "sliding")),
       NSWRIST_ERROR_INVALID_PARAMETER},
      {"controller.phi on the hierarchical law (no such key)", EDIT(nswrist_config_set(x, "controller.phi", 0.1)),
       NSWRIST_ERROR_INVALID_PARAMETER},
      {"tracking without a plan", EDIT(nswrist_config_set_text(x, "controller.kind", "tracking")),
       NSWRIST_ERROR_INVALID_PARAMETER},
      {"super-twisting-smc with disturbance_bound = 5 above k3 = k4 = 1",
       EDIT(nswrist_config_set_text(x, "controller.kind", "super-twisting-smc");
            nswrist_config_set(x, "controller.disturbance_bound", 5)),
       NSWRIST_ERROR_INVALID_PARAMETER},
      {"controller.disturbance_bound on implicit-smc (no such key)",
       EDIT(nswrist_config_set_text(x, "controller.kind", "implicit-smc");
            nswrist_config_set(x, "controller.disturbance_bound", 0.1)),
       NSWRIST_ERROR_INVALID_PARAMETER},
      {"setting_count = 99 (not written by the setters)", EDIT(x->setting_count = 99), NSWRIST_ERROR_INVALID_PARAMETER},
      {"fk = -1 (no such method)", EDIT(*(int *)&x->fk = -1), NSWRIST_ERROR_INVALID_PARAMETER},
      {"fk = 3 (no such method)", EDIT(*(int *)&x->fk = 3), NSWRIST_ERROR_INVALID_PARAMETER},
      {"estimator.gate with the incremental FK", EDIT(nswrist_config_set(x, "estimator.gate", 20)),
       NSWRIST_ERROR_INVALID_PARAMETER},
      {"predictive, estimator.lost_bound = 2 (beyond 1 rad)",
       EDIT(x->fk = NSWRIST_FK_PREDICTIVE; nswrist_config_set(x, "estimator.lost_bound", 2)), NSWRIST_ERROR_INVALID_PARAMETER},
      {"predictive, estimator.gates (no such key)",
       EDIT(x->fk = NSWRIST_FK_PREDICTIVE; nswrist_config_set(x, "estimator.gates", 20)), NSWRIST_ERROR_INVALID_PARAMETER},
      {"actuator_lag = -1e-3", EDIT(x->actuator_lag = -1e-3), NSWRIST_ERROR_INVALID_PARAMETER},
      {"actuator_rate_limit = NaN", EDIT(x->actuator_rate_limit = NAN), NSWRIST_ERROR_NOT_FINITE},
      {"actuator_delay = 33 (beyond 32)", EDIT(x->actuator_delay = 33), NSWRIST_ERROR_INVALID_PARAMETER},
      {"sensor_delay = 33 (beyond 32)", EDIT(x->sensor_delay = 33), NSWRIST_ERROR_INVALID_PARAMETER},
      {"stroke [0.5, 0.2]", EDIT(x->stroke[0] = 0.5; x->stroke[1] = 0.2), NSWRIST_ERROR_INVALID_PARAMETER},
      {"start alpha = 1.2 > c", EDIT(x->start[0] = 1.2), NSWRIST_ERROR_INFEASIBLE_START},
      {"discontinuous from alpha = goal (sigma undefined)",
       EDIT(nswrist_config_set_text(x, "controller.kind", "discontinuous"); x->start[0] = 0), NSWRIST_ERROR_INFEASIBLE_START},
      {"goal beta = -1.1 < -c", EDIT(x->goal[1] = -1.1), NSWRIST_ERROR_INFEASIBLE_START},
      {"stroke [0.15, 0.2] misses the start", EDIT(x->stroke[1] = 0.2), NSWRIST_ERROR_INFEASIBLE_START},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    c = good;
    cases[i].edit(&c);
    cycle = (NswristCycle *)&good;
    NswristError e = nswrist_cycle_new(&c, &cycle);
    snprintf(what, sizeof what, "cycle_new(%s) -> %d (%s), want %d", cases[i].name, e, nswrist_error_message(e),
             cases[i].want);
    check(e == cases[i].want && cycle == NULL, what);
  }

  check(nswrist_cycle_new(&good, &cycle) == NSWRIST_ERROR_OK && cycle != NULL, "cycle_new(defaults) -> OK");
  check(nswrist_cycle_step(NULL, 0, readings, rates, &status) == NSWRIST_ERROR_NULL_POINTER, "step(NULL cycle) -> NULL_POINTER");
  check(nswrist_cycle_step(cycle, 0, NULL, rates, &status) == NSWRIST_ERROR_NULL_POINTER, "step(NULL readings) -> NULL_POINTER");
  check(nswrist_cycle_step(cycle, 0, readings, NULL, &status) == NSWRIST_ERROR_NULL_POINTER, "step(NULL rates) -> NULL_POINTER");
  check(nswrist_cycle_step_missing(NULL, 0, rates, &status) == NSWRIST_ERROR_NULL_POINTER,
        "step_missing(NULL cycle) -> NULL_POINTER");
  check(nswrist_cycle_step_missing(cycle, 0, NULL, &status) == NSWRIST_ERROR_NULL_POINTER,
        "step_missing(NULL rates) -> NULL_POINTER");
  check(nswrist_cycle_step_missing(cycle, INFINITY, rates, &status) == NSWRIST_ERROR_NOT_FINITE && rates[0] == -7.0,
        "step_missing(t = inf) -> NOT_FINITE, rates untouched");
  check(nswrist_cycle_step(cycle, NAN, readings, rates, &status) == NSWRIST_ERROR_NOT_FINITE && rates[0] == -7.0,
        "step(t = NaN) -> NOT_FINITE, rates untouched");
  readings[1] = NAN;
  check(nswrist_cycle_step(cycle, 0, readings, rates, NULL) == NSWRIST_ERROR_NOT_FINITE, "step(reading NaN) -> NOT_FINITE");
  /* The first sample is the known start; a second one 0.2 m away cannot be followed. */
  readings[0] = 0.3;
  readings[1] = 0.3;
  check(nswrist_cycle_step(cycle, 0, readings, rates, NULL) == NSWRIST_ERROR_OK, "step(first sample) -> OK");
  readings[0] = 0.55;
  readings[1] = 0.1;
  NswristError e = nswrist_cycle_step(cycle, 1e-3, readings, rates, NULL);
  snprintf(what, sizeof what, "step(readings jump by 0.2 m) -> %d (%s), want ESTIMATOR_FAILED", e, nswrist_error_message(e));
  check(e == NSWRIST_ERROR_ESTIMATOR_FAILED, what);
  nswrist_cycle_free(cycle);
  nswrist_cycle_free(NULL);
  check(1, "cycle_free(NULL) returns");

  for (int code = 0; code <= 8; code++) {
    const char *m = nswrist_error_message(code);
    snprintf(what, sizeof what, "error_message(%d) = \"%s\"", code, m ? m : "(null)");
    check(m && strlen(m) > 1 && strcmp(m, "unknown error code") != 0, what);
  }
  check(strcmp(nswrist_error_message(99), "unknown error code") == 0, "error_message(99) = unknown error code");
  check(strcmp(nswrist_error_message(-1), "unknown error code") == 0, "error_message(-1) = unknown error code");
}

static void report(const Replay *r, const char *name) {
  char what[300];
  snprintf(what, sizeof what, "replay %s: every sample returns OK", name);
  check(r->errors == 0, what);
  snprintf(what, sizeof what, "replay %s, %zu samples: worst |rate - simulator's| = %.3g m/s <= 1e-12", name, r->n_rows,
           r->worst_rate);
  check(r->worst_rate <= 1e-12, what);
  snprintf(what, sizeof what, "replay %s: worst |estimate - simulator's| = %.3g rad <= 1e-12", name, r->worst_estimate);
  check(r->worst_estimate <= 1e-12, what);
  snprintf(what, sizeof what, "replay %s: stage equal at every sample (%zu mismatches)", name, r->stage_mismatches);
  check(r->stage_mismatches == 0, what);
  snprintf(what, sizeof what, "replay %s: fault flags equal to the trace's at every sample (%zu mismatches)", name,
           r->flag_mismatches);
  check(r->flag_mismatches == 0, what);
}

/* The robot loop's bound on the estimate error in `nswrist validate`
 * (nswrist_validate::checks::robot_loop::ESTIMATE_ERROR). robot-smc's sine disturbance
 * is a rate bias the filter only estimates: its error is well above an undisturbed
 * loop's. */
static const double ESTIMATE_BOUND = 1e-3;

/* The predictive replay beyond the common checks: readings did drop, in bursts, and the
 * loop still converged (the trace's truth within robot-smc's band of 1e-2 rad at the end,
 * and the estimate within ESTIMATE_BOUND of it). */
static void report_dropouts(const Replay *r, const Row *rows, size_t n, const char *name) {
  char what[300];
  snprintf(what, sizeof what, "replay %s: %zu samples missing, the longest run on the prediction alone %u samples", name,
           r->missing, r->longest_prediction_only);
  check(r->missing > 0 && r->longest_prediction_only > 1, what);
  const Row *last = &rows[n - 1];
  double from_goal = 0, estimate_error = 0;
  for (int i = 0; i < 3; i++) {
    if (!(fabs(last->truth[i]) <= from_goal)) from_goal = fabs(last->truth[i]);
    if (!(fabs(last->est[i] - last->truth[i]) <= estimate_error)) estimate_error = fabs(last->est[i] - last->truth[i]);
  }
  snprintf(what, sizeof what, "replay %s: converges, |truth| %.3g rad <= 1e-2 and |estimate - truth| %.3g rad <= %g at t = %g s",
           name, from_goal, estimate_error, ESTIMATE_BOUND, last->t);
  check(from_goal <= 1e-2 && estimate_error <= ESTIMATE_BOUND, what);
}

int main(int argc, char **argv) {
  char what[200];
  if (argc < 3 || argc % 2 == 0 || !load(argv[1], rows, &n_rows) || !load(argv[2], track_rows, &n_track_rows)) {
    fprintf(stderr,
            "usage: replay SMC.csv TRACK.csv [KIND KIND.csv]... [--predictive DROPOUT.csv] (the robot-smc and "
            "robot-plan-track traces of nswrist simulate, robot-smc's with --set controller.kind=KIND, and with "
            "sensor.fk=predictive and dropouts)\n");
    return 2;
  }
  Replay r = {.rows = rows, .n_rows = n_rows};
  size_t stack = high_water(replay, &r);
  size_t base = high_water(idle, NULL);
  report(&r, "robot-smc (hierarchical-smc)");
  Replay track = {.rows = track_rows, .n_rows = n_track_rows, .tracking = 1};
  replay(&track);
  report(&track, "robot-plan-track (tracking)");
  for (int a = 3; a + 1 < argc; a += 2) {
    if (!load(argv[a + 1], kind_rows, &n_kind_rows)) {
      snprintf(what, sizeof what, "load %s", argv[a + 1]);
      check(0, what);
      continue;
    }
    if (strcmp(argv[a], "--predictive") == 0) {
      Replay dropouts = {.rows = kind_rows, .n_rows = n_kind_rows, .predictive = 1};
      replay(&dropouts);
      const char *name = "robot-smc with the predictive estimator and dropouts";
      report(&dropouts, name);
      report_dropouts(&dropouts, kind_rows, n_kind_rows, name);
      continue;
    }
    Replay law = {.rows = kind_rows, .n_rows = n_kind_rows, .kind = argv[a]};
    replay(&law);
    snprintf(what, sizeof what, "robot-smc with controller.kind = %s", argv[a]);
    report(&law, what);
  }
  /* A burst of 20 missing readings at 2 s, in stage S2; then an outage of 2 s at 3 s with
   * a lost_bound the prediction passes. */
  dropout_loop(rows[0].d, 2000, 20, 0);
  dropout_loop(rows[0].d, 3000, 2000, 1e-4);
  error_codes();
  snprintf(what, sizeof what, "stack high-water mark of the replay thread %zu B, of an idle thread %zu B: the cycle adds %zu B (< 64 KiB)",
           stack, base, stack - base);
  check(stack > base && stack - base < 65536, what);
  printf("%d passed, %d failed\n", passed, failed);
  return failed ? 1 : 0;
}
