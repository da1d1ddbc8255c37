/* controllers._reference_kernel: B runs' sinusoidal joint references (controllers/references.py).
 *
 *   qd = offset + A sin(w t + phase),  qd_dot = (A w) cos(w t + phase),  qd_ddot = (-A w^2) sin(w t + phase)
 * (a step is A = 0). Every array is (B, n) float64; the results are new arrays, in numpy's elementwise
 * order of the expressions in references.py. */
#include "ndarray_args.h"
#include <math.h>

/* sinusoid(omega, phase, offset, amplitude, a_w, a_w2, t) -> (qd, qd_dot, qd_ddot) */
static PyObject *sinusoid(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "reference kernel sinusoid";
    static const char *const names[] = {"omega", "phase", "offset", "amplitude", "a_w", "a_w2"};
    const double *a[6];
    npy_intp N = l1arm_row_args(args, nargs, 7, 6, names, a, K);
    if (N < 0)
        return NULL;
    double t;
    if (l1arm_scalars(args, 6, 1, &t) < 0)
        return NULL;
    PyObject *o[3];
    double *d[3];
    if (l1arm_new_like(args[0], 3, o, d) < 0)
        return NULL;
    for (npy_intp i = 0; i < N; i++) {
        double arg = a[0][i] * t + a[1][i], s = sin(arg);
        d[0][i] = a[2][i] + a[3][i] * s;
        d[1][i] = a[4][i] * cos(arg);
        d[2][i] = a[5][i] * s;
    }
    return Py_BuildValue("(NNN)", o[0], o[1], o[2]);
}

static PyMethodDef methods[] = {
    {"sinusoid", (PyCFunction)(void (*)(void))sinusoid, METH_FASTCALL, "Sinusoidal joint references."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_reference_kernel, "Compiled joint references.", methods)
