/* app.sim._interaction_kernel: the command-following task's interaction model of one period
 * (app/sim/command_following.py, docs/model.md's spring between the wrist and the end effector).
 *
 *   interaction(J, p_wrist, p_ee, v, stiffness, attached) -> (F, tau_ext, ee_speed)
 *     F = stiffness (p_wrist - p_ee) if attached else 0        [N], world frame, (3,)
 *     tau_ext = J^T F                                          [N m], (n,)
 *     ee_speed = |J v|                                         [m/s], the measured end-effector speed
 * J (3, n) the end effector's linear Jacobian (public joint order), v (n,) the measured velocity. */
#include "ndarray_args.h"
#include <math.h>

static PyObject *interaction(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "interaction kernel";
    if (nargs != 6) {
        PyErr_Format(PyExc_TypeError, "%s: expected (J, p_wrist, p_ee, v, stiffness, attached)", K);
        return NULL;
    }
    if (!PyArray_Check(args[0]) || PyArray_NDIM((PyArrayObject *)args[0]) != 2 ||
        PyArray_DIM((PyArrayObject *)args[0], 0) != 3) {
        PyErr_Format(PyExc_ValueError, "%s: J: expected a (3, n) array", K);
        return NULL;
    }
    npy_intp n = PyArray_DIM((PyArrayObject *)args[0], 1);
    const double *J = l1arm_doubles(args[0], 3 * n, K, "J"), *pw = J ? l1arm_doubles(args[1], 3, K, "p_wrist") : NULL,
                 *pe = pw ? l1arm_doubles(args[2], 3, K, "p_ee") : NULL, *v = pe ? l1arm_doubles(args[3], n, K, "v") : NULL;
    if (!v)
        return NULL;
    double k;
    int attached = l1arm_scalars(args, 4, 1, &k) < 0 ? -1 : PyObject_IsTrue(args[5]);
    if (attached < 0)
        return NULL;
    npy_intp d3[1] = {3}, dn[1] = {n};
    PyObject *F_obj = PyArray_SimpleNew(1, d3, NPY_DOUBLE), *tau_obj = PyArray_SimpleNew(1, dn, NPY_DOUBLE);
    if (!F_obj || !tau_obj) {
        Py_XDECREF(F_obj); Py_XDECREF(tau_obj);
        return NULL;
    }
    double *F = PyArray_DATA((PyArrayObject *)F_obj), *tau = PyArray_DATA((PyArrayObject *)tau_obj), speed2 = 0.0;
    for (int i = 0; i < 3; i++) {
        double s = 0.0;
        F[i] = attached ? k * (pw[i] - pe[i]) : 0.0;
        for (npy_intp j = 0; j < n; j++)
            s += J[i * n + j] * v[j];
        speed2 += s * s;
    }
    for (npy_intp j = 0; j < n; j++)
        tau[j] = (J[j] * F[0] + J[n + j] * F[1]) + J[2 * n + j] * F[2];
    return Py_BuildValue("(NNd)", F_obj, tau_obj, sqrt(speed2));
}

static PyMethodDef methods[] = {
    {"interaction", (PyCFunction)(void (*)(void))interaction, METH_FASTCALL, "The spring force, J^T F and |J v|."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_interaction_kernel, "The command-following task's interaction model, compiled.", methods)
