/* robots._plant_kernel: one plant period of B runs, its sub-steps around the dynamics (robots/batch_plant.py).
 *
 * The state is kept in the robot's public joint order; Pinocchio's order is only the dynamics' own.
 * Per sub-step k of h = dt / substeps (robots/plant.py derives the step):
 *     tau = (tau_ff + tau_ext) + (k + 1/2) (tau_ff_rate h),   tau <- tau - K q - D v
 *     a = solve(*prefix, P q, P v, P tau) (P: public to Pinocchio order),   v <- v + h P^-1 a,   q <- q + h v
 * `solve` is the dynamics: pin.aba(model, data, q, v, tau) for a single run (prefix = (model, data),
 * called with (nv,) vectors) or robots.batch_aba's batched solver for (B, nv) rows. The arithmetic is
 * numpy's elementwise order (a permutation changes no value), so a period's bits are those of the
 * sub-steps written in numpy. */
#include "ndarray_args.h"

static const char K[] = "plant kernel period";

/* A 1-D (n,) view of `base`'s data (the single run's row), or a new reference to base itself. */
static PyObject *call_view(PyObject *base, npy_intp nv, int single) {
    if (!single) {
        Py_INCREF(base);
        return base;
    }
    npy_intp dims[1] = {nv};
    PyObject *view = PyArray_SimpleNewFromData(1, dims, NPY_DOUBLE, PyArray_DATA((PyArrayObject *)base));
    if (!view)
        return NULL;
    Py_INCREF(base);  /* SetBaseObject steals a reference, also when it fails */
    if (PyArray_SetBaseObject((PyArrayObject *)view, base) < 0) {
        Py_DECREF(view);
        return NULL;
    }
    return view;
}

/* period(solve, prefix, q, v, ff, rate, ext, K, D, h, substeps, inverse, single) -> (q+, v+, a)
 * Every array (B, nv) public order; rate, ext may be None, and K, D None for no servo term; inverse:
 * the (nv,) int64 public index of each Pinocchio joint, or None when the orders agree; single: solve
 * takes (nv,) vectors. Returns new (B, nv) arrays, public order, q+ and v+ read-only. */
