/* The failure set of combination sets' generated C header from C99
 * (docs/capability.md#layouts-with-forbidden-zones-or-wide-sectors): the refit MSS OSV (forbidden
 * zones), one combination set per configuration. The set it returns initialises the C API's
 * allocator; in every configuration the failed thrusters get exactly zero thrust at a held angle,
 * the commands give the force reported, an `ok` answer gives tau exactly, the answer names a table
 * of the active set, and the consequence analysis (asked in the intact configuration) sets bit k
 * only where configuration k's own allocation saturates. Fixed seed; exits non-zero on failure. */
#include <math.h>
#include <stdio.h>

#include "mss_osv_refit_failures.h"
#include "thrustlut/runtime.h"
#include "failure_c_checks.h"

#define COUNT THRUSTLUT_FAILURE_SET_MSS_OSV_REFIT_FAILURES_CONFIGURATIONS
#define N THRUSTLUT_FAILURE_SET_MSS_OSV_REFIT_FAILURES_THRUSTERS
#define TABLES THRUSTLUT_FAILURE_SET_MSS_OSV_REFIT_FAILURES_TABLES

static int failures = 0;
#define CHECK(cond, ...)                                                 \
  do {                                                                   \
    if (!(cond)) {                                                       \
      fprintf(stderr, "combination_failure_c_test: FAIL %s: ", #cond);   \
      fprintf(stderr, __VA_ARGS__);                                      \
      fprintf(stderr, "\n");                                             \
      if (++failures > 20) return 1;                                     \
    }                                                                    \
  } while (0)

static unsigned long long state = 20261224ULL; /* fixed seed */
static double uniform(void) {                  /* [-1, 1), a 64-bit LCG (Knuth's MMIX constants) */
  state = state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(state >> 11) / 4503599627370496.0 - 1.0;
}

/* About 0.6 MB: static storage, as a controller would keep it. */
static thrustlut_combination_configuration_allocator alloc;

int main(void) {
  thrustlut_table tables[TABLES];
  thrustlut_table_set sets[COUNT];
  const thrustlut_combination_failure_set set = thrustlut_mss_osv_refit_failures_failure_set(tables, sets);
  thrustlut_command cmd[THRUSTLUT_MAX_THRUSTERS];
  const double* px;
  const double* py;
  const char* why = 0;
  double scale[3];
  int k, s, a, ok_answers = 0, lost_in[COUNT] = {0};
  thrustlut_mss_osv_refit_failures_positions(&px, &py);
  CHECK(set.count == COUNT && set.thrusters == N, "count %d thrusters %d", set.count, set.thrusters);
  CHECK(sets[0].count == THRUSTLUT_FAILURE_SET_MSS_OSV_REFIT_FAILURES_CONFIGURATION_0_COMBINATIONS, "intact: %d tables",
        sets[0].count);
  CHECK(thrustlut_combination_configuration_allocator_init(&alloc, &set, -1.0, -1.0, &why) == 0, "init: %s",
        why ? why : "?");
  if (failures) return 1;
  /* The shell tables' axis scales S (tables[0], the intact set's first table). */
  for (a = 0; a < 3; ++a) scale[a] = tables[0].scale[a];
  for (s = 0; s < 2000; ++s) {
    /* Up to the grid's scale per axis, at a random overall size: inside and beyond capacity. */
    const double size = fabs(uniform());
    const double tau[3] = {size * scale[0] * uniform(), size * scale[1] * uniform(), size * scale[2] * uniform()};
    unsigned long lost, want = 0;
    CHECK(thrustlut_set_combination_configuration(&alloc, 0) == 0, "back to intact");
    lost = thrustlut_combination_consequence(&alloc, tau, 0);
    for (k = 0; k < COUNT; ++k) {
      double produced[3];
      int combination = -2;
      thrustlut_status status;
      CHECK(thrustlut_set_combination_configuration(&alloc, k) == 0, "configuration %d", k);
      CHECK(thrustlut_combination_configuration(&alloc) == k, "active %d, want %d",
            thrustlut_combination_configuration(&alloc), k);
      status = thrustlut_allocate_combination_configured(&alloc, tau, cmd, produced, &combination);
      CHECK(combination >= 0 && combination < sets[k].count, "configuration %d: combination %d of %d", k, combination,
            sets[k].count);
      if (status == THRUSTLUT_SATURATED || status == THRUSTLUT_INFEASIBLE) want |= 1UL << k;
      if (status == THRUSTLUT_OK) ++ok_answers;
      /* Commands are in each unit's own mounting frame (the layout's mount angles). */
      failures += check_configured_commands("combination_failure_c_test", k, N, cmd, set.active + k * N,
                                            sets[0].mount_angle, px, py, tau, produced, status, scale);
      if (failures > 20) return 1;
    }
    for (k = 0; k < COUNT; ++k) lost_in[k] += (int)((lost >> k) & 1UL);
    CHECK((lost & ~want) == 0, "sample %d: consequence %lx, the configurations' own answers %lx", s, lost, want);
  }
  for (k = 0; k < COUNT; ++k) {
    CHECK(lost_in[k] > 20 && lost_in[k] < 1980, "configuration %d: %d of 2000 lost", k, lost_in[k]);
  }
  CHECK(ok_answers > 1000, "only %d exact answers", ok_answers);
  CHECK(thrustlut_set_combination_configuration(&alloc, COUNT) != 0, "configuration %d accepted", COUNT);
  if (failures) return 1;
  printf("combination_failure_c_test: 2000 samples x %d configurations passed (lost: %d %d %d %d %d; %d exact answers)\n",
         COUNT, lost_in[0], lost_in[1], lost_in[2], lost_in[3], lost_in[4], ok_answers);
  return 0;
}
