/* Argument checks shared by l1arm's compiled kernels (docs/measurements.md#single-run-speed).
 *
 * Every kernel takes float64 C-contiguous numpy arrays whose shapes its Python caller has already
 * validated (the checks here guard the memory accesses, not the user's input: a failure names the
 * kernel's argument, the expected array and what came, and is a bug in the caller). */
#ifndef L1ARM_NDARRAY_ARGS_H
#define L1ARM_NDARRAY_ARGS_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

/* obj as a float64 C-contiguous array of exactly `size` elements, or NULL with a ValueError. */
static inline double *l1arm_doubles(PyObject *obj, npy_intp size, const char *kernel, const char *name) {
    if (!PyArray_Check(obj)) {
        PyErr_Format(PyExc_TypeError, "%s: %s: expected a float64 numpy array, got %s", kernel, name,
                     Py_TYPE(obj)->tp_name);
        return NULL;
    }
    PyArrayObject *arr = (PyArrayObject *)obj;
    if (PyArray_TYPE(arr) != NPY_DOUBLE || !PyArray_IS_C_CONTIGUOUS(arr) || PyArray_SIZE(arr) != size) {
        PyErr_Format(PyExc_ValueError,
                     "%s: %s: expected a C-contiguous float64 array of %zd elements, got dtype %c, %zd elements%s",
                     kernel, name, (Py_ssize_t)size, PyArray_DESCR(arr)->type, (Py_ssize_t)PyArray_SIZE(arr),
                     PyArray_IS_C_CONTIGUOUS(arr) ? "" : ", not C-contiguous");
        return NULL;
    }
    return (double *)PyArray_DATA(arr);
}

/* Like l1arm_doubles, but None gives NULL without an error (*present = 0). */
static inline double *l1arm_optional_doubles(PyObject *obj, npy_intp size, const char *kernel, const char *name,
                                             int *present) {
    *present = obj != Py_None;
    return *present ? l1arm_doubles(obj, size, kernel, name) : NULL;
}

/* A bool mask of `size` runs (numpy bool, C-contiguous), or NULL with an error; None: *present = 0. */
static inline const npy_bool *l1arm_optional_mask(PyObject *obj, npy_intp size, const char *kernel,
                                                  const char *name, int *present) {
    *present = obj != Py_None;
    if (!*present)
        return NULL;
    if (!PyArray_Check(obj) || PyArray_TYPE((PyArrayObject *)obj) != NPY_BOOL ||
        !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)obj) || PyArray_SIZE((PyArrayObject *)obj) != size) {
        PyErr_Format(PyExc_ValueError, "%s: %s: expected a C-contiguous bool array of %zd runs", kernel, name,
                     (Py_ssize_t)size);
        return NULL;
    }
    return (const npy_bool *)PyArray_DATA((PyArrayObject *)obj);
}

/* The element count of a 2-D array (B, n), or -1 with a ValueError. */
static inline int l1arm_rows(PyObject *obj, const char *kernel, npy_intp *N) {
    if (!PyArray_Check(obj) || PyArray_NDIM((PyArrayObject *)obj) != 2) {
        PyErr_Format(PyExc_ValueError, "%s: expected (B, n) arrays", kernel);
        return -1;
    }
    *N = PyArray_SIZE((PyArrayObject *)obj);
    return 0;
}

/* A new float64 array shaped like `like` (same dimensions), uninitialised. */
static inline PyObject *l1arm_empty_like(PyObject *like) {
    PyArrayObject *a = (PyArrayObject *)like;
    return PyArray_SimpleNew(PyArray_NDIM(a), PyArray_DIMS(a), NPY_DOUBLE);
}

/* The scalars args[first], args[first + 1], ... (count of them) as doubles into out[]; 0, or -1 with the error set. */
static inline int l1arm_scalars(PyObject *const *args, Py_ssize_t first, int count, double *out) {
    for (int i = 0; i < count; i++)
        if ((out[i] = PyFloat_AsDouble(args[first + i])) == -1.0 && PyErr_Occurred())
            return -1;
    return 0;
}

/* The max of a and b that propagates NaN (numpy.maximum's rule). */
static inline double l1arm_max(double a, double b) {
    return (a >= b || a != a) ? a : b;
}

/* The first `count` of `nargs` arguments (nargs must be `expected`) as float64 (B, n) arrays of one size,
 * their data in out[]; returns the element count, or -1 with an error naming the kernel and the argument. */
static inline npy_intp l1arm_row_args(PyObject *const *args, Py_ssize_t nargs, Py_ssize_t expected, int count,
                                      const char *const *names, const double **out, const char *kernel) {
    npy_intp N;
    if (nargs != expected) {
        PyErr_Format(PyExc_TypeError, "%s: expected %zd arguments, got %zd", kernel, expected, nargs);
        return -1;
    }
    if (l1arm_rows(args[0], kernel, &N) < 0)
        return -1;
    for (int i = 0; i < count; i++)
        if (!(out[i] = l1arm_doubles(args[i], N, kernel, names[i])))
            return -1;
    return N;
}

/* `count` new float64 arrays shaped like `like` in out[] (their data in data[]); 0, or -1 with none left. */
static inline int l1arm_new_like(PyObject *like, int count, PyObject **out, double **data) {
    for (int i = 0; i < count; i++) {
        if (!(out[i] = l1arm_empty_like(like))) {
            for (int j = 0; j < i; j++)
                Py_DECREF(out[j]);
            return -1;
        }
        data[i] = PyArray_DATA((PyArrayObject *)out[i]);
    }
    return 0;
}

/* The module's definition and init function: PyInit_<name>, numpy's C API imported first. */
#define L1ARM_MODULE(name, doc, methods)                                                          \
    static struct PyModuleDef name##_definition = {PyModuleDef_HEAD_INIT, #name, doc, -1, methods};  \
    PyMODINIT_FUNC PyInit_##name(void) {                                                           \
        import_array();                                                                            \
        return PyModule_Create(&name##_definition);                                                \
    }

#endif
