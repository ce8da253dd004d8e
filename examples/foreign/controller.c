/* Two independent-joint controllers for the PUMA 560 as FMI co-simulation FMUs, written
 * against the FMI headers fmpy ships (fmpy/c-code), not built by this project's Rust export
 * layer: the foreign controllers of the tests and of the README's worked example.
 *
 *   PidDeg     (-DLAW_PID_DEG):    u = Kp e + Ki z + Kd ė in degrees (e = theta_ref - theta,
 *                                  z = ∫e), sampled every Ts (default 2 ms), no model.
 *   PdGravity  (-DLAW_PD_GRAVITY): u = P e + D ė + g(q) in radians, with gravity feed-forward
 *                                  on joints 2 and 3 from three coefficients, every `period`.
 *
 * Built for FMI 2.0 by default, for FMI 3.0 with -DFMI3 (PidDeg3: the same law and names, its
 * API the FMI 3.0 co-simulation calls in step mode; no event mode, no FMU states).
 *
 * The variable table (names, value references, units, start values) is model.h, written by
 * build.py with the modelDescription.xml from one table. Timing: at fmi2DoStep / fmi3DoStep(t,
 * h) the law samples its inputs if a sample is due at t and publishes the command at t + h (a
 * one-step computational delay: no output depends directly on an input); between samples it
 * holds. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef FMI3
#include "fmi3Functions.h"
#else
#include "fmi2Functions.h"
#endif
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
#ifdef FMI3
    double t_start; /* the experiment's start time */
    fmi3LogMessageCallback log;
    fmi3InstanceEnvironment env;
#else
    const fmi2CallbackFunctions *cb;
#endif
    char name[64];
} Ctl;

