/* controllers._filter_kernel: one sample of the first-order filters of controllers/filters.py.
 *
 *   step(y, alpha, omega, x) -> (omega (x - y), y+, a copy of y+),   y+ = y + alpha (x - y)
 * (alpha = 1 - exp(-omega dt): the exact zero-order-hold sample of omega / (s + omega)): the low-pass's
 * new state and output (y+ and its copy) and the filtered derivative (omega (x - y)) in one pass.
 * y and x arrays of any shape, float64 C-contiguous, of one size; results are new arrays, in numpy's
 * elementwise order. */
#include "ndarray_args.h"

static PyObject *step(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "filter kernel step";
    if (nargs != 4 || !PyArray_Check(args[0])) {
        PyErr_Format(PyExc_TypeError, "%s: expected (y: a float64 numpy array, alpha, omega, x)", K);
        return NULL;
    }
    npy_intp N = PyArray_SIZE((PyArrayObject *)args[0]);
    const double *y = l1arm_doubles(args[0], N, K, "y"), *x = y ? l1arm_doubles(args[3], N, K, "x") : NULL;
    double s[2];
    if (!x || l1arm_scalars(args, 1, 2, s) < 0)
        return NULL;
    PyObject *o[3];
    double *d[3];
    if (l1arm_new_like(args[0], 3, o, d) < 0)
        return NULL;
    for (npy_intp i = 0; i < N; i++) {
        double gap = x[i] - y[i];
        d[0][i] = s[1] * gap;
        d[1][i] = d[2][i] = y[i] + s[0] * gap;
    }
    return Py_BuildValue("(NNN)", o[0], o[1], o[2]);
}

static PyMethodDef methods[] = {
    {"step", (PyCFunction)(void (*)(void))step, METH_FASTCALL, "One first-order filter sample (see module doc)."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_filter_kernel, "First-order filters, compiled.", methods)
