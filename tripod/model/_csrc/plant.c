/* The compiled plant of the tripod: RK4 steps of the full constrained model with its actuators,
 * servos, end-stops and events, for one plant or a batch, the GIL released.
 *
 * The physics of one acceleration is the generated function tripod_plant_accel (tripod_gen.c,
 * from tripod.model.codegen); this file holds what is not an expression: the fixed-step RK4 of
 * tripod.closed_chain.integrators.rk4_step, the voltage-saturation count, the force averaging
 * and the events of tripod.sim.Plant (end-stop crossings with the same crossing-time rule, servo
 * range, loop residual above the tolerance, non-finite state, singular dynamics), in the same
 * order of operations as the Python plant (the rounding may differ: setup.py builds with
 * -freciprocal-math).
 *
 * Python interface (module tripod.model._ctripod), every array a C-contiguous float64 (int32
 * for the event outputs) buffer of the stated size, checked; a wrong buffer raises, never
 * crashes:
 *
 *   accel(q[16], v[16], u[3], targets[3], p_tree, p_loops, p_plant, a_out[16], eff_out[6])
 *       -> pivot (float)
 *   residual(q[16], p_tree_full, p_loops_full, out[10]) -> None
 *   reduced_id_batch(n, q[n,12], v[n,12], a[n,12], p_tree[n,..], p_loops[n,18], xi[n,3],
 *                    F_out[n,3], threads) -> None: the rod forces of the reduced model's
 *       inverse dynamics (the compensating controller's model), the GIL released
 *   compensating_batch(n, l[n,3], dl[n,3], grid[n,9], mid[n,9], p_ctrl[7], p_tree, p_loops,
 *                      xi[3], u_out[n,3], ok_out[n] (int32), threads) -> None: the voltages
 *       of the compensating law with the reduced model (tripod.control.compensating_batch), the GIL
 *       released; the model's numbers are shared by the batch
 *   Stepper(n, q[n,16], v[n,16], t[n], u[n,3], targets[n,3], p_tree[n,..], p_loops[n,..],
 *           p_plant[n,..], p_tree_full[n,..], p_loops_full[n,..], limits[n,5], dt, threads,
 *           event[n] (int32, in/out), event_real[n,3] (t, value, margin), event_index[n]
 *           (int32), saturations[n] (int32, in/out), forces[n,3], torques[n,3], steps[n]
 *           (int32, in/out)): a batch's buffers acquired once, with
 *       step(u, targets_or_None, n_sub, check_stopped) -> 0 stepped, 1 a plant is stopped,
 *       2 the command is not a checked-finite float64 (n, 3) array (nothing done), and
 *       advance(n_sub) (the commands already in the buffers); see Stepper below
 *
 * Event codes: 0 none, 1 end_stop, 2 servo_range, 3 constraint, 4 non_finite, 5 singular
 * (tripod.sim.events.EVENT_KINDS, offset by one). A plant whose event is set is not stepped.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <limits.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "tripod_dispatch.h"
#include "tripod_layout.h"

typedef long long casadi_int;
int tripod_plant_accel(const double** arg, double** res, casadi_int* iw, double* w, int mem);
int tripod_plant_accel_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw,
                            casadi_int* sz_w);
int tripod_residual(const double** arg, double** res, casadi_int* iw, double* w, int mem);
int tripod_residual_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw,
                         casadi_int* sz_w);
int tripod_reduced_id(const double** arg, double** res, casadi_int* iw, double* w, int mem);
int tripod_reduced_id_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw,
                           casadi_int* sz_w);
int tripod_compensating(const double** arg, double** res, casadi_int* iw, double* w, int mem);
int tripod_compensating_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw,
                             casadi_int* sz_w);

typedef int (*GenFn)(const double** arg, double** res, casadi_int* iw, double* w, int mem);

/* The generated functions every call goes through: the generic build, or the AVX2+FMA one
 * (set_code; chosen at import when the processor has AVX2 and FMA, unless the environment
 * variable TRIPOD_GENERIC_CODE is set to a non-empty value other than 0). Set only with the GIL
 * held and no step running. */
static GenFn F_ACCEL = tripod_plant_accel, F_RESIDUAL = tripod_residual,
             F_REDUCED_ID = tripod_reduced_id, F_COMPENSATING = tripod_compensating;
static const char* CODE = "generic";

static int avx2_supported(void) {
#ifdef TRIPOD_HAVE_AVX2
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return 0;
#endif
}

/* Use the generic code ("generic") or the AVX2+FMA code ("avx2-fma"); 0, or -1 when that
 * code is not there (not built, or the processor lacks AVX2 or FMA). */
