/* controllers._l1_kernel: one sample of the sampled L1 law for B runs (eqs. 12-15 of docs/model.md).
 *
 * The one implementation of the closed-form sample, called by controllers/l1_batch.py (and through
 * it by MRAC, whose C(s) rows are Ad = 0, Bd = (1, 0)) for every B: a single run is a batch of one.
 * The closed form is the one documented in l1_batch.py: with x1 = r_hat - r, x2 = eta_hat - (a_m r + u)
 * and exp([[alpha, -1], [kappa, 0]] dt) = [[a11, a12], [a21, a22]],
 *     r_hat+ = r + a11 x1 + a12 x2,  d_eta = a21 x1 + (a22 - 1) x2,
 *     theta+ = theta + gp rho pi_t d_eta / kappa,  sigma+ = sigma + gp pi_s d_eta / kappa,
 *     (u, u_dot)+ = Ad (u, u_dot) + Bd eta_hat+,
 * with kappa = gp (pi_t rho^2 + pi_s) and the projection's scale factors pi held over the sample
 * (pi = 1 inside the projection's free region, where kappa is one number per run and no clip is
 * needed; outside it, per joint, with the estimates clipped to their bounds).
 *
 * Per-run parameters, one row of `par` (B, 14):
 *   gp, alpha, a_m, inner, theta_bound, sigma_bound, epsilon, running_max, Ad00, Ad01, Ad10, Ad11, Bd0, Bd1.
 */
#include "ndarray_args.h"
#include <complex.h>
#include <math.h>

enum { P_GP, P_ALPHA, P_AM, P_INNER, P_TB, P_SB, P_EPS, P_RUNMAX, P_AD00, P_AD01, P_AD10, P_AD11, P_BD0, P_BD1,
       N_PAR };
enum { R, TH, SG, U, UD, N_ROWS };
static const char K[] = "l1 kernel step";

/* exp([[alpha, -1], [kappa, 0]] dt) by Sylvester's formula over the eigenvalues (complex when
 * 4 kappa > alpha^2), with the repeated-root limit where they coincide: out = (a11, a12, a21, a22). */
static void transition(double alpha, double kappa, double dt, double out[4]) {
    double complex disc = csqrt(CMPLX(alpha * alpha - 4.0 * kappa, 0.0));
    double complex l1 = 0.5 * (alpha + disc), l2 = 0.5 * (alpha - disc);
    double c0, c1;
    if (cabs(l1 - l2) < 1e-9 * fmax(1.0, fabs(alpha))) {
        double e = exp(0.5 * alpha * dt);
        c0 = e * (1.0 - 0.5 * alpha * dt);
        c1 = e * dt;
    } else {
        double complex e1 = cexp(l1 * dt), e2 = cexp(l2 * dt);
        c0 = creal((l1 * e2 - l2 * e1) / (l1 - l2));
        c1 = creal((e1 - e2) / (l1 - l2));
    }
    out[0] = c0 + c1 * alpha;
    out[1] = -c1;
    out[2] = c1 * kappa;
    out[3] = c0;
}

/* Proj(theta, y) / y of the smooth projection (controllers/projection.py), 1 where y = 0. */
static inline double projection_scale(double theta, double y, double bound, double eps) {
    double f = ((1.0 + eps) * theta * theta - bound * bound) / (eps * bound * bound);
    return (f > 0.0 && y * theta > 0.0) ? 1.0 - fmin(f, 1.0) : 1.0;
}

static inline double clip(double x, double bound) {
    return x < -bound ? -bound : (x > bound ? bound : x);
}

/* step(par, x, rho, r_tilde, r, u_pred, active, dt) -> (x+, rho+, r_tilde+, u, u_dot), new arrays;
 * (u, u_dot) are C(s)'s output before this sample (rows 3 and 4 of x), the command held over it.
 * x (B, 5, n): [r_hat; theta; sigma; u; u_dot]; rho (B,); r_tilde, r, u_pred (B, n) (u_pred None: the
 * predictor sees C(s)'s own u); active (B,) bool or None. Inactive runs keep x, rho and r_tilde. */
