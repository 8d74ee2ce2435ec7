/* Minimal C controller through the C API: the table from the generated C header (myship.h). */
#include <stdio.h>

#include "myship.h"
#include "thrustlut/runtime.h"

int main(void) {
  const thrustlut_table table = thrustlut_myship_table();
  thrustlut_allocator alloc;
  thrustlut_command cmd[THRUSTLUT_MAX_THRUSTERS];
  const char* why = NULL;
  const double demands[4][3] = {{120.0, 0.0, 0.0}, {0.0, 80.0, 500.0}, {-50.0, 30.0, -2000.0}, {900.0, 0.0, 0.0}};
  int k, i;
  if (thrustlut_allocator_init(&alloc, &table, -1.0, &why) != 0) {
    fprintf(stderr, "table invalid: %s\n", why);
    return 1;
  }
  for (k = 0; k < 4; ++k) {
    const thrustlut_status status = thrustlut_allocate(&alloc, demands[k], cmd, NULL);
    printf("tau = (%8.1f, %8.1f, %8.1f)  %s\n", demands[k][0], demands[k][1], demands[k][2],
           thrustlut_status_name(status));
    for (i = 0; i < thrustlut_thrusters(&alloc); ++i) {
      printf("  thruster %d     thrust %8.3f  swing %8.4f rad  azimuth %8.4f rad  speed %8.4f\n", i + 1,
             cmd[i].thrust, cmd[i].theta, cmd[i].azimuth, cmd[i].speed);
    }
  }
  return 0;
}