static int use_code(const char* name) {
    if (strcmp(name, "generic") == 0) {
        F_ACCEL = tripod_plant_accel;
        F_RESIDUAL = tripod_residual;
        F_REDUCED_ID = tripod_reduced_id;
        F_COMPENSATING = tripod_compensating;
        CODE = "generic";
        return 0;
    }
#ifdef TRIPOD_HAVE_AVX2
    if (strcmp(name, "avx2-fma") == 0 && avx2_supported()) {
        F_ACCEL = tripod_avx2_plant_accel;
        F_RESIDUAL = tripod_avx2_residual;
        F_REDUCED_ID = tripod_avx2_reduced_id;
        F_COMPENSATING = tripod_avx2_compensating;
        CODE = "avx2-fma";
        return 0;
    }
#endif
    return -1;
}

#define NQ TRIPOD_NQ
/* The version of this module's Python interface, checked by tripod.model.compiled (a build of
 * older sources is then refused as stale): 2 added the Stepper, 3 the AVX2+FMA build. */
#define TRIPOD_PLANT_API 3
enum { EV_NONE = 0, EV_END_STOP, EV_SERVO_RANGE, EV_CONSTRAINT, EV_NON_FINITE, EV_SINGULAR };

/* Work doubles of a generated function call: each thread keeps one array on its stack; the
 * module refuses to load if a regenerated function needs more. */
#define WORK_MAX 4096

static const int ROD[3] = {TRIPOD_ROD0, TRIPOD_ROD1, TRIPOD_ROD2};
static const int SERVO[3] = {TRIPOD_SERVO0, TRIPOD_SERVO1, TRIPOD_SERVO2};

typedef struct {
    const double *p_tree, *p_loops, *p_plant, *p_tree_full, *p_loops_full, *limits;
} Params;

/* One acceleration; returns 0, or 1 when the dynamics are singular: M on the line x = z = 0,
 * where the polar map is undefined (as tripod.model.polar refuses it), or a Cholesky pivot of a
 * branch's mass matrix or of the loops' Schur complement that is not positive. A non-finite
 * acceleration of a regular system (an overflowing state) is returned as it is, so that the
 * state becomes non-finite, as in the Python plant. */
static int accel(const Params* P, const double* q, const double* v, const double* u,
                 const double* tg, double* a, double* eff, double* w) {
    const double x = q[TRIPOD_X], z = q[TRIPOD_Z];
    if (x * x + z * z < 1e-18) return 1;
    double pivot = 0.0;
    const double* arg[7] = {q, v, u, tg, P->p_tree, P->p_loops, P->p_plant};
    double* res[3] = {a, eff, &pivot};
    F_ACCEL(arg, res, NULL, w, 0);
    return !(pivot > 0.0);
}

static double constraint_violation(const Params* P, const double* q, double* w) {
    double phi[TRIPOD_N_RESIDUAL];
    const double* arg[3] = {q, P->p_tree_full, P->p_loops_full};
    double* res[1] = {phi};
    F_RESIDUAL(arg, res, NULL, w, 0);
    phi[TRIPOD_N_RESIDUAL - 1] *= P->limits[TRIPOD_LIM_L_E];  /* f10 as the shift of E, m */
    double m = 0.0;
    for (int i = 0; i < TRIPOD_N_RESIDUAL; ++i) {
        double x = fabs(phi[i]);
        if (!(x <= m)) m = x;  /* NaN propagates */
    }
    return m;
}

typedef struct {
    int code, index;
    double t, value, margin;
} Event;

/* The events of tripod.sim.Plant._check_limits after a step from (q_old, t_old) to (q, t). */
static void check_limits(const Params* P, const double* q, const double* q_old, double t_old,
                         double t, double dt, double* w, Event* ev) {
    const double l_min = P->limits[TRIPOD_LIM_L_MIN], l_max = P->limits[TRIPOD_LIM_L_MAX];
    for (int i = 0; i < 3; ++i) {
        const double l_new = q[ROD[i]], l_prev = q_old[ROD[i]];
        for (int k = 0; k < 2; ++k) {
            const double bound = k == 0 ? l_min : l_max;
            const int crossed = k == 0 ? l_new < bound : l_new > bound;
            if (crossed) {
                double frac = l_new != l_prev ? (bound - l_prev) / (l_new - l_prev) : 1.0;
                frac = frac < 0.0 ? 0.0 : (frac > 1.0 ? 1.0 : frac);
                ev->code = EV_END_STOP;
                ev->t = t_old + frac * dt;
                ev->index = i + 1;
                ev->value = l_new;
                ev->margin = fabs(l_new - bound);
                return;
            }
        }
    }
    const double half = P->limits[TRIPOD_LIM_SERVO_HALF_RANGE];
    for (int j = 0; j < 3; ++j) {
        const double ang = q[SERVO[j]];
        if (fabs(ang) > half) {
            ev->code = EV_SERVO_RANGE;
            ev->t = t;
            ev->index = j + 1;
            ev->value = ang;
            ev->margin = fabs(ang) - half;
            return;
        }
    }
    const double tol = P->limits[TRIPOD_LIM_CONSTRAINT_TOLERANCE];
    const double viol = constraint_violation(P, q, w);
    if (viol > tol) {
        ev->code = EV_CONSTRAINT;
        ev->t = t;
        ev->index = 0;
        ev->value = viol;
        ev->margin = viol - tol;
    }
}

