/* app.sim._period_kernel: the engine's own arithmetic of one control period (app/sim/engine.py).
 *
 *   errors:      r = (v_meas - qd_dot) + lam (q - qd), and whether every run is inside the divergence
 *                bound with a finite velocity (the fast path of the divergence check)
 *   feedforward: u_T = u + g r, and the plant's feed-forward torque and its rate,
 *                ff = u_applied + (-g) (qd_dot + lam qd)      (or + g ((n - qd_dot) - lam qd) with noise n)
 *                ff_rate = u_rate_applied + (-g) (qd_ddot + lam qd_dot)
 * Every array is (B, n) float64; each result is a new array. The operations are numpy's elementwise
 * order in engine.py, so the bits are those of the numpy expressions they replace. */
#include "ndarray_args.h"
#include <math.h>

/* errors(q, v_meas, v, qd, qd_dot, lam, bound) -> (r, inside): inside is True when max |q - qd| <= bound
 * over every run and the sum of v is finite. */
static PyObject *errors(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "period kernel errors";
    static const char *const names[] = {"q", "v_meas", "v", "qd", "qd_dot", "lam"};
    const double *a[6];
    npy_intp N = l1arm_row_args(args, nargs, 7, 6, names, a, K);
    if (N < 0)
        return NULL;
    const double *q = a[0], *vm = a[1], *v = a[2], *qd = a[3], *qdd = a[4], *lam = a[5];
    double bound = PyFloat_AsDouble(args[6]);
    if (bound == -1.0 && PyErr_Occurred())
        return NULL;
    PyObject *o[1];
    double *r, err = 0.0, v_sum = 0.0;
    if (l1arm_new_like(args[0], 1, o, &r) < 0)
        return NULL;
    for (npy_intp i = 0; i < N; i++) {
        double e = q[i] - qd[i];
        r[i] = (vm[i] - qdd[i]) + lam[i] * e;
        err = l1arm_max(err, fabs(e));
        v_sum += v[i];
    }
    return Py_BuildValue("(NO)", o[0], (err <= bound && v_sum - v_sum == 0.0) ? Py_True : Py_False);
}

/* feedforward(u, u_applied, rate_applied, r, g, neg_g, lam, qd, qd_dot, qd_ddot, noise) -> (u_T, ff, ff_rate) */
static PyObject *feedforward(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "period kernel feedforward";
    static const char *const names[] = {"u", "u_applied", "rate_applied", "r", "g", "neg_g", "lam", "qd", "qd_dot",
                                        "qd_ddot"};
    const double *a[10];
    int noisy;
    npy_intp N = l1arm_row_args(args, nargs, 11, 10, names, a, K);
    if (N < 0)
        return NULL;
    const double *noise = l1arm_optional_doubles(args[10], N, K, "noise", &noisy);
    if (noisy && !noise)
        return NULL;
    const double *u = a[0], *ua = a[1], *ra = a[2], *r = a[3], *g = a[4], *ng = a[5], *lam = a[6], *qd = a[7],
                 *qdd = a[8], *qddd = a[9];
    PyObject *o[3];
    double *d[3];
    if (l1arm_new_like(args[0], 3, o, d) < 0)
        return NULL;
    double *ut = d[0], *ff = d[1], *fr = d[2];
    for (npy_intp i = 0; i < N; i++) {
        ut[i] = u[i] + g[i] * r[i];
        ff[i] = ua[i] + (noisy ? g[i] * ((noise[i] - qdd[i]) - lam[i] * qd[i]) : ng[i] * (qdd[i] + lam[i] * qd[i]));
        fr[i] = ra[i] + ng[i] * (qddd[i] + lam[i] * qdd[i]);
    }
    return Py_BuildValue("(NNN)", o[0], o[1], o[2]);
}

static PyMethodDef methods[] = {
    {"errors", (PyCFunction)(void (*)(void))errors, METH_FASTCALL, "r and the divergence fast check."},
    {"feedforward", (PyCFunction)(void (*)(void))feedforward, METH_FASTCALL, "u_T and the plant's feed-forward."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_period_kernel", "The engine period's arithmetic.", -1,
                                    methods};

PyMODINIT_FUNC PyInit__period_kernel(void) {
    import_array();
    return PyModule_Create(&module);
}
