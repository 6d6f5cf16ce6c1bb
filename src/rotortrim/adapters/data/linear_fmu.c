/* @HEADER@
 *
 * An FMI 2.0 co-simulation FMU of the linear model x' = A dx + B du about a trim (rotortrim.flight.linear):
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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#define FMI2_Export __declspec(dllexport)
#else
#define FMI2_Export __attribute__((visibility("default")))
#endif

/* FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h: the standard's "default" platform) */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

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

typedef struct {
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    char name[256];
    double dx[NX], u[NU], t;
    int have_step;
    double h, phi[NX][NX], gam[NX][NU];
} Model;

static fmi2Status fail(Model *m, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (m && m->logger) m->logger(m->env, m->name, fmi2Error, "error", "%s", buf);
    return fmi2Error;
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

FMI2_Export const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_Export const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                                          const fmi2CallbackFunctions *cb, fmi2Boolean visible,
                                          fmi2Boolean logging) {
    (void)location; (void)visible; (void)logging;
    Model probe;
    memset(&probe, 0, sizeof probe);
    if (cb) { probe.logger = cb->logger; probe.env = cb->componentEnvironment; }
    snprintf(probe.name, sizeof probe.name, "%s", name ? name : "");
    if (type != fmi2CoSimulation) { fail(&probe, "this FMU is co-simulation only"); return NULL; }
    if (!guid || strcmp(guid, GUID) != 0) {
        fail(&probe, "GUID %s does not match this FMU's %s", guid ? guid : "(none)", GUID);
        return NULL;
    }
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) { fail(&probe, "out of memory"); return NULL; }
    *m = probe;
    to_trim(m);
    return m;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { free(c); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                           fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    Model *m = (Model *)c;
    if (!isfinite(start)) return fail(m, "startTime %g: not finite", start);
    m->t = start;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    to_trim((Model *)c);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < NU) value[i] = m->u[vr[i]];
        else if (vr[i] < NU + NX) value[i] = X_TRIM[vr[i] - NU] + m->dx[vr[i] - NU];
        else return fail(m, "fmi2GetReal: no variable with value reference %u", vr[i]);
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Real value[]) {
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NU) return fail(m, "fmi2SetReal: value reference %u is not an input (inputs: 0..%d)", vr[i], NU - 1);
        if (!isfinite(value[i]) || value[i] < U_MIN[vr[i]] || value[i] > U_MAX[vr[i]])
            return fail(m, "input %s = %g rad: outside its range %g .. %g rad", U_NAME[vr[i]], value[i],
                        U_MIN[vr[i]], U_MAX[vr[i]]);
        m->u[vr[i]] = value[i];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    (void)no_prior;
    Model *m = (Model *)c;
    if (!(h > 0.0) || !isfinite(h)) return fail(m, "fmi2DoStep: communicationStepSize %g: must be positive", h);
    if (!m->have_step || h != m->h) discretise(m, h);
    double du[NU], next[NX];
    for (int j = 0; j < NU; j++) du[j] = m->u[j] - U_TRIM[j];
    for (int i = 0; i < NX; i++) {
        double s = 0.0;
        for (int j = 0; j < NX; j++) s += m->phi[i][j] * m->dx[j];
        for (int j = 0; j < NU; j++) s += m->gam[i][j] * du[j];
        if (!isfinite(s)) return fail(m, "fmi2DoStep at t = %g s: state %d is no longer finite", t, i);
        next[i] = s;
    }
    memcpy(m->dx, next, sizeof next);
    m->t = t + h;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) { return fail((Model *)c, "fmi2CancelStep: no asynchronous steps"); }

static fmi2Status unsupported(fmi2Component c, const char *what) {
    return fail((Model *)c, "%s: not supported by this FMU", what);
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2GetInteger (it has no Integer variables)") : fmi2OK;
}
FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2GetBoolean (it has no Boolean variables)") : fmi2OK;
}
FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2GetString (it has no String variables)") : fmi2OK;
}
FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Integer v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2SetInteger (it has no Integer variables)") : fmi2OK;
}
FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Boolean v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2SetBoolean (it has no Boolean variables)") : fmi2OK;
}
FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2SetString (it has no String variables)") : fmi2OK;
}
FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2GetFMUstate"); }
FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "fmi2SetFMUstate"); }
FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}
FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2SerializeFMUstate");
}
FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)b; (void)n; (void)s;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                                    const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                                    fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                                   const fmi2Integer order[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)order; (void)v;
    return unsupported(c, "fmi2SetRealInputDerivatives (inputs are held over each step)");
}
FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                                    const fmi2Integer order[], fmi2Real v[]) {
    (void)vr; (void)n; (void)order; (void)v;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}
FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetStatus (steps are synchronous)");
}
FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    Model *m = (Model *)c;
    if (k == fmi2LastSuccessfulTime) { *v = m->t; return fmi2OK; }
    return unsupported(c, "fmi2GetRealStatus of this kind");
}
FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetIntegerStatus");
}
FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetBooleanStatus");
}
FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetStringStatus");
}
