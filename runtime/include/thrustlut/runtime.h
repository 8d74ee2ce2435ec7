/* thrustlut runtime, C API (C99): the same allocator as thrustlut/allocator.hpp, for controllers
 * written in C. Link thrustlut::runtime_c. No heap, no I/O, no globals: the caller owns every object.
 *
 *   thrustlut_allocator alloc;
 *   const char* why;
 *   if (thrustlut_allocator_init(&alloc, &table, -1.0, &why) != 0) { report(why); }
 *   thrustlut_command cmd[THRUSTLUT_MAX_THRUSTERS];
 *   const double tau[3] = {X, Y, N};
 *   double produced[3];  (the force the commands give; NULL if not wanted)
 *   thrustlut_status s = thrustlut_allocate(&alloc, tau, cmd, produced);
 *
 * A table comes from a generated C header (`thrustlut generate --c-header`) or from any code that
 * fills thrustlut_table with pointers to the arrays (layout documented in thrustlut/table_view.hpp).
 * A combination set (forbidden zones, wide sectors) has thrustlut_combination_allocator_*, a failure
 * set thrustlut_configuration_allocator_*; their generated C headers fill the set descriptions.
 */
#ifndef THRUSTLUT_RUNTIME_H_
#define THRUSTLUT_RUNTIME_H_

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define THRUSTLUT_MAX_THRUSTERS 16
#define THRUSTLUT_TABLE_FORMAT_VERSION 2
/* Bytes of opaque allocator state; checked against the C++ object at compile time. */
#define THRUSTLUT_ALLOCATOR_BYTES 1024
/* Failure sets (thrustlut/configuration_allocator.hpp): most configurations, and the bytes of the
 * opaque state of an allocator over them. */
#define THRUSTLUT_MAX_CONFIGURATIONS 17
#define THRUSTLUT_CONFIGURATION_ALLOCATOR_BYTES 16384
/* Combination sets (thrustlut/combination_allocator.hpp): most tables, and the bytes of the opaque
 * state of an allocator over them. */
#define THRUSTLUT_MAX_COMBINATIONS 16
#define THRUSTLUT_COMBINATION_ALLOCATOR_BYTES 32768
/* Failure sets of combination sets (thrustlut/combination_configuration_allocator.hpp): the bytes
 * of the opaque state of an allocator over them (about 0.6 MB: give it static storage). */
#define THRUSTLUT_COMBINATION_CONFIGURATION_ALLOCATOR_BYTES 655360

/* Non-owning description of a table; every array row-major, last index fastest. Every array is
 * followed by its buffer's length in elements (`<array>_length`); validation checks the sizes
 * against these lengths before reading any element and refuses a mismatch ("declared size does not
 * match the buffer length"). A NULL optional array has length 0. */
