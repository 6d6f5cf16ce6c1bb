
/* ------------------------------------------------------------------------------ the FMI 3.0 API */
/* FMI 3.0 types (fmi3PlatformTypes.h, fmi3FunctionTypes.h) */
typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef double fmi3Float64;
typedef bool fmi3Boolean;
typedef const char *fmi3String;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean *, fmi3Float64 *);

static void report3(Model *m, const char *message) {
    ((fmi3LogMessageCallback)m->logger)(m->env, fmi3Error, "logStatusError", message);
}

FMI_EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

FMI_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi3OK;
}

FMI_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible, fmi3Boolean logging,
    fmi3Boolean event_mode, fmi3Boolean early_return, const fmi3ValueReference required[], size_t n_required,
    fmi3InstanceEnvironment env, fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    (void)resources; (void)visible; (void)logging; (void)early_return; (void)required; (void)n_required;
    (void)update;
    Model probe;
    memset(&probe, 0, sizeof probe);
    probe.report = report3;
    probe.logger = (AnyFunction)log;
    probe.env = env;
    if (event_mode) { fail(&probe, "event mode: this FMU has no events"); return NULL; }
    if (!token || strcmp(token, GUID) != 0) {
        fail(&probe, "instantiationToken %s does not match this FMU's %s", token ? token : "(none)", GUID);
        return NULL;
    }
    Model *m = new_model(name);
    if (!m) { fail(&probe, "out of memory"); return NULL; }
    m->report = probe.report; m->logger = probe.logger; m->env = probe.env;
    return m;
}

FMI_EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }

FMI_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol,
                                                  fmi3Float64 start, fmi3Boolean stop_defined, fmi3Float64 stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    Model *m = (Model *)c;
    if (!isfinite(start)) { fail(m, "startTime %g: not finite", start); return fmi3Error; }
    m->t = start;
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { (void)c; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance c) { (void)c; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }
FMI_EXPORT fmi3Status fmi3Reset(fmi3Instance c) { to_trim((Model *)c); return fmi3OK; }

FMI_EXPORT fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[],
                                     size_t nv) {
    if (nv != n) { fail((Model *)c, "fmi3GetFloat64: %zu values for %zu scalar variables", nv, n); return fmi3Error; }
    for (size_t i = 0; i < n; i++)
        if (get_value((Model *)c, vr[i], &v[i])) return fmi3Error;
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[],
                                     size_t nv) {
    if (nv != n) { fail((Model *)c, "fmi3SetFloat64: %zu values for %zu scalar variables", nv, n); return fmi3Error; }
    for (size_t i = 0; i < n; i++)
        if (set_input((Model *)c, vr[i], v[i])) return fmi3Error;
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior,
                                 fmi3Boolean *event_needed, fmi3Boolean *terminate, fmi3Boolean *early_return,
                                 fmi3Float64 *last_time) {
    (void)no_prior;
    Model *m = (Model *)c;
    int bad = step(m, t, h);
    if (event_needed) *event_needed = false;
    if (terminate) *terminate = false;
    if (early_return) *early_return = false;
    if (last_time) *last_time = m->t;
    return bad ? fmi3Error : fmi3OK;
}

/* Everything else of the FMI 3.0 API: not supported (the FMU has Float64 variables only, no events, no
 * clocks, no model-exchange or scheduled-execution interface, no FMU state). Each reports an error. */
#define UNSUPPORTED(name) \
    FMI_EXPORT fmi3Status name(fmi3Instance c) { fail((Model *)c, #name ": not supported by this FMU"); return fmi3Error; }
#define NO_INSTANCE(name) \
    FMI_EXPORT fmi3Instance name(void) { return NULL; }
NO_INSTANCE(fmi3InstantiateModelExchange)
NO_INSTANCE(fmi3InstantiateScheduledExecution)
@UNSUPPORTED@
