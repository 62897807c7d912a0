/* Real-time figures of nswrist_cycle_step, from C against the static library:
 *   bench [CYCLES]   (default 1000000)
 * The cycle runs the default configuration (robot-smc) with ideal actuators (each reading
 * is the last plus rate * Ts), restarted every 10 000 samples so that every sample
 * belongs to a run through S1..S4 (new/free are outside the timed region). Each call is
 * timed alone with clock_gettime(CLOCK_MONOTONIC); the timer's own cost (an empty pair,
 * measured the same way) is printed beside it and not subtracted. Run it pinned:
 *   taskset -c 1 ./bench */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "nswrist.h"

static int cmp(const void *a, const void *b) {
  long x = *(const long *)a, y = *(const long *)b;
  return (x > y) - (x < y);
}

static long ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1000000000L + t.tv_nsec;
}

static void report(const char *what, long *d, size_t n) {
  qsort(d, n, sizeof *d, cmp);
  printf("%-22s median %5ld ns  p99.9 %6ld ns  p99.99 %6ld ns  worst %7ld ns  (%zu samples)\n", what, d[n / 2],
         d[(size_t)(n * 0.999)], d[(size_t)(n * 0.9999)], d[n - 1], n);
}

int main(int argc, char **argv) {
  size_t n = argc > 1 ? strtoul(argv[1], NULL, 10) : 1000000;
  const size_t run = 10000;
  long *d = malloc(n * sizeof *d), *empty = malloc(n * sizeof *empty);
  if (!d || !empty || n < 10) return 2;
  NswristConfig config;
  nswrist_config_default(&config);
  NswristCycle *cycle = NULL;
  /* The limb lengths at the start pose (d1, d2 of robot-smc's trace at t = 0). */
  double start[2] = {0.36846571790053856, 0.21196941627031243};
  double readings[2], rates[2];
  NswristStatus status;
  for (size_t k = 0; k < n; k++) {
    if (k % run == 0) {
      nswrist_cycle_free(cycle);
      if (nswrist_cycle_new(&config, &cycle) != NSWRIST_ERROR_OK) return 1;
      readings[0] = start[0];
      readings[1] = start[1];
    }
    double t = (double)(k % run) * config.sample_time;
    long t0 = ns();
    NswristError e = nswrist_cycle_step(cycle, t, readings, rates, &status);
    long t1 = ns();
    if (e != NSWRIST_ERROR_OK) {
      fprintf(stderr, "step %zu: %s\n", k, nswrist_error_message(e));
      return 1;
    }
    d[k] = t1 - t0;
    readings[0] += rates[0] * config.sample_time;
    readings[1] += rates[1] * config.sample_time;
  }
  nswrist_cycle_free(cycle);
  for (size_t k = 0; k < n; k++) {
    long t0 = ns();
    long t1 = ns();
    empty[k] = t1 - t0;
  }
  report("nswrist_cycle_step", d, n);
  report("timer alone", empty, n);
  return 0;
}