typedef struct thrustlut_table {
  int thrusters; /* n, 2..16 */
  int size_x, size_y, size_n;
  const double* axis_x; /* [size_x] strictly increasing */
  size_t axis_x_length;
  const double* axis_y; /* [size_y] */
  size_t axis_y_length;
  const double* axis_n; /* [size_n] */
  size_t axis_n_length;
  const double* T;      /* [size_x][size_y][size_n][2n] mounting-frame forces */
  size_t T_length;
  const signed char* status; /* [size_x][size_y][size_n] (0 optimal, 1 infeasible, 2 saturated) or NULL */
  size_t status_length;
  const double* A;           /* [3][2n] allocation matrix */
  size_t A_length;
  const double* P;           /* [2n][3] its pseudoinverse */
  size_t P_length;
  const double* mount_angle; /* [n] rad */
  size_t mount_angle_length;
  const double* max_swing;   /* [n] rad */
  size_t max_swing_length;
  const double* thrust_coefficient; /* [n] */
  size_t thrust_coefficient_length;
  const double* max_thrust;  /* [n] > 0, HUGE_VAL = unlimited; or NULL (all unlimited) */
  size_t max_thrust_length;
  const double* idle_thrust; /* [n] >= 0 absolute deadband; or NULL (none) */
  size_t idle_thrust_length;
  int saturation;            /* 0 direction, 1 yaw-first, 2 least-squares (box tables) */
  /* Grid kind shells (grid_kind 1): nodes [6][face_points][face_points][shell_count]; size_x/y/n
   * and axis_x/y/n are then not used. Box tables: grid_kind 0 and the rest 0 / NULL. */
  int grid_kind;
  int face_points;
  const double* face_axis;   /* [face_points], -1 .. 1 */
  size_t face_axis_length;
  int shell_count;
  const double* shells;      /* [shell_count] cube-norm levels */
  size_t shells_length;
  const double* scale;       /* [3] S_X, S_Y, S_N */
  size_t scale_length;
  /* Bias shells (grid_kind 2, objective biased without thrust limits): the shell geometry of kind 1
   * with `shells` the levels kappa of (|tau| : b), 0 .. 1 .. 2. Other kinds: not used (set 0). */
  double bias_reference;     /* b_ref > 0, force units */
  double bias_level;         /* >= 0, the level an allocator starts with (thrustlut_set_bias) */
  /* Thruster types: [n] 0 azimuth, 1 tunnel, 2 azimuth-360, 3 fixed (thrust >= 0 on its mount axis:
   * a tunnel that does not reverse), or NULL (every thruster an azimuth;
   * then both arrays below NULL and every length 0). Tunnels: the largest reverse thrust (> 0) and
   * the reverse efficiency (> 0: reverse thrust is k e n|n|); other types 0 and 1. */
  const signed char* type;
  size_t type_length;
  const double* max_reverse_thrust;
  size_t max_reverse_thrust_length;
  const double* reverse_efficiency;
  size_t reverse_efficiency_length;
  /* Capacity shells (grid_kind 3, every thruster limited): the shell geometry of kind 1 with
   * `shells` the fractions 0 < rho_1 < ... < rho_K = 1 of each direction's capacity, and the
   * capacity c > 0 of every face node. Other kinds: NULL, 0. */
  const double* capacity;    /* [6][face_points][face_points] */
  size_t capacity_length;
} thrustlut_table;

typedef enum thrustlut_status {
  THRUSTLUT_OK = 0,         /* tau inside the grid box, optimal nodes: force exact */
  THRUSTLUT_SCALED = 1,     /* no thrust limits, tau outside the box, scaled in and back: still exact */
  THRUSTLUT_INVALID = 2,    /* NaN or infinity in tau: zero thrust, angles held */
  THRUSTLUT_INFEASIBLE = 3, /* an infeasible table node was used: forces projected into the sectors */
  THRUSTLUT_SATURATED = 4,  /* beyond capacity: limits held, the policy's force is in `produced` */
  THRUSTLUT_DEADBAND = 5    /* a thruster below its idle thrust (or held idle) was commanded 0: see `produced` */
} thrustlut_status;