static PyObject *step(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 8) {
        PyErr_Format(PyExc_TypeError, "%s: expected 8 arguments, got %zd", K, nargs);
        return NULL;
    }
    PyObject *x_obj = args[1];
    if (!PyArray_Check(x_obj) || PyArray_NDIM((PyArrayObject *)x_obj) != 3 ||
        PyArray_DIM((PyArrayObject *)x_obj, 1) != N_ROWS) {
        PyErr_Format(PyExc_ValueError, "%s: x: expected a (B, 5, n) array", K);
        return NULL;
    }
    npy_intp B = PyArray_DIM((PyArrayObject *)x_obj, 0), n = PyArray_DIM((PyArrayObject *)x_obj, 2);
    int has_up, has_active;
    const double *par = l1arm_doubles(args[0], B * N_PAR, K, "par");
    const double *x = par ? l1arm_doubles(x_obj, B * N_ROWS * n, K, "x") : NULL;
    const double *rho0 = x ? l1arm_doubles(args[2], B, K, "rho") : NULL;
    const double *rt0 = rho0 ? l1arm_doubles(args[3], B * n, K, "r_tilde") : NULL;
    const double *r = rt0 ? l1arm_doubles(args[4], B * n, K, "r") : NULL;
    if (!r)
        return NULL;
    const double *up_all = l1arm_optional_doubles(args[5], B * n, K, "u_pred", &has_up);
    if (has_up && !up_all)
        return NULL;
    const npy_bool *active = l1arm_optional_mask(args[6], B, K, "active", &has_active);
    if (has_active && !active)
        return NULL;
    double dt;
    if (l1arm_scalars(args, 7, 1, &dt) < 0)
        return NULL;

    PyObject *x_new = l1arm_empty_like(x_obj), *rho_new = l1arm_empty_like(args[2]),
             *rt_new = l1arm_empty_like(args[4]), *u_out = l1arm_empty_like(args[4]),
             *ud_out = l1arm_empty_like(args[4]);
    if (!x_new || !rho_new || !rt_new || !u_out || !ud_out) {
        Py_XDECREF(x_new); Py_XDECREF(rho_new); Py_XDECREF(rt_new); Py_XDECREF(u_out); Py_XDECREF(ud_out);
        return NULL;
    }
    double *xo = PyArray_DATA((PyArrayObject *)x_new), *rho = PyArray_DATA((PyArrayObject *)rho_new),
           *rt = PyArray_DATA((PyArrayObject *)rt_new), *uo = PyArray_DATA((PyArrayObject *)u_out),
           *udo = PyArray_DATA((PyArrayObject *)ud_out);
    for (npy_intp b = 0; b < B; b++) {
        const double *p = par + b * N_PAR, *xb = x + b * N_ROWS * n, *rb = r + b * n;
        double *ob = xo + b * N_ROWS * n, *rtb = rt + b * n;
        memcpy(uo + b * n, xb + U * n, sizeof(double) * n);
        memcpy(udo + b * n, xb + UD * n, sizeof(double) * n);
        if (has_active && !active[b]) {
            rho[b] = rho0[b];
            memcpy(ob, xb, sizeof(double) * N_ROWS * n);
            memcpy(rtb, rt0 + b * n, sizeof(double) * n);
            continue;
        }
        double r_norm = 0.0, est = 0.0;
        for (npy_intp j = 0; j < n; j++) {
            r_norm = l1arm_max(r_norm, fabs(rb[j]));
            est = l1arm_max(est, l1arm_max(fabs(xb[TH * n + j]), fabs(xb[SG * n + j])));
        }
        double rh = p[P_RUNMAX] != 0.0 ? l1arm_max(rho0[b], r_norm) : r_norm;
        rho[b] = rh;
        const double gp = p[P_GP], a_m = p[P_AM];
        const double *up = has_up ? up_all + b * n : xb + U * n;
        int free = est < p[P_INNER];
        double tr[4], g = 0.0;
        if (free) {
            double kappa = gp * (rh * rh + 1.0);
            transition(p[P_ALPHA], kappa, dt, tr);
            g = 1.0 / (rh * rh + 1.0);  /* = gp / kappa, and finite at gamma = 0 (kappa = 0: d_eta = 0) */
        }
        for (npy_intp j = 0; j < n; j++) {
            double rj = rb[j], theta = xb[TH * n + j], sigma = xb[SG * n + j];
            double x1 = xb[R * n + j] - rj;
            double x2 = (theta * rh + sigma) - (a_m * rj + up[j]);
            double th_new, sg_new;
            rtb[j] = x1;
            if (free) {
                double d_eta = tr[2] * x1 + (tr[3] - 1.0) * x2;
                ob[R * n + j] = rj + (tr[0] * x1 + tr[1] * x2);
                th_new = theta + (rh * g) * d_eta;
                sg_new = sigma + g * d_eta;
            } else {
                double tb = p[P_TB], sb = p[P_SB], eps = p[P_EPS];
                double pi_t = projection_scale(theta, x1 * rh, tb, eps), pi_s = projection_scale(sigma, x1, sb, eps);
                double kappa = gp * (pi_t * rh * rh + pi_s), tj[4];
                transition(p[P_ALPHA], kappa, dt, tj);
                double d_eta = tj[2] * x1 + (tj[3] - 1.0) * x2;
                double integral = d_eta / (kappa > 0.0 ? kappa : INFINITY);
                ob[R * n + j] = rj + (tj[0] * x1 + tj[1] * x2);
                th_new = clip(theta + (gp * rh) * pi_t * integral, tb);
                sg_new = clip(sigma + gp * pi_s * integral, sb);
            }
            double eta = th_new * rh + sg_new, u = xb[U * n + j], ud = xb[UD * n + j];
            ob[TH * n + j] = th_new;
            ob[SG * n + j] = sg_new;
            ob[U * n + j] = (p[P_AD00] * u + p[P_AD01] * ud) + p[P_BD0] * eta;
            ob[UD * n + j] = (p[P_AD10] * u + p[P_AD11] * ud) + p[P_BD1] * eta;
        }
    }
    return Py_BuildValue("(NNNNN)", x_new, rho_new, rt_new, u_out, ud_out);
}

