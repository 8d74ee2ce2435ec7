/* thrustlut runtime, C API (C99): the same allocator as thrustlut/allocator.hpp, for controllers
 * written in C. Link thrustlut::runtime_c. No heap, no I/O, no globals: the caller owns every object.
 *
 *   thrustlut_allocator alloc;
 *   const char* why;
 *   const double idle_fraction = -1.0;  // < 0: the default, 1e-9 (docs/allocation.md#thruster-command)
 *   if (thrustlut_allocator_init(&alloc, &table, idle_fraction, &why) != 0) { report(why); }
 *   thrustlut_command cmd[THRUSTLUT_MAX_THRUSTERS];
 *   const double tau[3] = {X, Y, N};
 *   thrustlut_status s = thrustlut_allocate(&alloc, tau, cmd);
 *
 * A table comes from a generated C header (`thrustlut generate --c-header`) or from any code that
 * fills thrustlut_table with pointers to the arrays (layout documented in thrustlut/table_view.hpp).
 */
#ifndef THRUSTLUT_RUNTIME_H_
#define THRUSTLUT_RUNTIME_H_

#ifdef __cplusplus
extern "C" {
#endif

#define THRUSTLUT_MAX_THRUSTERS 16
#define THRUSTLUT_TABLE_FORMAT_VERSION 1
/* Bytes of opaque allocator state; checked against the C++ object at compile time. */
#define THRUSTLUT_ALLOCATOR_BYTES 512

/* Non-owning description of a table; every array row-major, last index fastest. */
typedef struct thrustlut_table {
  int thrusters; /* n, 2..16 */
  int null_dim;  /* m = 2n - 3 */
  int size_x, size_y, size_n;
  const double* axis_x; /* [size_x] strictly increasing */
  const double* axis_y; /* [size_y] */
  const double* axis_n; /* [size_n] */
  const double* c;      /* [size_x][size_y][size_n][null_dim] */
  const signed char* status; /* [size_x][size_y][size_n] (0 optimal, 1 infeasible) or NULL */
  const double* P;           /* [2n][3] */
  const double* V2;          /* [2n][null_dim] */
  const double* mount_angle; /* [n] rad */
  const double* max_swing;   /* [n] rad */
  const double* thrust_coefficient; /* [n] */
} thrustlut_table;

typedef enum thrustlut_status {
  THRUSTLUT_OK = 0,        /* tau inside the grid box */
  THRUSTLUT_SCALED = 1,    /* tau outside the box, scaled in and back: still exact */
  THRUSTLUT_INVALID = 2,   /* NaN or infinity in tau: zero thrust, angles held */
  THRUSTLUT_INFEASIBLE = 3 /* an infeasible table node was used */
} thrustlut_status;

typedef struct thrustlut_command {
  double tx, ty;  /* mounting-frame force */
  double thrust;  /* |T~| */
  double theta;   /* swing angle relative to the mount, rad */
  double azimuth; /* absolute direction, rad, (-pi, pi] */
  double speed;   /* shaft speed sqrt(T/k) */
  int held;       /* 1 when the angle was held (idle thruster or invalid input) */
} thrustlut_command;

/* Opaque, caller-owned allocator state. */
typedef struct thrustlut_allocator {
  union {
    double align_;
    unsigned char bytes_[THRUSTLUT_ALLOCATOR_BYTES];
  } storage_;
} thrustlut_allocator;

/* Checks a table once. Returns 0 when valid; otherwise non-zero and (each pointer may be NULL)
 * *field names the array ("table/c", "grid/X", ...), *rule the violated rule (static texts) and
 * *index the flat index of the offending element (-1 when not element-specific). */
int thrustlut_table_validate(const thrustlut_table* table, const char** field, const char** rule,
                             long* index);

/* Validates `table` and initialises `alloc`; the arrays the table points to must outlive `alloc`.
 * idle_fraction < 0 selects the default (1e-9). Returns 0 on success; otherwise non-zero and, if
 * `why` is not NULL, *why points to a static text naming the violated rule. */
int thrustlut_allocator_init(thrustlut_allocator* alloc, const thrustlut_table* table,
                             double idle_fraction, const char** why);

/* Table allocation; fills cmd[0 .. thrusters-1]. */
thrustlut_status thrustlut_allocate(thrustlut_allocator* alloc, const double tau[3],
                                    thrustlut_command* cmd);

/* Pseudoinverse allocation (no sector) with the same command conversion. */
thrustlut_status thrustlut_allocate_pinv(thrustlut_allocator* alloc, const double tau[3],
                                         thrustlut_command* cmd);

/* Number of thrusters of an initialised allocator (0 if not initialised). */
int thrustlut_thrusters(const thrustlut_allocator* alloc);

/* "ok", "scaled", "invalid", "infeasible". */
const char* thrustlut_status_name(thrustlut_status status);

#ifdef __cplusplus
}
#endif

#endif /* THRUSTLUT_RUNTIME_H_ */
