/* Checks both C99 failure-set programs share (failure_set_c_test.c, combination_failure_c_test.c):
 * the commands of one allocation in configuration k against its rules. */
#ifndef THRUSTLUT_TESTS_FAILURE_C_CHECKS_H_
#define THRUSTLUT_TESTS_FAILURE_C_CHECKS_H_

#include <math.h>
#include <stdio.h>

#include "thrustlut/runtime.h"

/* Relative to the demand's scale (the grid's extent): exact up to round-off. */
static const double kFailureForceTolerance = 1e-9;

/* The commands cmd[0 .. n-1] (mounting frames of `mount`, positions px, py) of configuration k
 * (active_row: 1 when a thruster works): a failed thruster exactly zero thrust and held, the
 * commands' force equal to `produced`, and to tau when the status is ok. Prints each failure
 * (prefixed `who`) and returns how many there were. */
static int check_configured_commands(const char* who, int k, int n, const thrustlut_command* cmd,
                                     const signed char* active_row, const double* mount, const double* px,
                                     const double* py, const double tau[3], const double produced[3],
                                     thrustlut_status status, const double scale[3]) {
  double f[3] = {0.0, 0.0, 0.0};
  int i, a, bad = 0;
  for (i = 0; i < n; ++i) {
    const double fx = cos(mount[i]) * cmd[i].tx - sin(mount[i]) * cmd[i].ty;
    const double fy = sin(mount[i]) * cmd[i].tx + cos(mount[i]) * cmd[i].ty;
    f[0] += fx;
    f[1] += fy;
    f[2] += -py[i] * fx + px[i] * fy;
    if (!active_row[i] && !(cmd[i].tx == 0.0 && cmd[i].ty == 0.0 && cmd[i].thrust == 0.0 && cmd[i].speed == 0.0 &&
                            cmd[i].held == 1)) {
      fprintf(stderr, "%s: FAIL configuration %d: failed thruster %d commanded (%g, %g), held %d\n", who, k, i,
              cmd[i].tx, cmd[i].ty, cmd[i].held);
      ++bad;
    }
  }
  for (a = 0; a < 3; ++a) {
    if (!(fabs(f[a] - produced[a]) <= kFailureForceTolerance * scale[a])) {
      fprintf(stderr, "%s: FAIL configuration %d axis %d: %g vs produced %g\n", who, k, a, f[a], produced[a]);
      ++bad;
    }
    if (status == THRUSTLUT_OK && !(fabs(f[a] - tau[a]) <= kFailureForceTolerance * scale[a])) {
      fprintf(stderr, "%s: FAIL configuration %d axis %d: %g vs tau %g\n", who, k, a, f[a], tau[a]);
      ++bad;
    }
  }
  return bad;
}

#endif /* THRUSTLUT_TESTS_FAILURE_C_CHECKS_H_ */