/* One physics step of tripod.sim.Plant.step (RK4); the state, time, forces and counters are
 * updated as the Python plant updates them, the event (if any) written to ev. */
static void physics_step(const Params* P, double* q, double* v, double* t, const double* u,
                         const double* tg, double dt, double* forces, double* torques,
                         int* saturations, int* steps, double* w, Event* ev) {
    const double u_max = P->p_plant[TRIPOD_P_U_MAX];
    if (fabs(u[0]) > u_max || fabs(u[1]) > u_max || fabs(u[2]) > u_max) ++*saturations;
    double a1[NQ], a2[NQ], a3[NQ], a4[NQ], q2[NQ], v2[NQ], q3[NQ], v3[NQ], q4[NQ], v4[NQ];
    double e[4][6];
    const double h = 0.5 * dt;
    if (accel(P, q, v, u, tg, a1, e[0], w)) goto singular;
    for (int i = 0; i < NQ; ++i) { q2[i] = q[i] + h * v[i]; v2[i] = v[i] + h * a1[i]; }
    if (accel(P, q2, v2, u, tg, a2, e[1], w)) goto singular;
    for (int i = 0; i < NQ; ++i) { q3[i] = q[i] + h * v2[i]; v3[i] = v[i] + h * a2[i]; }
    if (accel(P, q3, v3, u, tg, a3, e[2], w)) goto singular;
    for (int i = 0; i < NQ; ++i) { q4[i] = q[i] + dt * v3[i]; v4[i] = v[i] + dt * a3[i]; }
    if (accel(P, q4, v4, u, tg, a4, e[3], w)) goto singular;
    {
        const double k6 = dt / 6.0;
        double qn[NQ], vn[NQ], q_old[NQ];
        int finite = 1;
        for (int i = 0; i < NQ; ++i) {
            qn[i] = q[i] + k6 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            vn[i] = v[i] + k6 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            finite &= isfinite(qn[i]) && isfinite(vn[i]);
        }
        for (int j = 0; j < 3; ++j) {
            forces[j] = (e[0][j] + 2.0 * e[1][j] + 2.0 * e[2][j] + e[3][j]) / 6.0;
            torques[j] = (e[0][3 + j] + 2.0 * e[1][3 + j] + 2.0 * e[2][3 + j] + e[3][3 + j]) / 6.0;
        }
        const double t_old = *t;
        *t = t_old + dt;
        ++*steps;
        if (!finite) {
            ev->code = EV_NON_FINITE;
            ev->t = *t;
            ev->index = 0;
            ev->value = NAN;
            ev->margin = NAN;
            return;
        }
        memcpy(q_old, q, sizeof q_old);
        memcpy(q, qn, sizeof qn);
        memcpy(v, vn, sizeof vn);
        check_limits(P, q, q_old, t_old, *t, dt, w, ev);
    }
    return;
singular:
    ev->code = EV_SINGULAR;
    ev->t = *t;
    ev->index = 0;
    ev->value = NAN;
    ev->margin = NAN;
}

/* ---------------------------------------------------------------------------------------- */
/* buffers                                                                                   */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    Py_buffer view;
    int held;
} Buf;

/* The item code of a buffer format in native byte order ("d", "<d" on a little-endian
 * machine, "=d", "@d"), or NULL for a non-native byte order ("<d" on a big-endian machine, ">d"
 * or "!d" on a little-endian one). */
static const char* native_format(const char* f) {
    const int one = 1;
    const int little = *(const char*)&one == 1;
    if (*f == '=' || *f == '@') return f + 1;
    if (*f == '<') return little ? f + 1 : NULL;
    if (*f == '>' || *f == '!') return little ? NULL : f + 1;
    return f;
}

static int get_buf(PyObject* obj, Buf* b, int writable, char fmt, Py_ssize_t count,
                   const char* name) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &b->view, flags) != 0) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous%s array", name,
                     writable ? " writable" : "");
        return -1;
    }
    b->held = 1;
    const char* f = native_format(b->view.format ? b->view.format : "B");
    const Py_ssize_t size = fmt == 'd' ? 8 : 4;
    if (f == NULL || f[0] != fmt || f[1] != '\0' || b->view.itemsize != size) {
        PyErr_Format(PyExc_TypeError, "%s must hold %s, got format '%s'", name,
                     fmt == 'd' ? "float64" : "int32", b->view.format ? b->view.format : "?");
        return -1;
    }
    if (b->view.len != count * size) {
        PyErr_Format(PyExc_ValueError, "%s must have %zd entries, got %zd", name, count,
                     b->view.len / size);
        return -1;
    }
    return 0;
}

