/* Two independent-joint controllers for the PUMA 560 as FMI 2.0 co-simulation FMUs, written
 * against the FMI 2.0 headers fmpy ships (fmpy/c-code), not built by this project's Rust
 * export layer: the foreign controllers of the tests and of the README's worked example.
 *
 *   PidDeg     (-DLAW_PID_DEG):    u = Kp e + Ki z + Kd ė in degrees (e = theta_ref - theta,
 *                                  z = ∫e), sampled every Ts (default 2 ms), no model.
 *   PdGravity  (-DLAW_PD_GRAVITY): u = P e + D ė + g(q) in radians, with gravity feed-forward
 *                                  on joints 2 and 3 from three coefficients, every `period`.
 *
 * The variable table (names, value references, units, start values) is model.h, written by
 * build.py with the modelDescription.xml from one table. Timing: at fmi2DoStep(t, h) the law
 * samples its inputs if a sample is due at t and publishes the command at t + h (a one-step
 * computational delay: no output depends directly on an input); between samples it holds. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h" /* NVARS, VR_* offsets, START[], MODEL_GUID, CAUSALITY[] */

#define NJ 6

typedef enum { INSTANTIATED, INIT_MODE, STEPPING, TERMINATED, FAILED } Phase;

typedef struct {
    double v[NVARS + 1]; /* by value reference, 1-based */
    double z[NJ];        /* integral of e (PidDeg) */
    double e_last[NJ];
    double t_last;
    int has_last;
    long next_sample;
    Phase phase;
    const fmi2CallbackFunctions *cb;
    char name[64];
} Ctl;

static void logf_(Ctl *c, fmi2Status s, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (c->cb && c->cb->logger)
        c->cb->logger(c->cb->componentEnvironment, c->name, s, s == fmi2Error ? "logStatusError" : "logAll", "%s", buf);
}

static double period(const Ctl *c) { return c->v[VR_PERIOD]; }

/* The law at time t from the inputs now in v[]; writes the outputs. */
static void law(Ctl *c, double t) {
    double ts = period(c);
    if (ts > 0.0 && t + 1e-9 * ts < (double)c->next_sample * ts) return; /* hold */
    if (ts > 0.0) c->next_sample = (long)floor((t + 1e-9 * ts) / ts) + 1;
    for (int i = 0; i < NJ; i++) {
        double e = c->v[VR_REF + i] - c->v[VR_POS + i];
        double ed = c->v[VR_RATE_REF + i] - c->v[VR_RATE + i];
#ifdef LAW_PID_DEG
        if (c->has_last) c->z[i] += c->e_last[i] * (t - c->t_last);
        c->v[VR_OUT + i] = c->v[VR_KP + i] * e + c->v[VR_KI + i] * c->z[i] + c->v[VR_KD + i] * ed;
#else
        c->v[VR_OUT + i] = c->v[VR_KP + i] * e + c->v[VR_KD + i] * ed;
#endif
        c->e_last[i] = e;
    }
#ifdef LAW_PD_GRAVITY
    {
        double q2 = c->v[VR_POS + 1], q23 = c->v[VR_POS + 1] + c->v[VR_POS + 2];
        double a = c->v[VR_G_C2], b = c->v[VR_G_C23], s = c->v[VR_G_S23];
        c->v[VR_OUT + 1] += a * cos(q2) + b * cos(q23) + s * sin(q23);
        c->v[VR_OUT + 2] += b * cos(q23) + s * sin(q23);
    }
#endif
    c->t_last = t;
    c->has_last = 1;
}