/* eta(x, rho) -> eta_hat = theta rho + sigma, (B, n), a new array. */
static PyObject *eta(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2 || !PyArray_Check(args[0]) || PyArray_NDIM((PyArrayObject *)args[0]) != 3) {
        PyErr_Format(PyExc_TypeError, "l1 kernel eta: expected (x (B, 5, n), rho (B,))");
        return NULL;
    }
    npy_intp B = PyArray_DIM((PyArrayObject *)args[0], 0), n = PyArray_DIM((PyArrayObject *)args[0], 2);
    const double *x = l1arm_doubles(args[0], B * N_ROWS * n, "l1 kernel eta", "x");
    const double *rho = x ? l1arm_doubles(args[1], B, "l1 kernel eta", "rho") : NULL;
    if (!rho)
        return NULL;
    npy_intp dims[2] = {B, n};
    PyObject *out = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!out)
        return NULL;
    double *o = PyArray_DATA((PyArrayObject *)out);
    for (npy_intp b = 0; b < B; b++)
        for (npy_intp j = 0; j < n; j++)
            o[b * n + j] = x[(b * N_ROWS + TH) * n + j] * rho[b] + x[(b * N_ROWS + SG) * n + j];
    return out;
}

/* transition(alpha, kappa, dt) -> (a11, a12, a21, a22): exposed for the tests' comparison with expm. */
static PyObject *py_transition(PyObject *self, PyObject *args) {
    double alpha, kappa, dt, out[4];
    if (!PyArg_ParseTuple(args, "ddd", &alpha, &kappa, &dt))
        return NULL;
    transition(alpha, kappa, dt, out);
    return Py_BuildValue("(dddd)", out[0], out[1], out[2], out[3]);
}

static PyMethodDef methods[] = {
    {"step", (PyCFunction)(void (*)(void))step, METH_FASTCALL, "One sample of B runs of the L1 law."},
    {"eta", (PyCFunction)(void (*)(void))eta, METH_FASTCALL, "eta_hat = theta rho + sigma."},
    {"transition", py_transition, METH_VARARGS, "exp([[alpha, -1], [kappa, 0]] dt) as (a11, a12, a21, a22)."},
    {NULL, NULL, 0, NULL},
};

L1ARM_MODULE(_l1_kernel, "The L1 law's compiled sample.", methods)