/* Logs an error (the only messages these models log). */
static void logf_(Ctl *c, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
#ifdef FMI3
    if (c->log) c->log(c->env, fmi3Error, "logStatusError", buf);
#else
    if (c->cb && c->cb->logger) c->cb->logger(c->cb->componentEnvironment, c->name, fmi2Error, "logStatusError", "%s", buf);
#endif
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

/* The checks before the first step: the sample period. */
static int check_period(Ctl *c) {
    if (!(period(c) >= 0.0) || !isfinite(period(c))) {
        logf_(c, "the sample period must be finite and >= 0, got %g", period(c));
        c->phase = FAILED;
        return 0;
    }
    return 1;
}

static void start_values(Ctl *c) {
    for (int k = 1; k <= NVARS; k++) c->v[k] = START[k];
}

/* A value reference that the master may set now ('p' parameters before the first step, 'i'
 * inputs always), logged otherwise; `call` names the function. */
static int settable(Ctl *c, unsigned vr, double value, const char *call) {
    if (vr < 1 || vr > NVARS || CAUSALITY[vr] == 'o') {
        logf_(c, "%s: value reference %u is not settable", call, vr);
        return 0;
    }
    if (CAUSALITY[vr] == 'p' && c->phase == STEPPING) {
        logf_(c, "%s: parameter %u is fixed after initialization", call, vr);
        return 0;
    }
    if (!isfinite(value)) {
        logf_(c, "%s: value reference %u: %g is not finite", call, vr, value);
        return 0;
    }
    return 1;
}

#ifndef FMI3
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
    start_values(c);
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
    if (!check_period(c)) return fmi2Error;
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
    start_values(c);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component p, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Ctl *c = p;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < 1 || vr[i] > NVARS) {
            logf_(c, "fmi2GetReal: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
        value[i] = c->v[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component p, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Ctl *c = p;
    for (size_t i = 0; i < n; i++) {
        if (!settable(c, vr[i], value[i], "fmi2SetReal")) return fmi2Error;
        c->v[vr[i]] = value[i];
    }
    return fmi2OK;
}

#define NO_VARS(T, F, CONST)                                                                   \
    fmi2Status F(fmi2Component c, const fmi2ValueReference vr[], size_t n, CONST T value[]) { \
        (void)value;                                                                          \
        if (n == 0) return fmi2OK;                                                            \
        logf_((Ctl *)c, #F ": this model has no such variable (%u)", vr[0]);                 \
        return fmi2Error;                                                                     \
    }
NO_VARS(fmi2Integer, fmi2GetInteger, )
NO_VARS(fmi2Boolean, fmi2GetBoolean, )
NO_VARS(fmi2String, fmi2GetString, )
NO_VARS(fmi2Integer, fmi2SetInteger, const)
NO_VARS(fmi2Boolean, fmi2SetBoolean, const)
NO_VARS(fmi2String, fmi2SetString, const)

static fmi2Status unsupported(fmi2Component c, const char *what) {
    logf_((Ctl *)c, "%s is not supported", what);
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
        logf_(c, "fmi2DoStep is not allowed before initialization or after an error");
        return fmi2Error;
    }
    if (!(h > 0.0)) {
        logf_(c, "fmi2DoStep: the step size must be > 0, got %g", h);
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
#endif /* FMI 2.0 */

#ifdef FMI3
/* ---- FMI 3.0 common ------------------------------------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean logging, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed, const fmi3ValueReference required[],
                                         size_t nRequired, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    (void)resources; (void)visible; (void)logging; (void)earlyReturnAllowed; (void)required; (void)update;
    Ctl probe = {0};
    probe.log = log;
    probe.env = env;
    if (!token || strcmp(token, MODEL_GUID) != 0) {
        logf_(&probe, "fmi3InstantiateCoSimulation: instantiationToken %s is not %s", token ? token : "(null)",
              MODEL_GUID);
        return NULL;
    }
    if (eventModeUsed) {
        logf_(&probe, "fmi3InstantiateCoSimulation: this model has no event mode (hasEventMode is false)");
        return NULL;
    }
    if (nRequired != 0) {
        logf_(&probe, "fmi3InstantiateCoSimulation: this model has no intermediate update");
        return NULL;
    }
    Ctl *c = calloc(1, sizeof(Ctl));
    if (!c) return NULL;
    c->log = log;
    c->env = env;
    snprintf(c->name, sizeof c->name, "%s", name ? name : "controller");
    start_values(c);
    c->phase = INSTANTIATED;
    return c;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources,
                                          fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback log) {
    (void)name; (void)token; (void)resources; (void)visible; (void)logging;
    Ctl probe = {0};
    probe.log = log;
    probe.env = env;
    logf_(&probe, "fmi3InstantiateModelExchange: this model offers co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback clock, fmi3LockPreemptionCallback lock,
                                               fmi3UnlockPreemptionCallback unlock) {
    (void)name; (void)token; (void)resources; (void)visible; (void)logging; (void)clock; (void)lock;
    (void)unlock;
    Ctl probe = {0};
    probe.log = log;
    probe.env = env;
    logf_(&probe, "fmi3InstantiateScheduledExecution: this model offers co-simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance p, fmi3Boolean tolDefined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    Ctl *c = p;
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    if (c->phase != INSTANTIATED) {
        logf_(c, "fmi3EnterInitializationMode is allowed only after instantiation or reset");
        return fmi3Error;
    }
    c->phase = INIT_MODE;
    c->t_start = start;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance p) {
    Ctl *c = p;
    if (c->phase != INIT_MODE) {
        logf_(c, "fmi3ExitInitializationMode is allowed only in initialization mode");
        return fmi3Error;
    }
    if (!check_period(c)) return fmi3Error;
    c->v[0] = c->t_start; /* time */
    c->phase = STEPPING; /* step mode: no event mode */
    law(c, 0.0);         /* the initial output: the law at the start time */
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    ((Ctl *)c)->phase = TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance p) {
    Ctl *c = p;
    fmi3LogMessageCallback log = c->log;
    fmi3InstanceEnvironment env = c->env;
    char name[64];
    memcpy(name, c->name, sizeof name);
    memset(c, 0, sizeof *c);
    c->log = log;
    c->env = env;
    memcpy(c->name, name, sizeof name);
    start_values(c);
    c->phase = INSTANTIATED;
    return fmi3OK;
}

/* Every variable is a Float64 scalar: nValues equals nValueReferences. */
fmi3Status fmi3GetFloat64(fmi3Instance p, const fmi3ValueReference vr[], size_t n, fmi3Float64 value[],
                          size_t nValues) {
    Ctl *c = p;
    if (nValues != n) {
        logf_(c, "fmi3GetFloat64: %zu values for %zu scalar variables", nValues, n);
        return fmi3Error;
    }
    for (size_t i = 0; i < n; i++) { /* 0: the independent variable, time */
        if (vr[i] > NVARS) {
            logf_(c, "fmi3GetFloat64: unknown value reference %u", vr[i]);
            return fmi3Error;
        }
        value[i] = c->v[vr[i]];
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance p, const fmi3ValueReference vr[], size_t n, const fmi3Float64 value[],
                          size_t nValues) {
    Ctl *c = p;
    if (nValues != n) {
        logf_(c, "fmi3SetFloat64: %zu values for %zu scalar variables", nValues, n);
        return fmi3Error;
    }
    for (size_t i = 0; i < n; i++) {
        if (!settable(c, vr[i], value[i], "fmi3SetFloat64")) return fmi3Error;
        c->v[vr[i]] = value[i];
    }
    return fmi3OK;
}

/* The other types: this model has no such variable. */
#define NO_VARS3(T, F, CONST)                                                                       \
    fmi3Status F(fmi3Instance c, const fmi3ValueReference vr[], size_t n, CONST T value[], size_t m) { \
        (void)value; (void)m;                                                                      \
        if (n == 0) return fmi3OK;                                                                 \
        logf_((Ctl *)c, #F ": this model has no such variable (%u)", vr[0]);                      \
        return fmi3Error;                                                                          \
    }
NO_VARS3(fmi3Float32, fmi3GetFloat32, )
NO_VARS3(fmi3Int8, fmi3GetInt8, )
NO_VARS3(fmi3UInt8, fmi3GetUInt8, )
NO_VARS3(fmi3Int16, fmi3GetInt16, )
NO_VARS3(fmi3UInt16, fmi3GetUInt16, )
NO_VARS3(fmi3Int32, fmi3GetInt32, )
NO_VARS3(fmi3UInt32, fmi3GetUInt32, )
NO_VARS3(fmi3Int64, fmi3GetInt64, )
NO_VARS3(fmi3UInt64, fmi3GetUInt64, )
NO_VARS3(fmi3Boolean, fmi3GetBoolean, )
NO_VARS3(fmi3String, fmi3GetString, )
NO_VARS3(fmi3Float32, fmi3SetFloat32, const)
NO_VARS3(fmi3Int8, fmi3SetInt8, const)
NO_VARS3(fmi3UInt8, fmi3SetUInt8, const)
NO_VARS3(fmi3Int16, fmi3SetInt16, const)
NO_VARS3(fmi3UInt16, fmi3SetUInt16, const)
NO_VARS3(fmi3Int32, fmi3SetInt32, const)
NO_VARS3(fmi3UInt32, fmi3SetUInt32, const)
NO_VARS3(fmi3Int64, fmi3SetInt64, const)
NO_VARS3(fmi3UInt64, fmi3SetUInt64, const)
NO_VARS3(fmi3Boolean, fmi3SetBoolean, const)
NO_VARS3(fmi3String, fmi3SetString, const)

static fmi3Status unsupported3(fmi3Instance c, const char *what) {
    logf_((Ctl *)c, "%s is not supported", what);
    return fmi3Error;
}

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, size_t sizes[],
                         fmi3Binary values[], size_t m) {
    (void)vr; (void)n; (void)sizes; (void)values; (void)m;
    return unsupported3(c, "fmi3GetBinary");
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const size_t sizes[],
                         const fmi3Binary values[], size_t m) {
    (void)vr; (void)n; (void)sizes; (void)values; (void)m;
    return unsupported3(c, "fmi3SetBinary");
}
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Clock values[]) {
    (void)vr; (void)n; (void)values;
    return unsupported3(c, "fmi3GetClock");
}
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Clock values[]) {
    (void)vr; (void)n; (void)values;
    return unsupported3(c, "fmi3SetClock");
}
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr, size_t *n) {
    (void)vr; (void)n;
    return unsupported3(c, "fmi3GetNumberOfVariableDependencies");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent, size_t a[],
                                       fmi3ValueReference b[], size_t d[], fmi3DependencyKind k[], size_t n) {
    (void)dependent; (void)a; (void)b; (void)d; (void)k; (void)n;
    return unsupported3(c, "fmi3GetVariableDependencies");
}
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) { (void)s; return unsupported3(c, "fmi3GetFMUState"); }
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) { (void)s; return unsupported3(c, "fmi3SetFMUState"); }
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { (void)s; return unsupported3(c, "fmi3FreeFMUState"); }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) {
    (void)s; (void)n;
    return unsupported3(c, "fmi3SerializedFMUStateSize");
}
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    (void)s; (void)b; (void)n;
    return unsupported3(c, "fmi3SerializeFMUState");
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    (void)b; (void)n; (void)s;
    return unsupported3(c, "fmi3DeserializeFMUState");
}
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[],
                                        size_t ns, fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return unsupported3(c, "fmi3GetDirectionalDerivative");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                    const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns,
                                    fmi3Float64 sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return unsupported3(c, "fmi3GetAdjointDerivative");
}
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return unsupported3(c, "fmi3EnterConfigurationMode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return unsupported3(c, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 iv[],
                                  fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)iv; (void)q;
    return unsupported3(c, "fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 cnt[],
                                   fmi3UInt64 res[], fmi3IntervalQualifier q[]) {
    (void)vr; (void)n; (void)cnt; (void)res; (void)q;
    return unsupported3(c, "fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[]) {
    (void)vr; (void)n; (void)s;
    return unsupported3(c, "fmi3GetShiftDecimal");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 cnt[],
                                fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res;
    return unsupported3(c, "fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 iv[]) {
    (void)vr; (void)n; (void)iv;
    return unsupported3(c, "fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                   const fmi3UInt64 cnt[], const fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res;
    return unsupported3(c, "fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[]) {
    (void)vr; (void)n; (void)s;
    return unsupported3(c, "fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 cnt[],
                                const fmi3UInt64 res[]) {
    (void)vr; (void)n; (void)cnt; (void)res;
    return unsupported3(c, "fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return unsupported3(c, "fmi3EvaluateDiscreteStates"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *d, fmi3Boolean *e,
                                    fmi3Boolean *f, fmi3Float64 *g) {
    (void)a; (void)b; (void)d; (void)e; (void)f; (void)g;
    return unsupported3(c, "fmi3UpdateDiscreteStates (this model has no event mode)");
}
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return unsupported3(c, "fmi3EnterEventMode (this model has no event mode)"); }

/* ---- FMI 3.0 model exchange: not offered (the XML declares co-simulation only). -------- */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return unsupported3(c, "fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean n, fmi3Boolean *e, fmi3Boolean *t) {
    (void)n; (void)e; (void)t;
    return unsupported3(c, "fmi3CompletedIntegratorStep");
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { (void)t; return unsupported3(c, "fmi3SetTime"); }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    (void)x; (void)n;
    return unsupported3(c, "fmi3SetContinuousStates");
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 d[], size_t n) {
    (void)d; (void)n;
    return unsupported3(c, "fmi3GetContinuousStateDerivatives");
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 e[], size_t n) {
    (void)e; (void)n;
    return unsupported3(c, "fmi3GetEventIndicators");
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    (void)x; (void)n;
    return unsupported3(c, "fmi3GetContinuousStates");
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    (void)x; (void)n;
    return unsupported3(c, "fmi3GetNominalsOfContinuousStates");
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    (void)n;
    return unsupported3(c, "fmi3GetNumberOfEventIndicators");
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    (void)n;
    return unsupported3(c, "fmi3GetNumberOfContinuousStates");
}

/* ---- FMI 3.0 co-simulation ------------------------------------------------------------ */

fmi3Status fmi3EnterStepMode(fmi3Instance c) { return unsupported3(c, "fmi3EnterStepMode (this model has no event mode)"); }
fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 o[],
                                    fmi3Float64 v[], size_t m) {
    (void)vr; (void)n; (void)o; (void)v; (void)m;
    return unsupported3(c, "fmi3GetOutputDerivatives");
}

fmi3Status fmi3DoStep(fmi3Instance p, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Ctl *c = p;
    (void)noSetPrior;
    if (c->phase != STEPPING) {
        logf_(c, "fmi3DoStep is allowed only in step mode (after initialization, before an error)");
        return fmi3Error;
    }
    if (!(h > 0.0)) {
        logf_(c, "fmi3DoStep: the step size must be > 0, got %g", h);
        return fmi3Error;
    }
    law(c, t);
    c->v[0] = t + h; /* time */
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = t + h;
    return fmi3OK;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clock, fmi3Float64 t) {
    (void)clock; (void)t;
    return unsupported3(c, "fmi3ActivateModelPartition");
}
#endif /* FMI 3.0 */