static void release(Buf* bufs, int n) {
    for (int i = 0; i < n; ++i)
        if (bufs[i].held) PyBuffer_Release(&bufs[i].view);
}

#define D(k) ((double*)bufs[k].view.buf)
#define I(k) ((int*)bufs[k].view.buf)

static PyObject* py_accel(PyObject* self, PyObject* args) {
    PyObject* o[9];
    if (!PyArg_ParseTuple(args, "OOOOOOOOO", &o[0], &o[1], &o[2], &o[3], &o[4], &o[5], &o[6],
                          &o[7], &o[8]))
        return NULL;
    static const char* names[9] = {"q", "v", "u", "targets", "p_tree", "p_loops", "p_plant",
                                   "a_out", "efforts_out"};
    const Py_ssize_t counts[9] = {NQ, NQ, 3, 3, TRIPOD_N_TREE, TRIPOD_N_LOOPS, TRIPOD_N_PLANT,
                                  NQ, 6};
    Buf bufs[9] = {0};
    for (int k = 0; k < 9; ++k)
        if (get_buf(o[k], &bufs[k], k >= 7, 'd', counts[k], names[k])) {
            release(bufs, 9);
            return NULL;
        }
    double w[WORK_MAX];
    double pivot = 0.0;
    const double* arg[7] = {D(0), D(1), D(2), D(3), D(4), D(5), D(6)};
    double* res[3] = {D(7), D(8), &pivot};
    F_ACCEL(arg, res, NULL, w, 0);
    release(bufs, 9);
    return PyFloat_FromDouble(pivot);
}

static PyObject* py_residual(PyObject* self, PyObject* args) {
    PyObject* o[4];
    if (!PyArg_ParseTuple(args, "OOOO", &o[0], &o[1], &o[2], &o[3])) return NULL;
    static const char* names[4] = {"q", "p_tree_full", "p_loops_full", "out"};
    const Py_ssize_t counts[4] = {NQ, TRIPOD_N_TREE_FULL, TRIPOD_N_LOOPS, TRIPOD_N_RESIDUAL};
    Buf bufs[4] = {0};
    for (int k = 0; k < 4; ++k)
        if (get_buf(o[k], &bufs[k], k == 3, 'd', counts[k], names[k])) {
            release(bufs, 4);
            return NULL;
        }
    double w[WORK_MAX];
    const double* arg[3] = {D(0), D(1), D(2)};
    double* res[1] = {D(3)};
    F_RESIDUAL(arg, res, NULL, w, 0);
    release(bufs, 4);
    Py_RETURN_NONE;
}

enum { B_Q, B_V, B_T, B_U, B_TG, B_PT, B_PL, B_PP, B_PTF, B_PLF, B_LIM, B_EV, B_EVR, B_EVI,
       B_SAT, B_F, B_TQ, B_STEPS, NB };

static const char* const BATCH_NAMES[NB] = {
    "q", "v", "t", "u", "targets", "p_tree", "p_loops", "p_plant", "p_tree_full",
    "p_loops_full", "limits", "event", "event_real", "event_index", "saturations", "forces",
    "torques", "steps"};
static const Py_ssize_t BATCH_PER[NB] = {NQ, NQ, 1, 3, 3, TRIPOD_N_TREE, TRIPOD_N_LOOPS,
                                         TRIPOD_N_PLANT, TRIPOD_N_TREE_FULL, TRIPOD_N_LOOPS,
                                         TRIPOD_N_LIMITS, 1, 3, 1, 1, 3, 3, 1};
static const char BATCH_FMT[NB] = {'d', 'd', 'd', 'd', 'd', 'd', 'd', 'd', 'd', 'd', 'd', 'i',
                                   'd', 'i', 'i', 'd', 'd', 'i'};

/* The buffers of a batch (o in the order of the enum above), each checked for its format and
 * n times its per-plant size; all but the plants' numbers (p_tree .. limits) writable (the
 * Stepper writes the commands it is given into u and targets). On failure all are released. */
static int acquire_batch(PyObject* const* o, Py_ssize_t n, Buf* bufs) {
    for (int k = 0; k < NB; ++k) {
        const int writable = k < B_PT || k > B_LIM;
        if (get_buf(o[k], &bufs[k], writable, BATCH_FMT[k], n * BATCH_PER[k], BATCH_NAMES[k])) {
            release(bufs, NB);
            return -1;
        }
    }
    return 0;
}

