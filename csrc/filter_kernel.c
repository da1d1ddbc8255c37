/* controllers._filter_kernel: one sample of the first-order filters of controllers/filters.py.
 *
 *   lowpass(y, alpha, u)               -> (y+, a copy of y+)     y+ = y + alpha (u - y)
 *   derivative(y, alpha, omega, x)     -> (omega (x - y), y+)    y+ = y + alpha (x - y)
 * (alpha = 1 - exp(-omega dt): the exact zero-order-hold sample of omega / (s + omega)). Arrays of any
 * shape, float64 C-contiguous, of one size; results are new arrays, in numpy's elementwise order. */
#include "ndarray_args.h"

static int same_size(PyObject *const *args, int count, const char *kernel, const char *const *names,
                     const double **out, npy_intp *N) {
    if (!PyArray_Check(args[0])) {
        PyErr_Format(PyExc_TypeError, "%s: %s: expected a float64 numpy array", kernel, names[0]);
        return -1;
    }
    *N = PyArray_SIZE((PyArrayObject *)args[0]);
    for (int i = 0; i < count; i++)
        if (!(out[i] = l1arm_doubles(args[i], *N, kernel, names[i])))
            return -1;
    return 0;
}

static PyObject *lowpass(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "filter kernel lowpass";
    static const char *const names[] = {"y", "u"};
    PyObject *arrays[2];
    const double *a[2];
    npy_intp N;
    if (nargs != 3) {
        PyErr_Format(PyExc_TypeError, "%s: expected (y, alpha, u)", K);
        return NULL;
    }
    arrays[0] = args[0], arrays[1] = args[2];
    if (same_size(arrays, 2, K, names, a, &N) < 0)
        return NULL;
    double alpha = PyFloat_AsDouble(args[1]);
    if (alpha == -1.0 && PyErr_Occurred())
        return NULL;
    PyObject *o[2];
    double *d[2];
    if (l1arm_new_like(args[0], 2, o, d) < 0)
        return NULL;
    for (npy_intp i = 0; i < N; i++)
        d[0][i] = d[1][i] = a[0][i] + alpha * (a[1][i] - a[0][i]);
    return Py_BuildValue("(NN)", o[0], o[1]);
}

static PyObject *derivative(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "filter kernel derivative";
    static const char *const names[] = {"y", "x"};
    PyObject *arrays[2];
    const double *a[2];
    npy_intp N;
    if (nargs != 4) {
        PyErr_Format(PyExc_TypeError, "%s: expected (y, alpha, omega, x)", K);
        return NULL;
    }
    arrays[0] = args[0], arrays[1] = args[3];
    if (same_size(arrays, 2, K, names, a, &N) < 0)
        return NULL;
    double alpha = PyFloat_AsDouble(args[1]);
    if (alpha == -1.0 && PyErr_Occurred())
        return NULL;
    double omega = PyFloat_AsDouble(args[2]);
    if (omega == -1.0 && PyErr_Occurred())
        return NULL;
    PyObject *o[2];
    double *d[2];
    if (l1arm_new_like(args[0], 2, o, d) < 0)
        return NULL;
    for (npy_intp i = 0; i < N; i++) {
        double gap = a[1][i] - a[0][i];
        d[0][i] = omega * gap;
        d[1][i] = a[0][i] + alpha * gap;
    }
    return Py_BuildValue("(NN)", o[0], o[1]);
}

static PyMethodDef methods[] = {
    {"lowpass", (PyCFunction)(void (*)(void))lowpass, METH_FASTCALL, "One first-order low-pass sample."},
    {"derivative", (PyCFunction)(void (*)(void))derivative, METH_FASTCALL, "One filtered-derivative sample."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_filter_kernel, "First-order filters, compiled.", methods)
