/* controllers._dls_kernel: damped least squares for the command-following generator (eq. 35,
 * controllers/command.py).
 *
 *   pinv(J, lam)  -> J+ = J^T (J J^T + lam^2 I)^-1, (n, m) for an (m, n) Jacobian
 *   velocity(J, p, p_target, p_target_dot, qd, q_home, psi, lam, null_gain, max_speed)
 *                 -> qd_dot = J+ (p_target_dot - psi (p - p_target)) [+ (I - J+ J) null_gain (q_home - qd)
 *                    when n > m and null_gain > 0], scaled down so that max |qd_dot| <= max_speed
 * J J^T + lam^2 I is symmetric positive definite for lam > 0: solved by Cholesky (m <= 8). */
#include "ndarray_args.h"
#include <math.h>

#define MAX_M 8
#define MAX_N 64

/* X = J^T (J J^T + lam^2 I)^-1 into out (n, m); -1 with an error if the matrix is not positive definite. */
static int damped_pinv(const double *J, npy_intp m, npy_intp n, double lam, double *out) {
    double A[MAX_M][MAX_M], L[MAX_M][MAX_M];
    for (npy_intp i = 0; i < m; i++)
        for (npy_intp k = 0; k <= i; k++) {
            double s = 0.0;
            for (npy_intp j = 0; j < n; j++)
                s += J[i * n + j] * J[k * n + j];
            A[i][k] = A[k][i] = s + (i == k ? lam * lam : 0.0);
        }
    for (npy_intp i = 0; i < m; i++)
        for (npy_intp k = 0; k <= i; k++) {
            double s = A[i][k];
            for (npy_intp j = 0; j < k; j++)
                s -= L[i][j] * L[k][j];
            if (i == k) {
                if (s != s) {  /* a non-finite Jacobian: NaN out, as numpy's solve gives (the run's divergence check acts) */
                    for (npy_intp j = 0; j < n * m; j++)
                        out[j] = NAN;
                    return 0;
                }
                if (!(s > 0.0)) {
                    PyErr_SetString(PyExc_ValueError, "dls kernel: J J^T + lam^2 I is not positive definite "
                                                      "(lam = 0 at a singular pose)");
                    return -1;
                }
                L[i][i] = sqrt(s);
            } else {
                L[i][k] = s / L[k][k];
            }
        }
    /* each row j of J+ is x with A x = J[:, j]: forward then back substitution */
    for (npy_intp j = 0; j < n; j++) {
        double y[MAX_M];
        for (npy_intp i = 0; i < m; i++) {
            double s = J[i * n + j];
            for (npy_intp k = 0; k < i; k++)
                s -= L[i][k] * y[k];
            y[i] = s / L[i][i];
        }
        for (npy_intp i = m - 1; i >= 0; i--) {
            double s = y[i];
            for (npy_intp k = i + 1; k < m; k++)
                s -= L[k][i] * out[j * m + k];
            out[j * m + i] = s / L[i][i];
        }
    }
    return 0;
}

static int jacobian_of(PyObject *obj, const char *kernel, npy_intp *m, npy_intp *n, const double **J) {
    if (!PyArray_Check(obj) || PyArray_NDIM((PyArrayObject *)obj) != 2) {
        PyErr_Format(PyExc_ValueError, "%s: J: expected an (m, n) array", kernel);
        return -1;
    }
    *m = PyArray_DIM((PyArrayObject *)obj, 0);
    *n = PyArray_DIM((PyArrayObject *)obj, 1);
    if (*m < 1 || *m > MAX_M || *n < 1 || *n > MAX_N) {
        PyErr_Format(PyExc_ValueError, "%s: J: expected 1..%d rows and 1..%d columns, got (%zd, %zd)", kernel,
                     MAX_M, MAX_N, (Py_ssize_t)*m, (Py_ssize_t)*n);
        return -1;
    }
    *J = l1arm_doubles(obj, *m * *n, kernel, "J");
    return *J ? 0 : -1;
}