static int check_scalars(Py_ssize_t n, double dt, int threads) {
    if (n < 0) {
        PyErr_Format(PyExc_ValueError, "n must be >= 0, got %zd", n);
        return -1;
    }
    if (!(dt > 0.0 && dt <= 0.1)) {
        PyErr_Format(PyExc_ValueError, "dt must be in (0, 0.1] s, got %g", dt);
        return -1;
    }
    if (threads < 1) {
        PyErr_Format(PyExc_ValueError, "threads must be >= 1, got %d", threads);
        return -1;
    }
    return 0;
}

/* n_sub steps of plant i of a batch. */
static void run_plant(Buf* bufs, Py_ssize_t i, int n_sub, double dt) {
    if (I(B_EV)[i] != EV_NONE) return;
    double w[WORK_MAX];
    Params P = {D(B_PT) + i * TRIPOD_N_TREE, D(B_PL) + i * TRIPOD_N_LOOPS,
                D(B_PP) + i * TRIPOD_N_PLANT, D(B_PTF) + i * TRIPOD_N_TREE_FULL,
                D(B_PLF) + i * TRIPOD_N_LOOPS, D(B_LIM) + i * TRIPOD_N_LIMITS};
    Event ev = {EV_NONE, 0, 0.0, 0.0, 0.0};
    for (int j = 0; j < n_sub && ev.code == EV_NONE; ++j)
        physics_step(&P, D(B_Q) + i * NQ, D(B_V) + i * NQ, D(B_T) + i, D(B_U) + 3 * i,
                     D(B_TG) + 3 * i, dt, D(B_F) + 3 * i, D(B_TQ) + 3 * i, I(B_SAT) + i,
                     I(B_STEPS) + i, w, &ev);
    if (ev.code != EV_NONE) {
        I(B_EV)[i] = ev.code;
        I(B_EVI)[i] = ev.index;
        D(B_EVR)[3 * i] = ev.t;
        D(B_EVR)[3 * i + 1] = ev.value;
        D(B_EVR)[3 * i + 2] = ev.margin;
    }
}

/* n_sub steps of every running plant of a batch; call with the GIL released. One thread (or
 * one plant) runs without an OpenMP region: entering one costs about a microsecond. */
static void run_batch(Buf* bufs, Py_ssize_t n, int n_sub, double dt, int threads) {
#ifdef _OPENMP
    if (threads > 1 && n > 1) {
        #pragma omp parallel for schedule(static) num_threads(threads)
        for (Py_ssize_t i = 0; i < n; ++i) run_plant(bufs, i, n_sub, dt);
        return;
    }
#else
    (void)threads;
#endif
    for (Py_ssize_t i = 0; i < n; ++i) run_plant(bufs, i, n_sub, dt);
}

/* ---------------------------------------------------------------------------------------- */
/* Stepper: a batch's buffers acquired once                                                  */
/* ---------------------------------------------------------------------------------------- */
/* A Stepper holds the buffers of one batch (the arguments listed at the top), so that a
 * step parses four arguments instead of 22, and takes the command itself: step(u, targets,
 * n_sub, check_stopped) checks it (a C-contiguous float64 (n, 3) array, finite; targets within
 * each plant's servo range; n_sub a Python int >= 1), copies it into the batch's command
 * buffers and steps. Anything else is not refused here but handed back: the caller's own
 * checks then name the error (tripod.sim.BatchPlant), so the messages live in one place.
 *
 * step returns STEP_DONE, STEP_STOPPED (check_stopped and some plant's event is set: nothing
 * was stepped) or STEP_CHECK (the command is not on the fast path: nothing was written). */
enum { STEP_DONE = 0, STEP_STOPPED = 1, STEP_CHECK = 2 };

typedef struct {
    PyObject_HEAD
    Py_ssize_t n;
    double dt;
    int threads, held;
    Buf bufs[NB];
} Stepper;

static void stepper_dealloc(Stepper* s) {
    if (s->held) release(s->bufs, NB);
    Py_TYPE(s)->tp_free((PyObject*)s);
}

static int stepper_init(Stepper* s, PyObject* args, PyObject* kwds) {
    Py_ssize_t n;
    int threads;
    double dt;
    PyObject* o[NB];
    if (kwds != NULL && PyDict_Size(kwds) > 0) {
        PyErr_SetString(PyExc_TypeError, "Stepper takes positional arguments only");
        return -1;
    }
    if (!PyArg_ParseTuple(args, "nOOOOOOOOOOOdiOOOOOOO", &n, &o[B_Q], &o[B_V], &o[B_T],
                          &o[B_U], &o[B_TG], &o[B_PT], &o[B_PL], &o[B_PP], &o[B_PTF],
                          &o[B_PLF], &o[B_LIM], &dt, &threads, &o[B_EV], &o[B_EVR],
                          &o[B_EVI], &o[B_SAT], &o[B_F], &o[B_TQ], &o[B_STEPS]))
        return -1;
    if (s->held) {
        /* a second __init__ would swap the buffers under a step running without the GIL */
        PyErr_SetString(PyExc_TypeError, "this Stepper already holds a batch: build a new one");
        return -1;
    }
    if (check_scalars(n, dt, threads)) return -1;
    memset(s->bufs, 0, sizeof s->bufs);
    if (acquire_batch(o, n, s->bufs)) return -1;
    s->held = 1;
    s->n = n;
    s->dt = dt;
    s->threads = threads;
    return 0;
}