typedef struct thrustlut_command {
  double tx, ty;  /* mounting-frame force */
  double thrust;  /* |T~|; a tunnel's is T~x with its sign (negative: reverse), a fixed unit's T~x >= 0 */
  double theta;   /* swing angle relative to the mount, rad (0 for a tunnel) */
  double azimuth; /* absolute direction, rad, (-pi, pi] */
  double speed;   /* shaft speed sqrt(T/k); a tunnel's is signed (reverse: T = k e n|n|) */
  int held;       /* 1 when the angle was held (idle thruster or invalid input); an azimuth's thrust is then 0 */
  int idle;       /* 1 when the thrust was below idle_thrust and commanded 0 */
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

/* Table allocation; fills cmd[0 .. thrusters-1]. If `produced` is not NULL it receives the force
 * (X, Y, N) the commands' thrusts and angles produce (A~ T~), whatever the status: tau when the
 * status is OK or SCALED, the saturation policy's answer when SATURATED, the projected commands'
 * force when INFEASIBLE (for the controller's anti-windup). */
thrustlut_status thrustlut_allocate(thrustlut_allocator* alloc, const double tau[3],
                                    thrustlut_command* cmd, double produced[3]);

/* Pseudoinverse allocation (no sector) with the same command conversion. */
thrustlut_status thrustlut_allocate_pinv(thrustlut_allocator* alloc, const double tau[3],
                                         thrustlut_command* cmd);

/* Number of thrusters of an initialised allocator (0 if not initialised). */
int thrustlut_thrusters(const thrustlut_allocator* alloc);

/* Sets the absolute deadband (force units, >= 0) applied to every thruster beside each one's
 * idle_thrust. Returns 0, or non-zero (unchanged) when the value is negative or not finite. */
int thrustlut_set_idle_thrust(thrustlut_allocator* alloc, double idle_thrust);

/* Bias-shell tables: sets the run-time bias level (force units, >= 0; negative = the table's
 * level) and its fade (0 = none; else the bias falls linearly to 0 at this cube norm
 * max_a |tau_a| / S_a of the demand). Returns 0, or non-zero (unchanged) for another table kind,
 * a NaN or infinite level, or a negative or infinite fade. */
int thrustlut_set_bias(thrustlut_allocator* alloc, double level, double fade);

/* ---- Failure sets (docs/capability.md#failure-tables): the intact table and one per redundancy
 * group failure. Configuration 0 is intact; a configuration without authority has no table. */
typedef struct thrustlut_failure_set {
  int count;                      /* configurations, 1..THRUSTLUT_MAX_CONFIGURATIONS */
  const thrustlut_table* tables;  /* [count]; ignored where authority is 0 */
  int thrusters;                  /* n of the intact layout */
  const signed char* active;      /* [count][n]: 1 when thruster i works in configuration k */
  const signed char* authority;   /* [count]: 1 when configuration k has a table */
  /* Optional (NULL: none): the exact utilisation of every node of every box table with authority,
   * configuration after configuration (docs/capability.md#consequence-analysis). */
  const double* utilisation;
  size_t utilisation_length;
} thrustlut_failure_set;

typedef struct thrustlut_configuration_allocator {
  union {
    double align_;
    unsigned char bytes_[THRUSTLUT_CONFIGURATION_ALLOCATOR_BYTES];
  } storage_;
} thrustlut_configuration_allocator;

/* Validates the set and initialises `alloc` in configuration 0; the arrays must outlive it.
 * Returns 0 on success; otherwise non-zero and *why (if not NULL) a static text. */
int thrustlut_configuration_allocator_init(thrustlut_configuration_allocator* alloc, const thrustlut_failure_set* set,
                                           double idle_fraction, const char** why);
/* Switches to configuration k (bounded time, no heap). Returns 0, or non-zero (unchanged) for a k
 * out of range. */
int thrustlut_set_configuration(thrustlut_configuration_allocator* alloc, int k);
/* The active configuration (-1 if not initialised). */
int thrustlut_configuration(const thrustlut_configuration_allocator* alloc);
/* Allocation in the active configuration: cmd[0 .. n-1] for the intact layout's thrusters, a
 * failed one zero thrust at its held angle; the status words as thrustlut_allocate's. */
thrustlut_status thrustlut_allocate_configured(thrustlut_configuration_allocator* alloc, const double tau[3],
                                               thrustlut_command* cmd, double produced[3]);
/* Consequence analysis: bit k set when configuration k could not give tau (one table lookup per
 * configuration, nothing changed). *worst_margin (if not NULL): min over failure configurations
 * of 1 - rho (box tables with utilisation: 1 - its blend), NaN unless every failure table has
 * capacity shells or utilisation. */
unsigned long thrustlut_consequence(const thrustlut_configuration_allocator* alloc, const double tau[3],
                                    double* worst_margin);

/* ---- Combination sets (docs/allocation.md#combinations): a layout with forbidden zones or a
 * sector wider than 90 deg, as one convex table per retained combination of pieces. The commands
 * are in each thruster's own mounting frame (mount_angle below). */
typedef struct thrustlut_table_set {
  int count;                      /* tables, 1..THRUSTLUT_MAX_COMBINATIONS */
  const thrustlut_table* tables;  /* [count], one per combination */
  int thrusters;                  /* n, as every table's */
  const double* mount_angle;      /* [n] the layout's own mount angles, rad */
  const signed char* combination; /* [count][n] piece index per thruster (0 for a convex unit) */
  const double* weight;           /* [n] objective weights w_i > 0; NULL: all 1 */
  const double* swing_weight;     /* [n] swing weights s_i > 0; NULL: all 1 */
} thrustlut_table_set;

typedef struct thrustlut_combination_allocator {
  union {
    double align_;
    unsigned char bytes_[THRUSTLUT_COMBINATION_ALLOCATOR_BYTES];
  } storage_;
} thrustlut_combination_allocator;

/* Validates the set (every table as thrustlut_allocator_init does, then the set's rules) and
 * initialises `alloc`; the arrays must outlive it. idle_fraction as thrustlut_allocator_init's;
 * hysteresis in [0, 0.5] (negative: the default 0.05; 0: the stateless best). Returns 0 on
 * success; otherwise non-zero and *why (if not NULL) a static text. */
int thrustlut_combination_allocator_init(thrustlut_combination_allocator* alloc, const thrustlut_table_set* set,
                                         double idle_fraction, double hysteresis, const char** why);
/* Allocation from the set: cmd[0 .. n-1] in each thruster's own mounting frame; the status words
 * as thrustlut_allocate's. */
thrustlut_status thrustlut_allocate_combination(thrustlut_combination_allocator* alloc, const double tau[3],
                                                thrustlut_command* cmd, double produced[3]);
/* The combination the last allocation chose (-1 before the first, or if not initialised). */
int thrustlut_combination(const thrustlut_combination_allocator* alloc);
/* Combination switches since initialisation. */
long thrustlut_combination_switches(const thrustlut_combination_allocator* alloc);

/* ---- Failure sets of combination sets (docs/capability.md#layouts-with-forbidden-zones-or-wide-sectors):
 * a layout with forbidden zones or wide sectors, one combination set per configuration. */
typedef struct thrustlut_combination_failure_set {
  int count;                       /* configurations, 1..THRUSTLUT_MAX_CONFIGURATIONS */
  const thrustlut_table_set* sets; /* [count]; ignored where authority is 0 */
  int thrusters;                   /* n of the intact layout */
  const signed char* active;       /* [count][n]: 1 when thruster i works in configuration k */
  const signed char* authority;    /* [count]: 1 when configuration k has a set */
  /* Optional (NULL: none): the exact utilisation of every node of every box table (shell tables
   * take none), configuration after configuration, each set's tables in order. */
  const double* utilisation;
  size_t utilisation_length;
} thrustlut_combination_failure_set;

typedef struct thrustlut_combination_configuration_allocator {
  union {
    double align_;
    unsigned char bytes_[THRUSTLUT_COMBINATION_CONFIGURATION_ALLOCATOR_BYTES];
  } storage_;
} thrustlut_combination_configuration_allocator;

/* Validates the set and initialises `alloc` in configuration 0; the arrays must outlive it.
 * idle_fraction and hysteresis as thrustlut_combination_allocator_init's. Returns 0 on success;
 * otherwise non-zero and *why (if not NULL) a static text. */
int thrustlut_combination_configuration_allocator_init(thrustlut_combination_configuration_allocator* alloc,
                                                       const thrustlut_combination_failure_set* set,
                                                       double idle_fraction, double hysteresis, const char** why);
/* Switches to configuration k (bounded time, no heap; the new set starts without a current
 * combination). Returns 0, or non-zero (unchanged) for a k out of range. */
int thrustlut_set_combination_configuration(thrustlut_combination_configuration_allocator* alloc, int k);
/* The active configuration (-1 if not initialised). */
int thrustlut_combination_configuration(const thrustlut_combination_configuration_allocator* alloc);
/* Allocation in the active configuration: cmd[0 .. n-1] for the intact layout's thrusters in
 * their own mounting frames, a failed one zero thrust at its held angle; *combination (if not
 * NULL): the active set's table it was served from (-1: none). */
thrustlut_status thrustlut_allocate_combination_configured(thrustlut_combination_configuration_allocator* alloc,
                                                           const double tau[3], thrustlut_command* cmd,
                                                           double produced[3], int* combination);
/* Consequence analysis as thrustlut_consequence's: bit k set when no table of configuration k's
 * set shows tau attainable; *worst_margin (if not NULL) as there. */
unsigned long thrustlut_combination_consequence(const thrustlut_combination_configuration_allocator* alloc,
                                                const double tau[3], double* worst_margin);

/* "ok", "scaled", "invalid", "infeasible", "saturated", "deadband". */
const char* thrustlut_status_name(thrustlut_status status);

#ifdef __cplusplus
}
#endif

#endif /* THRUSTLUT_RUNTIME_H_ */