static PyObject *period(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 13) {
        PyErr_Format(PyExc_TypeError, "%s: expected 13 arguments, got %zd", K, nargs);
        return NULL;
    }
    PyObject *solve = args[0], *prefix = args[1], *q_obj = args[2];
    if (!PyTuple_Check(prefix) || PyTuple_GET_SIZE(prefix) > 4) {
        PyErr_Format(PyExc_TypeError, "%s: prefix: expected a tuple of at most 4 arguments", K);
        return NULL;
    }
    if (!PyArray_Check(q_obj) || PyArray_NDIM((PyArrayObject *)q_obj) != 2) {
        PyErr_Format(PyExc_ValueError, "%s: q: expected a (B, nv) array", K);
        return NULL;
    }
    npy_intp B = PyArray_DIM((PyArrayObject *)q_obj, 0), nv = PyArray_DIM((PyArrayObject *)q_obj, 1), N = B * nv;
    int has_rate, has_ext, has_K, has_D, has_inv;
    const double *q0 = l1arm_doubles(q_obj, N, K, "q");
    const double *v0 = q0 ? l1arm_doubles(args[3], N, K, "v") : NULL;
    const double *ff = v0 ? l1arm_doubles(args[4], N, K, "tau_ff") : NULL;
    if (!ff)
        return NULL;
    const double *rate = l1arm_optional_doubles(args[5], N, K, "tau_ff_rate", &has_rate);
    const double *ext = (has_rate && !rate) ? NULL : l1arm_optional_doubles(args[6], N, K, "tau_ext", &has_ext);
    if ((has_rate && !rate) || (has_ext && !ext))
        return NULL;
    const double *Kq = l1arm_optional_doubles(args[7], N, K, "stiffness", &has_K);
    const double *Dv = (has_K && !Kq) ? NULL : l1arm_optional_doubles(args[8], N, K, "damping", &has_D);
    if ((has_K && !Kq) || (has_D && !Dv))
        return NULL;
    double h;
    if (l1arm_scalars(args, 9, 1, &h) < 0)
        return NULL;
    long substeps = PyLong_AsLong(args[10]);
    if (substeps == -1 && PyErr_Occurred())
        return NULL;
    has_inv = args[11] != Py_None;
    const npy_int64 *inv = NULL;
    if (has_inv) {
        PyArrayObject *ia = (PyArrayObject *)args[11];
        if (!PyArray_Check(args[11]) || PyArray_TYPE(ia) != NPY_INT64 || !PyArray_IS_C_CONTIGUOUS(ia) ||
            PyArray_SIZE(ia) != nv) {
            PyErr_Format(PyExc_ValueError, "%s: inverse: expected a C-contiguous int64 array of %zd indices", K,
                         (Py_ssize_t)nv);
            return NULL;
        }
        inv = PyArray_DATA(ia);
        for (npy_intp j = 0; j < nv; j++)
            if (inv[j] < 0 || inv[j] >= nv) {
                PyErr_Format(PyExc_ValueError, "%s: inverse: index %lld outside [0, %zd)", K, (long long)inv[j],
                             (Py_ssize_t)nv);
                return NULL;
            }
    }
    int single = PyObject_IsTrue(args[12]);
    if (single < 0 || substeps < 1 || (single && B != 1)) {
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_ValueError, "%s: expected substeps >= 1 and single only for B = 1", K);
        return NULL;
    }

    PyObject *q_new = l1arm_empty_like(q_obj), *v_new = l1arm_empty_like(q_obj), *a_new = l1arm_empty_like(q_obj),
             *tau = l1arm_empty_like(q_obj), *qp = NULL, *vp = NULL, *qc = NULL, *vc = NULL, *tc = NULL,
             *result = NULL;
    double *tp = NULL;
    if (!q_new || !v_new || !a_new || !tau)
        goto done;
    double *q = PyArray_DATA((PyArrayObject *)q_new), *v = PyArray_DATA((PyArrayObject *)v_new),
           *a_out = PyArray_DATA((PyArrayObject *)a_new), *t = PyArray_DATA((PyArrayObject *)tau);
    memcpy(q, q0, sizeof(double) * N);
    memcpy(v, v0, sizeof(double) * N);
    /* what the dynamics are called with: the state itself when the orders agree, else Pinocchio-order copies */
    if (has_inv) {
        qp = l1arm_empty_like(q_obj);
        vp = l1arm_empty_like(q_obj);
        if (!qp || !vp || !(tp = PyMem_Malloc(sizeof(double) * N))) {
            if (!PyErr_Occurred())
                PyErr_NoMemory();
            goto done;
        }
    }
    double *q_call = has_inv ? PyArray_DATA((PyArrayObject *)qp) : q,
           *v_call = has_inv ? PyArray_DATA((PyArrayObject *)vp) : v, *t_pub = has_inv ? tp : t;
    qc = call_view(has_inv ? qp : q_new, nv, single);
    vc = call_view(has_inv ? vp : v_new, nv, single);
    tc = call_view(tau, nv, single);
    if (!qc || !vc || !tc)
        goto done;
    Py_ssize_t np_ = PyTuple_GET_SIZE(prefix);
    PyObject *call[7];
    for (Py_ssize_t i = 0; i < np_; i++)
        call[i] = PyTuple_GET_ITEM(prefix, i);
    call[np_] = qc, call[np_ + 1] = vc, call[np_ + 2] = tc;
    for (long k = 0; k < substeps; k++) {
        double ramp = (double)k + 0.5;
        for (npy_intp i = 0; i < N; i++) {
            double f = has_ext ? ff[i] + ext[i] : ff[i];
            f = has_rate ? f + ramp * (rate[i] * h) : f;
            if (has_K)
                f = f - Kq[i] * q[i];
            if (has_D)
                f = f - Dv[i] * v[i];
            t_pub[i] = f;
        }
        if (has_inv)
            for (npy_intp b = 0; b < B; b++)
                for (npy_intp j = 0; j < nv; j++) {
                    npy_intp i = b * nv + inv[j];
                    q_call[b * nv + j] = q[i], v_call[b * nv + j] = v[i], t[b * nv + j] = t_pub[i];
                }
        PyObject *acc = PyObject_Vectorcall(solve, call, np_ + 3, NULL);
        if (!acc)
            goto done;
        const double *a = l1arm_doubles(acc, N, K, "the dynamics' accelerations");
        if (!a) {
            Py_DECREF(acc);
            goto done;
        }
        for (npy_intp b = 0; b < B; b++)
            for (npy_intp j = 0; j < nv; j++)  /* a is Pinocchio order: joint j is public inv[j] */
                a_out[b * nv + (has_inv ? inv[j] : j)] = a[b * nv + j];
        Py_DECREF(acc);
        for (npy_intp i = 0; i < N; i++) {
            v[i] = v[i] + h * a_out[i];
            q[i] = q[i] + h * v[i];
        }
    }
    /* handed out by BatchPlant.state() as they are: nobody may write to a state the engine recorded */
    PyArray_CLEARFLAGS((PyArrayObject *)q_new, NPY_ARRAY_WRITEABLE);
    PyArray_CLEARFLAGS((PyArrayObject *)v_new, NPY_ARRAY_WRITEABLE);
    result = Py_BuildValue("(OOO)", q_new, v_new, a_new);
done:
    PyMem_Free(tp);
    Py_XDECREF(qc); Py_XDECREF(vc); Py_XDECREF(tc); Py_XDECREF(qp); Py_XDECREF(vp);
    Py_XDECREF(q_new); Py_XDECREF(v_new); Py_XDECREF(a_new); Py_XDECREF(tau);
    return result;
}

static PyMethodDef methods[] = {
    {"period", (PyCFunction)(void (*)(void))period, METH_FASTCALL, "One plant period of B runs (see module doc)."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_plant_kernel, "The plant's compiled period.", methods)
