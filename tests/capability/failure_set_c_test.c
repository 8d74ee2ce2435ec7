/* The failure set's generated C header from C99 (docs/capability.md#failure-tables): the set it
 * returns initialises the C API's configuration allocator; in every configuration the failed
 * thrusters get exactly zero thrust at a held angle, an unsaturated answer gives tau exactly, and
 * the consequence analysis (asked in the intact configuration) sets bit k only where configuration
 * k's own allocation saturates (the set stores its box tables' node utilisations, so the analysis
 * proves some saturated tau attainable: it may clear such a bit, never set one the table does not). Fixed seed; exits non-zero on the first failures. */
#include <math.h>
#include <stdio.h>

#include "mss_osv_360_failures.h"
#include "thrustlut/runtime.h"
#include "failure_c_checks.h"

#define COUNT THRUSTLUT_FAILURE_SET_MSS_OSV_360_FAILURES_CONFIGURATIONS
#define N THRUSTLUT_FAILURE_SET_MSS_OSV_360_FAILURES_THRUSTERS

static int failures = 0;
#define CHECK(cond, ...)                                          \
  do {                                                            \
    if (!(cond)) {                                                \
      fprintf(stderr, "failure_set_c_test: FAIL %s: ", #cond);    \
      fprintf(stderr, __VA_ARGS__);                               \
      fprintf(stderr, "\n");                                      \
      if (++failures > 20) return 1;                              \
    }                                                             \
  } while (0)

static unsigned long long state = 20261218ULL; /* fixed seed */
static double uniform(void) {                  /* [-1, 1), a 64-bit LCG (Knuth's MMIX constants) */
  state = state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(state >> 11) / 4503599627370496.0 - 1.0;
}

int main(void) {
  thrustlut_table tables[COUNT];
  const thrustlut_failure_set set = thrustlut_mss_osv_360_failures_failure_set(tables);
  thrustlut_configuration_allocator alloc;
  thrustlut_command cmd[THRUSTLUT_MAX_THRUSTERS];
  const double* px;
  const double* py;
  const char* why = 0;
  double scale[3];
  int k, s, a, ok_answers = 0, cleared = 0, lost_in[COUNT] = {0};
  thrustlut_mss_osv_360_failures_positions(&px, &py);
  CHECK(set.count == COUNT && set.thrusters == N, "count %d thrusters %d", set.count, set.thrusters);
  CHECK(set.utilisation != 0 && set.utilisation_length > 0, "the header holds no utilisation");
  CHECK(thrustlut_mss_osv_360_failures_configuration_name(0) != 0, "no name for the intact configuration");
  CHECK(thrustlut_mss_osv_360_failures_configuration_name(COUNT) == 0, "a name beyond the last configuration");
  CHECK(thrustlut_configuration_allocator_init(&alloc, &set, -1.0, &why) == 0, "init: %s", why ? why : "?");
  if (failures) return 1;
  for (a = 0; a < 3; ++a) {
    const thrustlut_table* t = &tables[0];
    const double* axis = a == 0 ? t->axis_x : (a == 1 ? t->axis_y : t->axis_n);
    const int size = a == 0 ? t->size_x : (a == 1 ? t->size_y : t->size_n);
    scale[a] = fabs(axis[0]) > fabs(axis[size - 1]) ? fabs(axis[0]) : fabs(axis[size - 1]);
  }
  for (s = 0; s < 2000; ++s) {
    /* Up to 60 % of the grid's extent per axis, at a random overall size: inside and beyond the
     * failure tables' capacity. */
    const double size = 0.6 * fabs(uniform());
    const double tau[3] = {size * scale[0] * uniform(), size * scale[1] * uniform(), size * scale[2] * uniform()};
    unsigned long lost, want = 0;
    CHECK(thrustlut_set_configuration(&alloc, 0) == 0, "back to intact");
    lost = thrustlut_consequence(&alloc, tau, 0);
    for (k = 0; k < COUNT; ++k) {
      double produced[3];
      thrustlut_status status;
      CHECK(thrustlut_set_configuration(&alloc, k) == 0, "configuration %d", k);
      CHECK(thrustlut_configuration(&alloc) == k, "active %d, want %d", thrustlut_configuration(&alloc), k);
      status = thrustlut_allocate_configured(&alloc, tau, cmd, produced);
      if (status == THRUSTLUT_SATURATED || status == THRUSTLUT_INFEASIBLE) want |= 1UL << k;
      if (status == THRUSTLUT_OK) ++ok_answers;
      failures += check_configured_commands("failure_set_c_test", k, N, cmd, set.active + k * N, tables[0].mount_angle,
                                            px, py, tau, produced, status, scale);
      if (failures > 20) return 1;
    }
    for (k = 0; k < COUNT; ++k) lost_in[k] += (int)((lost >> k) & 1UL);
    CHECK((lost & ~want) == 0, "sample %d: consequence %lx, the configurations' own answers %lx", s, lost, want);
    cleared += lost != want ? 1 : 0;
  }
  /* The samples cover both sides of the failure tables' capacity. */
  for (k = 0; k < COUNT; ++k) {
    CHECK(lost_in[k] > 20 && lost_in[k] < 1980, "configuration %d: %d of 2000 lost", k, lost_in[k]);
  }
  CHECK(ok_answers > 1000, "only %d exact answers", ok_answers);
  CHECK(thrustlut_set_configuration(&alloc, COUNT) != 0, "configuration %d accepted", COUNT);
  if (failures) return 1;
  CHECK(cleared > 0, "the utilisation bound never proved a saturated tau attainable");
  if (failures) return 1;
  printf("failure_set_c_test: 2000 samples x %d configurations passed (lost: %d %d %d %d; %d exact answers; %d samples "
         "where the bound cleared a saturated configuration)\n",
         COUNT, lost_in[0], lost_in[1], lost_in[2], lost_in[3], ok_answers, cleared);
  return 0;
}