/* ---- FMI 2.0 common ------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)location; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, MODEL_GUID) != 0) return NULL;
    Ctl *c = calloc(1, sizeof(Ctl));
    if (!c) return NULL;
    c->cb = cb;
    snprintf(c->name, sizeof c->name, "%s", name ? name : "controller");
    for (int k = 1; k <= NVARS; k++) c->v[k] = START[k];
    c->phase = INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop) {
    (void)c; (void)tolDefined; (void)tol; (void)start; (void)stopDefined; (void)stop;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ((Ctl *)c)->phase = INIT_MODE;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component p) {
    Ctl *c = p;
    if (!(period(c) >= 0.0) || !isfinite(period(c))) {
        logf_(c, fmi2Error, "the sample period must be finite and >= 0, got %g", period(c));
        c->phase = FAILED;
        return fmi2Error;
    }
    c->phase = STEPPING;
    law(c, 0.0); /* the initial output: the law at the start time */
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    ((Ctl *)c)->phase = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component p) {
    Ctl *c = p;
    const fmi2CallbackFunctions *cb = c->cb;
    char name[64];
    memcpy(name, c->name, sizeof name);
    memset(c, 0, sizeof *c);
    c->cb = cb;
    memcpy(c->name, name, sizeof name);
    for (int k = 1; k <= NVARS; k++) c->v[k] = START[k];
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component p, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Ctl *c = p;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < 1 || vr[i] > NVARS) {
            logf_(c, fmi2Error, "fmi2GetReal: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
        value[i] = c->v[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component p, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Ctl *c = p;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < 1 || vr[i] > NVARS || CAUSALITY[vr[i]] == 'o') {
            logf_(c, fmi2Error, "fmi2SetReal: value reference %u is not settable", vr[i]);
            return fmi2Error;
        }
        if (CAUSALITY[vr[i]] == 'p' && c->phase == STEPPING) {
            logf_(c, fmi2Error, "fmi2SetReal: parameter %u is fixed after initialization", vr[i]);
            return fmi2Error;
        }
        if (!isfinite(value[i])) {
            logf_(c, fmi2Error, "fmi2SetReal: value reference %u: %g is not finite", vr[i], value[i]);
            return fmi2Error;
        }
        c->v[vr[i]] = value[i];
    }
    return fmi2OK;
}

#define NO_VARS(T, F, CONST)                                                                   \
    fmi2Status F(fmi2Component c, const fmi2ValueReference vr[], size_t n, CONST T value[]) { \
        (void)value;                                                                          \
        if (n == 0) return fmi2OK;                                                            \
        logf_((Ctl *)c, fmi2Error, #F ": this model has no such variable (%u)", vr[0]);      \
        return fmi2Error;                                                                     \
    }
NO_VARS(fmi2Integer, fmi2GetInteger, )
NO_VARS(fmi2Boolean, fmi2GetBoolean, )
NO_VARS(fmi2String, fmi2GetString, )
NO_VARS(fmi2Integer, fmi2SetInteger, const)
NO_VARS(fmi2Boolean, fmi2SetBoolean, const)
NO_VARS(fmi2String, fmi2SetString, const)

static fmi2Status unsupported(fmi2Component c, const char *what) {
    logf_((Ctl *)c, fmi2Error, "%s is not supported", what);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2GetFMUstate"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "fmi2SetFMUstate"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                        fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

/* ---- FMI 2.0 co-simulation ------------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component p, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Ctl *c = p;
    (void)noSetPrior;
    if (c->phase != STEPPING) {
        logf_(c, fmi2Error, "fmi2DoStep is not allowed before initialization or after an error");
        return fmi2Error;
    }
    if (!(h > 0.0)) {
        logf_(c, fmi2Error, "fmi2DoStep: the step size must be > 0, got %g", h);
        return fmi2Error;
    }
    law(c, t);
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetRealStatus");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetStringStatus");
}

/* ---- FMI 2.0 model exchange: not offered (the XML declares co-simulation only); the
 * functions exist so that importers that resolve every symbol load the library. ---------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) { return unsupported(c, "fmi2EnterEventMode"); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e) { (void)e; return unsupported(c, "fmi2NewDiscreteStates"); }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return unsupported(c, "fmi2EnterContinuousTimeMode"); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean n, fmi2Boolean *e, fmi2Boolean *t) {
    (void)n; (void)e; (void)t;
    return unsupported(c, "fmi2CompletedIntegratorStep");
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { (void)t; return unsupported(c, "fmi2SetTime"); }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    (void)x; (void)n;
    return unsupported(c, "fmi2SetContinuousStates");
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real d[], size_t n) { (void)d; (void)n; return unsupported(c, "fmi2GetDerivatives"); }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t n) {
    (void)e; (void)n;
    return unsupported(c, "fmi2GetEventIndicators");
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    (void)x; (void)n;
    return unsupported(c, "fmi2GetContinuousStates");
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    (void)x; (void)n;
    return unsupported(c, "fmi2GetNominalsOfContinuousStates");
}