/* Whether obj is a command of the fast path: a C-contiguous float64 (n, 3) buffer of finite
 * values (for servo targets, with `limits`: |value| <= each plant's half servo range). When it
 * is, returns 1 with the view held; else 0, no view held and no Python error set. */
static int fast_command(PyObject* obj, Py_ssize_t n, const double* limits, Py_buffer* view) {
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
        PyErr_Clear();
        return 0;
    }
    const char* f = native_format(view->format ? view->format : "B");
    int ok = f != NULL && f[0] == 'd' && f[1] == '\0' && view->itemsize == 8 && view->ndim == 2 &&
             view->shape[0] == n && view->shape[1] == 3;
    const double* x = (const double*)view->buf;
    for (Py_ssize_t i = 0; ok && i < n; ++i) {
        const double half = limits ? limits[i * TRIPOD_N_LIMITS + TRIPOD_LIM_SERVO_HALF_RANGE]
                                   : INFINITY;
        for (int j = 0; j < 3; ++j) ok &= isfinite(x[3 * i + j]) && fabs(x[3 * i + j]) <= half;
    }
    if (!ok) PyBuffer_Release(view);
    return ok;
}

static int overlaps(const void* a, const void* b, size_t bytes) {
    const uintptr_t x = (uintptr_t)a, y = (uintptr_t)b;
    return bytes > 0 && x < y + bytes && y < x + bytes;
}

static void copy_command(Py_buffer* view, double* dst, Py_ssize_t n) {
    memmove(dst, view->buf, (size_t)(3 * n) * sizeof(double));  /* may be the same buffer */
    PyBuffer_Release(view);
}

static PyObject* stepper_step(Stepper* s, PyObject* const* args, Py_ssize_t nargs) {
    if (nargs != 4)
        return PyErr_Format(PyExc_TypeError, "step takes 4 arguments (u, targets, n_sub, "
                            "check_stopped), got %zd", nargs);
    if (!s->held) return PyErr_Format(PyExc_RuntimeError, "the Stepper holds no batch");
    Buf* bufs = s->bufs;
    const int check_stopped = PyObject_IsTrue(args[3]);
    if (check_stopped < 0) return NULL;
    if (check_stopped)
        for (Py_ssize_t i = 0; i < s->n; ++i)
            if (I(B_EV)[i] != EV_NONE) return PyLong_FromLong(STEP_STOPPED);
    if (!PyLong_CheckExact(args[2])) return PyLong_FromLong(STEP_CHECK);
    const long n_sub = PyLong_AsLong(args[2]);
    if (n_sub < 1 || n_sub > INT_MAX) {
        PyErr_Clear();
        return PyLong_FromLong(STEP_CHECK);
    }
    Py_buffer vu, vt;
    if (!fast_command(args[0], s->n, NULL, &vu)) return PyLong_FromLong(STEP_CHECK);
    const int has_tg = args[1] != Py_None;
    if (has_tg && !fast_command(args[1], s->n, D(B_LIM), &vt)) {
        PyBuffer_Release(&vu);
        return PyLong_FromLong(STEP_CHECK);
    }
    /* a command that shares memory with the other command's buffer (one of the batch's own
     * arrays given as the other command) is left to the checked path, which copies both before
     * writing either: a command is its values at the call */
    const size_t bytes = (size_t)(3 * s->n) * sizeof(double);
    if (has_tg && (overlaps(vu.buf, D(B_TG), bytes) || overlaps(vt.buf, D(B_U), bytes))) {
        PyBuffer_Release(&vu);
        PyBuffer_Release(&vt);
        return PyLong_FromLong(STEP_CHECK);
    }
    if (has_tg) copy_command(&vt, D(B_TG), s->n);
    copy_command(&vu, D(B_U), s->n);
    Py_BEGIN_ALLOW_THREADS
    run_batch(bufs, s->n, (int)n_sub, s->dt, s->threads);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(STEP_DONE);
}

static PyObject* stepper_advance(Stepper* s, PyObject* arg) {
    if (!s->held) return PyErr_Format(PyExc_RuntimeError, "the Stepper holds no batch");
    const long n_sub = PyLong_AsLong(arg);
    if (n_sub == -1 && PyErr_Occurred()) return NULL;
    if (n_sub < 1 || n_sub > INT_MAX)
        return PyErr_Format(PyExc_ValueError, "n_sub must be in [1, %d], got %ld", INT_MAX, n_sub);
    Py_BEGIN_ALLOW_THREADS
    run_batch(s->bufs, s->n, (int)n_sub, s->dt, s->threads);
    Py_END_ALLOW_THREADS
    Py_RETURN_NONE;
}