static PyObject *pinv(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "dls kernel pinv";
    npy_intp m, n;
    const double *J;
    if (nargs != 2) {
        PyErr_Format(PyExc_TypeError, "%s: expected (J, damping)", K);
        return NULL;
    }
    if (jacobian_of(args[0], K, &m, &n, &J) < 0)
        return NULL;
    double lam;
    if (l1arm_scalars(args, 1, 1, &lam) < 0)
        return NULL;
    npy_intp dims[2] = {n, m};
    PyObject *out = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!out)
        return NULL;
    if (damped_pinv(J, m, n, lam, PyArray_DATA((PyArrayObject *)out)) < 0) {
        Py_DECREF(out);
        return NULL;
    }
    return out;
}

static PyObject *velocity(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    static const char K[] = "dls kernel velocity";
    npy_intp m, n;
    const double *J;
    if (nargs != 10) {
        PyErr_Format(PyExc_TypeError, "%s: expected 10 arguments, got %zd", K, nargs);
        return NULL;
    }
    if (jacobian_of(args[0], K, &m, &n, &J) < 0)
        return NULL;
    const double *p = l1arm_doubles(args[1], m, K, "p"), *pt = p ? l1arm_doubles(args[2], m, K, "p_target") : NULL,
                 *ptd = pt ? l1arm_doubles(args[3], m, K, "p_target_dot") : NULL,
                 *qd = ptd ? l1arm_doubles(args[4], n, K, "qd") : NULL,
                 *home = qd ? l1arm_doubles(args[5], n, K, "q_home") : NULL;
    if (!home)
        return NULL;
    double par[4];
    if (l1arm_scalars(args, 6, 4, par) < 0)
        return NULL;
    double psi = par[0], lam = par[1], gain = par[2], cap = par[3];
    double X[MAX_N * MAX_M], b[MAX_M];
    if (damped_pinv(J, m, n, lam, X) < 0)
        return NULL;
    npy_intp dims[1] = {n};
    PyObject *out = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
    if (!out)
        return NULL;
    double *v = PyArray_DATA((PyArrayObject *)out), peak = 0.0;
    for (npy_intp i = 0; i < m; i++)
        b[i] = ptd[i] - psi * (p[i] - pt[i]);
    for (npy_intp j = 0; j < n; j++) {
        double s = 0.0;
        for (npy_intp i = 0; i < m; i++)
            s += X[j * m + i] * b[i];
        v[j] = s;
    }
    if (n > m && gain > 0.0) {  /* the null-space pull (I - J+ J) gain (q_home - qd) */
        double pull[MAX_N], Jp[MAX_M];
        for (npy_intp j = 0; j < n; j++)
            pull[j] = gain * (home[j] - qd[j]);
        for (npy_intp i = 0; i < m; i++) {
            double s = 0.0;
            for (npy_intp j = 0; j < n; j++)
                s += J[i * n + j] * pull[j];
            Jp[i] = s;
        }
        for (npy_intp j = 0; j < n; j++) {
            double s = 0.0;
            for (npy_intp i = 0; i < m; i++)
                s += X[j * m + i] * Jp[i];
            v[j] += pull[j] - s;
        }
    }
    for (npy_intp j = 0; j < n; j++)
        peak = l1arm_max(peak, fabs(v[j]));
    if (peak > cap) {
        double scale = cap / peak;
        for (npy_intp j = 0; j < n; j++)
            v[j] = v[j] * scale;
    }
    return out;
}

static PyMethodDef methods[] = {
    {"pinv", (PyCFunction)(void (*)(void))pinv, METH_FASTCALL, "The damped pseudo-inverse J^T (J J^T + lam^2 I)^-1."},
    {"velocity", (PyCFunction)(void (*)(void))velocity, METH_FASTCALL, "Eq. 35's joint velocity (see module doc)."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_dls_kernel, "Damped least squares, compiled.", methods)
