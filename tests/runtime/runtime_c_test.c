/* The C API (thrustlut/runtime.h) from C99, on the paper table's generated C header: statuses,
 * exact force (X, Y from the mount angles, N from the paper layout's positions), sectors, shaft
 * speeds, validation. Exits non-zero on the first failure. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "kajiwara2009.h"
#include "thrustlut/runtime.h"

static int failures = 0;
#define CHECK(cond, ...)                                     \
  do {                                                       \
    if (!(cond)) {                                           \
      fprintf(stderr, "runtime_c_test: FAIL %s: ", #cond);   \
      fprintf(stderr, __VA_ARGS__);                          \
      fprintf(stderr, "\n");                                 \
      ++failures;                                            \
    }                                                        \
  } while (0)

/* Paper 001 §3.1 positions (not stored in the table's runtime arrays). */
static const double kX[3] = {-0.8660254037844386, -0.8660254037844386, 1.0};
static const double kY[3] = {0.5, -0.5, 0.0};
static const double kForceTolerance = 1e-12; /* relative; exact by A V2 = 0 up to round-off */

static void check_force(const thrustlut_table* t, const double tau[3], const thrustlut_command* cmd) {
  double f[3] = {0.0, 0.0, 0.0};
  int i;
  for (i = 0; i < t->thrusters; ++i) {
    const double a = t->mount_angle[i];
    const double fx = cos(a) * cmd[i].tx - sin(a) * cmd[i].ty;
    const double fy = sin(a) * cmd[i].tx + cos(a) * cmd[i].ty;
    f[0] += fx;
    f[1] += fy;
    f[2] += -kY[i] * fx + kX[i] * fy;
  }
  {
    const double norm = sqrt(tau[0] * tau[0] + tau[1] * tau[1] + tau[2] * tau[2]);
    const double err = sqrt((f[0] - tau[0]) * (f[0] - tau[0]) + (f[1] - tau[1]) * (f[1] - tau[1]) +
                            (f[2] - tau[2]) * (f[2] - tau[2]));
    CHECK(err <= kForceTolerance * norm, "force error %g for tau (%g, %g, %g)", err, tau[0], tau[1], tau[2]);
  }
}

int main(void) {
  const thrustlut_table table = thrustlut_kajiwara2009_table();
  thrustlut_allocator alloc;
  thrustlut_command cmd[THRUSTLUT_MAX_THRUSTERS];
  const char* why = NULL;
  const char* field = NULL;
  const char* rule = NULL;
  long index = 0;
  int k, i;

  CHECK(thrustlut_table_validate(&table, &field, &rule, &index) == 0, "%s: %s", field, rule);
  CHECK(thrustlut_allocator_init(&alloc, &table, -1.0, &why) == 0, "%s", why);
  CHECK(thrustlut_thrusters(&alloc) == 3, "thrusters = %d", thrustlut_thrusters(&alloc));

  for (k = 0; k < 2000; ++k) {
    const double s = (k % 7 == 0) ? 50.0 : 1.0;
    const double tau[3] = {s * sin(0.3 * k), s * cos(0.7 * k), s * sin(1.1 * k + 0.2)};
    double produced[3];
    const thrustlut_status st = thrustlut_allocate(&alloc, tau, cmd, produced);
    CHECK(st == (s > 1.0 ? THRUSTLUT_SCALED : THRUSTLUT_OK), "status %s at k = %d", thrustlut_status_name(st), k);
    check_force(&table, tau, cmd);
    check_force(&table, produced, cmd);
    for (i = 0; i < 3; ++i) {
      CHECK(fabs(cmd[i].theta) <= table.max_swing[i] + 1e-12, "thruster %d theta %g outside", i, cmd[i].theta);
      CHECK(fabs(cmd[i].thrust - hypot(cmd[i].tx, cmd[i].ty)) <= 1e-15 * (1.0 + cmd[i].thrust), "thrust");
      CHECK(fabs(cmd[i].speed - sqrt(cmd[i].thrust / table.thrust_coefficient[i])) <= 1e-15 * (1.0 + cmd[i].speed),
            "speed");
    }
  }
  {
    const double tau[3] = {0.2, -0.4, 0.1};
    CHECK(thrustlut_allocate_pinv(&alloc, tau, cmd) == THRUSTLUT_OK, "pinv status");
    check_force(&table, tau, cmd);
  }
  {
    const double tau[3] = {NAN, 0.0, 0.0};
    CHECK(thrustlut_allocate(&alloc, tau, cmd, NULL) == THRUSTLUT_INVALID, "NaN must be invalid");
    for (i = 0; i < 3; ++i) CHECK(cmd[i].thrust == 0.0 && cmd[i].held == 1, "invalid: zero thrust, held");
  }
  CHECK(strcmp(thrustlut_status_name(THRUSTLUT_SCALED), "scaled") == 0, "status name");
  CHECK(strcmp(thrustlut_status_name(THRUSTLUT_INFEASIBLE), "infeasible") == 0, "status name");
  CHECK(strcmp(thrustlut_status_name(THRUSTLUT_SATURATED), "saturated") == 0, "status name");
  CHECK(thrustlut_set_idle_thrust(&alloc, -1.0) != 0, "negative idle thrust accepted");
  CHECK(thrustlut_set_idle_thrust(&alloc, 0.0) == 0, "zero idle thrust refused");
  {
    thrustlut_table bad = table;
    bad.saturation = 7;
    CHECK(thrustlut_table_validate(&bad, &field, &rule, &index) != 0, "bad saturation code accepted");
    CHECK(strcmp(field, "saturation_policy") == 0, "field %s", field);
    CHECK(thrustlut_allocator_init(&alloc, &bad, -1.0, &why) != 0, "bad table accepted");
    CHECK(thrustlut_thrusters(&alloc) == 0, "failed init must leave no table");
  }
  {
    /* A declared size larger than its buffer is refused before anything is read. */
    thrustlut_table bad = table;
    bad.size_n = table.size_n + 1;
    CHECK(thrustlut_table_validate(&bad, &field, &rule, &index) != 0, "size beyond the buffer accepted");
    CHECK(strcmp(field, "grid/N") == 0, "field %s", field);
    CHECK(strcmp(rule, "declared size does not match the buffer length") == 0, "rule %s", rule);
    bad = table;
    bad.T_length = table.T_length - 1;
    CHECK(thrustlut_table_validate(&bad, &field, &rule, &index) != 0, "short T buffer accepted");
    CHECK(strcmp(field, "table/T") == 0, "field %s", field);
  }
  if (failures == 0) printf("runtime_c_test: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