static PyMethodDef stepper_methods[] = {
    {"step", (PyCFunction)(void (*)(void))stepper_step, METH_FASTCALL,
     "step(u, targets, n_sub, check_stopped) -> 0 stepped, 1 a plant is stopped (nothing "
     "done), 2 the command is not on the fast path (nothing done: check it and call advance)"},
    {"advance", (PyCFunction)stepper_advance, METH_O,
     "advance(n_sub): n_sub steps with the commands in the batch's buffers"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject StepperType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "tripod.model._ctripod.Stepper",
    .tp_basicsize = sizeof(Stepper),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Stepper(n, q, v, t, u, targets, p_tree, p_loops, p_plant, p_tree_full, "
              "p_loops_full, limits, dt, threads, event, event_real, event_index, saturations, "
              "forces, torques, steps): the buffers of a batch, "
              "held until the Stepper is dropped",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)stepper_init,
    .tp_dealloc = (destructor)stepper_dealloc,
    .tp_methods = stepper_methods,
};

static PyObject* py_reduced_id_batch(PyObject* self, PyObject* args) {
    Py_ssize_t n;
    int threads;
    PyObject* o[8];
    if (!PyArg_ParseTuple(args, "nOOOOOOOi", &n, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &threads))
        return NULL;
    if (n < 0) return PyErr_Format(PyExc_ValueError, "n must be >= 0, got %zd", n);
    if (threads < 1) return PyErr_Format(PyExc_ValueError, "threads must be >= 1, got %d", threads);
    static const char* names[7] = {"q", "v", "a", "p_tree", "p_loops", "xi", "F_out"};
    const Py_ssize_t per[7] = {TRIPOD_NQ_REDUCED, TRIPOD_NQ_REDUCED, TRIPOD_NQ_REDUCED,
                               TRIPOD_N_TREE_REDUCED, TRIPOD_N_LOOPS, 3, 3};
    Buf bufs[7] = {0};
    for (int k = 0; k < 7; ++k)
        if (get_buf(o[k], &bufs[k], k == 6, 'd', n * per[k], names[k])) {
            release(bufs, 7);
            return NULL;
        }
    Py_BEGIN_ALLOW_THREADS
#ifdef _OPENMP
    #pragma omp parallel for schedule(static) num_threads(threads)
#endif
    for (Py_ssize_t i = 0; i < n; ++i) {
        double w[WORK_MAX];
        const double* arg[6] = {D(0) + i * per[0], D(1) + i * per[1], D(2) + i * per[2],
                                D(3) + i * per[3], D(4) + i * per[4], D(5) + i * per[5]};
        double* res[1] = {D(6) + 3 * i};
        F_REDUCED_ID(arg, res, NULL, w, 0);
    }
    Py_END_ALLOW_THREADS
    release(bufs, 7);
    Py_RETURN_NONE;
}

static PyObject* py_compensating_batch(PyObject* self, PyObject* args) {
    Py_ssize_t n;
    int threads;
    PyObject* o[10];
    if (!PyArg_ParseTuple(args, "nOOOOOOOOOOi", &n, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &o[7], &o[8], &o[9], &threads))
        return NULL;
    if (n < 0) return PyErr_Format(PyExc_ValueError, "n must be >= 0, got %zd", n);
    if (threads < 1) return PyErr_Format(PyExc_ValueError, "threads must be >= 1, got %d", threads);
    static const char* names[10] = {"l", "dl", "grid", "mid", "p_ctrl", "p_tree", "p_loops",
                                    "xi", "u_out", "ok_out"};
    const Py_ssize_t count[10] = {3 * n, 3 * n, 9 * n, 9 * n, TRIPOD_N_CTRL,
                                  TRIPOD_N_TREE_REDUCED, TRIPOD_N_LOOPS, 3, 3 * n, n};
    static const char fmt[10] = {'d', 'd', 'd', 'd', 'd', 'd', 'd', 'd', 'd', 'i'};
    Buf bufs[10] = {0};
    for (int k = 0; k < 10; ++k)
        if (get_buf(o[k], &bufs[k], k >= 8, fmt[k], count[k], names[k])) {
            release(bufs, 10);
            return NULL;
        }
    Py_BEGIN_ALLOW_THREADS
#ifdef _OPENMP
    #pragma omp parallel for schedule(static) num_threads(threads)
#endif
    for (Py_ssize_t i = 0; i < n; ++i) {
        double w[WORK_MAX], ok = 0.0;
        const double* arg[8] = {D(0) + 3 * i, D(1) + 3 * i, D(2) + 9 * i, D(3) + 9 * i, D(4),
                                D(5), D(6), D(7)};
        double* res[2] = {D(8) + 3 * i, &ok};
        F_COMPENSATING(arg, res, NULL, w, 0);
        I(9)[i] = ok != 0.0;
    }
    Py_END_ALLOW_THREADS
    release(bufs, 10);
    Py_RETURN_NONE;
}

static PyObject* py_code(PyObject* self, PyObject* noargs) {
    return PyUnicode_FromString(CODE);
}

static PyObject* py_codes(PyObject* self, PyObject* noargs) {
    return avx2_supported() ? Py_BuildValue("(ss)", "generic", "avx2-fma")
                          : Py_BuildValue("(s)", "generic");
}

static PyObject* py_set_code(PyObject* self, PyObject* arg) {
    const char* name = PyUnicode_AsUTF8(arg);
    if (name == NULL) return NULL;
    const char* previous = CODE;
    if (use_code(name) != 0)
        return PyErr_Format(PyExc_ValueError, "code must be one of available_codes() (here: %s), "
                            "got '%s'", avx2_supported() ? "generic, avx2-fma" : "generic", name);
    return PyUnicode_FromString(previous);
}

static PyObject* py_openmp(PyObject* self, PyObject* noargs) {
#ifdef _OPENMP
    return PyLong_FromLong(omp_get_num_procs());
#else
    return PyLong_FromLong(0);
#endif
}

static PyMethodDef methods[] = {
    {"accel", py_accel, METH_VARARGS, "One acceleration of the full plant (see plant.c)."},
    {"residual", py_residual, METH_VARARGS, "The closure rows of the full model."},
    {"compensating_batch", py_compensating_batch, METH_VARARGS,
     "Voltages of the compensating law (reduced model) for n plants, GIL released."},
    {"reduced_id_batch", py_reduced_id_batch, METH_VARARGS,
     "Rod forces of the reduced model's inverse dynamics for n states, GIL released."},
    {"code", py_code, METH_NOARGS,
     "The build of the generated functions in use: 'generic' or 'avx2-fma'."},
    {"available_codes", py_codes, METH_NOARGS,
     "The builds this module and processor can run ('generic', and 'avx2-fma' with AVX2+FMA)."},
    {"set_code", py_set_code, METH_O,
     "set_code(name) -> the previous name: use that build (not while a step runs)."},
    {"openmp_processors", py_openmp, METH_NOARGS,
     "Processors OpenMP sees, or 0 when the module was built without OpenMP."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_ctripod",
                                    "The compiled plant of the tripod (tripod.model.compiled).",
                                    -1, methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__ctripod(void) {
    casadi_int a, r, iw, w1, w2, w3, w4;
    tripod_plant_accel_work(&a, &r, &iw, &w1);
    tripod_residual_work(&a, &r, &iw, &w2);
    tripod_reduced_id_work(&a, &r, &iw, &w3);
    tripod_compensating_work(&a, &r, &iw, &w4);
    if (w3 > w2) w2 = w3;
    if (w4 > w2) w2 = w4;
    if (w1 > WORK_MAX || w2 > WORK_MAX || iw > 0) {
        PyErr_Format(PyExc_ImportError, "the generated functions need %lld work doubles, more "
                     "than WORK_MAX = %d in plant.c: raise it and rebuild", w1 > w2 ? w1 : w2,
                     WORK_MAX);
        return NULL;
    }
    const char* generic = getenv("TRIPOD_GENERIC_CODE");
    if (!(generic != NULL && generic[0] != '\0' && strcmp(generic, "0") != 0))
        use_code("avx2-fma");  /* stays generic when not available */
    if (PyType_Ready(&StepperType) < 0) return NULL;
    PyObject* m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&StepperType);
    if (PyModule_AddObject(m, "Stepper", (PyObject*)&StepperType) < 0) {
        Py_DECREF(&StepperType);
        Py_DECREF(m);
        return NULL;
    }
    PyModule_AddIntConstant(m, "API", TRIPOD_PLANT_API);
    PyModule_AddIntConstant(m, "NQ", NQ);
    PyModule_AddIntConstant(m, "N_TREE", TRIPOD_N_TREE);
    PyModule_AddIntConstant(m, "N_TREE_FULL", TRIPOD_N_TREE_FULL);
    PyModule_AddIntConstant(m, "N_LOOPS", TRIPOD_N_LOOPS);
    PyModule_AddIntConstant(m, "N_PLANT", TRIPOD_N_PLANT);
    PyModule_AddIntConstant(m, "N_LIMITS", TRIPOD_N_LIMITS);
    PyModule_AddIntConstant(m, "NQ_REDUCED", TRIPOD_NQ_REDUCED);
    PyModule_AddIntConstant(m, "N_TREE_REDUCED", TRIPOD_N_TREE_REDUCED);
    PyModule_AddIntConstant(m, "N_CTRL", TRIPOD_N_CTRL);
    return m;
}
