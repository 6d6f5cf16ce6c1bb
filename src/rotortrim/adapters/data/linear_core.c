/* @HEADER@
 *
 * An FMI @FMI@ co-simulation FMU of the linear model x' = A dx + B du about a trim (rotortrim.flight.linear):
 * dx = x - x_trim, du = u - u_trim. Inputs: the controls u [rad]; outputs: the states x = x_trim + dx (SI).
 * Self-contained: C99 and the C library only, no Python, no other file.
 *
 * Integration: exact for inputs held constant over each communication step (zero-order hold). For a step
 * of h seconds dx(t + h) = Phi dx(t) + Gamma du(t), with [Phi Gamma; 0 I] = expm([A B; 0 0] h), the matrix
 * exponential computed here (scaling and squaring of the Taylor series, ||M / 2^s||_1 <= 1/2, summed until
 * a term is below 1e-18 of the sum) once per step size and kept while the step size does not change.
 * Any step size is allowed; what an input does between two communication points is not seen (held).
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#define FMI_EXPORT __declspec(dllexport)
#else
#define FMI_EXPORT __attribute__((visibility("default")))
#endif

/* ------------------------------------------------------------------------- the model (any FMI version) */
#define NX @NX@
#define NU @NU@
#define NM (NX + NU)
static const char GUID[] = "@GUID@";
/* value references: inputs 0 .. NU-1 (the controls), outputs NU .. NU+NX-1 (the states) */
static const double A[NX][NX] = @A@;
static const double B[NX][NU] = @B@;
static const double X_TRIM[NX] = @X0@;
static const double U_TRIM[NU] = @U0@;
static const double U_MIN[NU] = @UMIN@;
static const double U_MAX[NU] = @UMAX@;
static const char *const U_NAME[NU] = @UNAMES@;

typedef void (*AnyFunction)(void);
typedef struct Model {
    void (*report)(struct Model *m, const char *message); /* the FMI version's logger call */
    AnyFunction logger;
    void *env;
    char name[256];
    double dx[NX], u[NU], t;
    int have_step;
    double h, phi[NX][NX], gam[NX][NU];
} Model;

static int fail(Model *m, const char *fmt, ...) { /* report an error; returns 1 */
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (m && m->report && m->logger) m->report(m, buf);
    return 1;
}

static double norm1(const double *a) { /* largest column sum of an NM x NM matrix */
    double best = 0.0;
    for (int j = 0; j < NM; j++) {
        double s = 0.0;
        for (int i = 0; i < NM; i++) s += fabs(a[i * NM + j]);
        if (s > best) best = s;
    }
    return best;
}

static void mul(const double *a, const double *b, double *c) { /* c = a b, NM x NM, c apart from a, b */
    for (int i = 0; i < NM; i++)
        for (int j = 0; j < NM; j++) {
            double s = 0.0;
            for (int k = 0; k < NM; k++) s += a[i * NM + k] * b[k * NM + j];
            c[i * NM + j] = s;
        }
}

static void expm(double *m, double *e) { /* e = exp(m); m is scaled in place */
    double term[NM * NM], next[NM * NM];
    int s = 0;
    double n = norm1(m);
    while (n > 0.5 && s < 1000) { n *= 0.5; s++; }
    double scale = ldexp(1.0, -s);
    for (int i = 0; i < NM * NM; i++) m[i] *= scale;
    memset(e, 0, sizeof(double) * NM * NM);
    for (int i = 0; i < NM; i++) e[i * NM + i] = 1.0;
    memcpy(term, e, sizeof term);
    for (int k = 1; k <= 60; k++) {
        mul(term, m, next);
        for (int i = 0; i < NM * NM; i++) { term[i] = next[i] / k; e[i] += term[i]; }
        if (norm1(term) <= 1e-18 * norm1(e)) break;
    }
    for (int q = 0; q < s; q++) {
        mul(e, e, next);
        memcpy(e, next, sizeof next);
    }
}

static void discretise(Model *m, double h) {
    double big[NM * NM], e[NM * NM];
    memset(big, 0, sizeof big);
    for (int i = 0; i < NX; i++) {
        for (int j = 0; j < NX; j++) big[i * NM + j] = A[i][j] * h;
        for (int j = 0; j < NU; j++) big[i * NM + NX + j] = B[i][j] * h;
    }
    expm(big, e);
    for (int i = 0; i < NX; i++) {
        for (int j = 0; j < NX; j++) m->phi[i][j] = e[i * NM + j];
        for (int j = 0; j < NU; j++) m->gam[i][j] = e[i * NM + NX + j];
    }
    m->h = h;
    m->have_step = 1;
}

static void to_trim(Model *m) {
    memset(m->dx, 0, sizeof m->dx);
    memcpy(m->u, U_TRIM, sizeof m->u);
    m->t = 0.0;
}

static Model *new_model(const char *name) {
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "");
    to_trim(m);
    return m;
}

#define VR_TIME 1000 /* FMI 3.0's independent variable */

static int get_value(Model *m, unsigned vr, double *value) {
    if (vr == VR_TIME) *value = m->t;
    else if (vr < NU) *value = m->u[vr];
    else if (vr < NU + NX) *value = X_TRIM[vr - NU] + m->dx[vr - NU];
    else return fail(m, "get: no variable with value reference %u", vr);
    return 0;
}

static int set_input(Model *m, unsigned vr, double value) {
    if (vr >= NU) return fail(m, "set: value reference %u is not an input (inputs: 0..%d)", vr, NU - 1);
    if (!isfinite(value) || value < U_MIN[vr] || value > U_MAX[vr])
        return fail(m, "input %s = %g rad: outside its range %g .. %g rad", U_NAME[vr], value, U_MIN[vr], U_MAX[vr]);
    m->u[vr] = value;
    return 0;
}

static int step(Model *m, double t, double h) { /* dx(t + h) = Phi dx(t) + Gamma du(t) */
    if (!(h > 0.0) || !isfinite(h)) return fail(m, "doStep: communicationStepSize %g: must be positive", h);
    if (!m->have_step || h != m->h) discretise(m, h);
    double du[NU], next[NX];
    for (int j = 0; j < NU; j++) du[j] = m->u[j] - U_TRIM[j];
    for (int i = 0; i < NX; i++) {
        double s = 0.0;
        for (int j = 0; j < NX; j++) s += m->phi[i][j] * m->dx[j];
        for (int j = 0; j < NU; j++) s += m->gam[i][j] * du[j];
        if (!isfinite(s)) return fail(m, "doStep at t = %g s: state %d is no longer finite", t, i);
        next[i] = s;
    }
    memcpy(m->dx, next, sizeof next);
    m->t = t + h;
    return 0;
}
