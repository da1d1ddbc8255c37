/* app.sim._period_kernel: the engine's own arithmetic of one control period (app/sim/engine.py).
 *
 *   errors:      r = (v_meas - qd_dot) + lam (q - qd), and whether every run is inside the divergence
 *                bound with a finite velocity (the fast path of the divergence check)
 *   feedforward: u_T = u + g r, and the plant's feed-forward torque and its rate,
 *                ff = u_applied + (-g) (qd_dot + lam qd)      (or + g ((n - qd_dot) - lam qd) with noise n)
 *                ff_rate = u_rate_applied + (-g) (qd_ddot + lam qd_dot)
 *   record:      a period's (B, n) arrays written into one row of the trajectory block (batch_run.record)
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
    double bound;
    if (l1arm_scalars(args, 6, 1, &bound) < 0)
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

/* record(block, p, last, names) -> None: block (steps, F B, n) float64 C-contiguous; block[p, i B:(i + 1) B] =
 * last[names[i]] for each of the F names, each a float64 (B, n) array of any strides. A field of another
 * shape or type is a ValueError (the caller then writes the row by numpy, which broadcasts). */
static PyObject *record(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "period kernel record";
    if (nargs != 4 || !PyArray_Check(args[0]) || !PyDict_Check(args[2]) || !PyTuple_Check(args[3])) {
        PyErr_Format(PyExc_TypeError, "%s: expected (block, p, last: dict, names: tuple)", K);
        return NULL;
    }
    PyArrayObject *block = (PyArrayObject *)args[0];
    Py_ssize_t F = PyTuple_GET_SIZE(args[3]), p = PyLong_AsSsize_t(args[1]);
    if (p == -1 && PyErr_Occurred())
        return NULL;
    if (PyArray_NDIM(block) != 3 || PyArray_TYPE(block) != NPY_DOUBLE || !PyArray_IS_C_CONTIGUOUS(block) ||
        !PyArray_ISWRITEABLE(block) || p < 0 || p >= PyArray_DIM(block, 0) || F < 1 ||
        PyArray_DIM(block, 1) % F != 0) {
        PyErr_Format(PyExc_ValueError, "%s: block: expected a writeable (steps, F B, n) float64 array and 0 <= p < steps",
                     K);
        return NULL;
    }
    npy_intp B = PyArray_DIM(block, 1) / F, n = PyArray_DIM(block, 2);
    double *row = (double *)PyArray_DATA(block) + p * PyArray_DIM(block, 1) * n;
    for (Py_ssize_t f = 0; f < F; f++) {
        PyObject *obj = PyDict_GetItemWithError(args[2], PyTuple_GET_ITEM(args[3], f));
        if (!obj) {
            if (!PyErr_Occurred())
                PyErr_Format(PyExc_ValueError, "%s: the period has no %R", K, PyTuple_GET_ITEM(args[3], f));
            return NULL;
        }
        PyArrayObject *a = (PyArrayObject *)obj;
        if (!PyArray_Check(obj) || PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 2 || PyArray_DIM(a, 0) != B ||
            PyArray_DIM(a, 1) != n) {
            PyErr_Format(PyExc_ValueError, "%s: %R: expected a float64 (%zd, %zd) array", K,
                         PyTuple_GET_ITEM(args[3], f), (Py_ssize_t)B, (Py_ssize_t)n);
            return NULL;
        }
        double *out = row + f * B * n;
        if (PyArray_IS_C_CONTIGUOUS(a)) {
            memcpy(out, PyArray_DATA(a), sizeof(double) * B * n);
        } else {
            for (npy_intp b = 0; b < B; b++)
                for (npy_intp j = 0; j < n; j++)
                    out[b * n + j] = *(double *)PyArray_GETPTR2(a, b, j);
        }
    }
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"errors", (PyCFunction)(void (*)(void))errors, METH_FASTCALL, "r and the divergence fast check."},
    {"feedforward", (PyCFunction)(void (*)(void))feedforward, METH_FASTCALL, "u_T and the plant's feed-forward."},
    {"record", (PyCFunction)(void (*)(void))record, METH_FASTCALL, "A period's arrays into a trajectory row."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_period_kernel, "The engine period's arithmetic.", methods)
