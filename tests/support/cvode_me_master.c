/* An FMI 2.0 model-exchange importer in C that drives SUNDIALS' CVODE itself, the way a
 * simulation tool's ME importer does (BDF, Newton with CVODE's dense difference-quotient
 * Jacobian, rootfinding on the FMU's event indicators, CVodeReInit after every event, the
 * stop time at every time event). Built by the tests against fmpy's FMI headers and Debian's
 * libsundials (6.4):
 *   gcc -std=c11 -O2 -I FMPY/c-code -I SUNDIALS/include tests/support/cvode_me_master.c \
 *       SUNDIALS/lib/libsundials_cvode.a -ldl -lm -o cvode_me_master
 *   cvode_me_master LIBRARY GUID RESOURCES-URI NX NZ T_END RTOL OUTPUT-DT VR,VR… [VR=VALUE …]
 * prints one record a line on stdout:
 *   row T V…            the Real variables VR,VR… at every output time (%.17g)
 *   event T KIND        a state or time event handled at T (KIND: state | time | step)
 *   cvode LEVEL MESSAGE every message of CVODE's error handler (LEVEL: warning | error)
 *   log STATUS CATEGORY MESSAGE   every message of the FMU's logger
 *   done T STEPS        the end time reached and CVODE's number of steps
 * It exits 1 when a call fails or CVODE returns an error, 2 on bad arguments. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#define MAX_N 64

typedef struct {
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2SetRealTYPE *SetReal;
    fmi2GetRealTYPE *GetReal;
    fmi2SetTimeTYPE *SetTime;
    fmi2SetContinuousStatesTYPE *SetContinuousStates;
    fmi2GetContinuousStatesTYPE *GetContinuousStates;
    fmi2GetDerivativesTYPE *GetDerivatives;
    fmi2GetEventIndicatorsTYPE *GetEventIndicators;
    fmi2EnterEventModeTYPE *EnterEventMode;
    fmi2NewDiscreteStatesTYPE *NewDiscreteStates;
    fmi2EnterContinuousTimeModeTYPE *EnterContinuousTimeMode;
    fmi2CompletedIntegratorStepTYPE *CompletedIntegratorStep;
} Api;

typedef struct {
    Api *api;
    fmi2Component c;
    size_t nx, nz;
    int failed;
} Model;

static int cvode_errors;

static void fmu_logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                       fmi2String category, fmi2String message, ...) {
    (void)env;
    (void)instance;
    va_list ap;
    va_start(ap, message);
    printf("log %d %s ", (int)status, category);
    vprintf(message, ap);
    printf("\n");
    va_end(ap);
}

static void cvode_handler(int code, const char *module, const char *function, char *msg, void *data) {
    (void)data;
    int warning = code == CV_WARNING;
    if (!warning) cvode_errors++;
    printf("cvode %s %s %s: %s\n", warning ? "warning" : "error", module, function, msg);
}

static void *need(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing %s\n", name);
        exit(2);
    }
    return p;
}

#define OK(call)                                                                      \
    do {                                                                              \
        fmi2Status s_ = (call);                                                       \
        if (s_ > fmi2Warning) {                                                       \
            fprintf(stderr, "%s failed (%d)\n", #call, (int)s_);                      \
            exit(1);                                                                  \
        }                                                                             \
    } while (0)

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
    Model *m = user;
    if (m->api->SetTime(m->c, t) > fmi2Warning) return -1;
    if (m->api->SetContinuousStates(m->c, N_VGetArrayPointer(y), m->nx) > fmi2Warning) return -1;
    if (m->api->GetDerivatives(m->c, N_VGetArrayPointer(ydot), m->nx) > fmi2Warning) return -1;
    return 0;
}

static int roots(sunrealtype t, N_Vector y, sunrealtype *g, void *user) {
    Model *m = user;
    if (m->api->SetTime(m->c, t) > fmi2Warning) return -1;
    if (m->api->SetContinuousStates(m->c, N_VGetArrayPointer(y), m->nx) > fmi2Warning) return -1;
    if (m->api->GetEventIndicators(m->c, g, m->nz) > fmi2Warning) return -1;
    return 0;
}

/* The event iteration; returns whether the states changed and sets the next time event. */
static int event_iteration(Model *m, int *time_event_defined, double *next_time) {
    fmi2EventInfo info;
    int changed = 0;
    memset(&info, 0, sizeof info);
    info.newDiscreteStatesNeeded = fmi2True;
    while (info.newDiscreteStatesNeeded) {
        OK(m->api->NewDiscreteStates(m->c, &info));
        if (info.terminateSimulation) {
            fprintf(stderr, "the FMU asked to terminate\n");
            exit(1);
        }
        changed |= info.valuesOfContinuousStatesChanged;
    }
    *time_event_defined = info.nextEventTimeDefined;
    *next_time = info.nextEventTime;
    return changed;
}

int main(int argc, char **argv) {
    if (argc < 10) {
        fprintf(stderr, "usage: %s LIBRARY GUID RESOURCES-URI NX NZ T_END RTOL OUTPUT-DT VR,VR... [VR=VALUE...]\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s\n", dlerror());
        return 2;
    }
    Api api = {
        need(lib, "fmi2Instantiate"), need(lib, "fmi2FreeInstance"), need(lib, "fmi2SetupExperiment"),
        need(lib, "fmi2EnterInitializationMode"), need(lib, "fmi2ExitInitializationMode"),
        need(lib, "fmi2Terminate"), need(lib, "fmi2SetReal"), need(lib, "fmi2GetReal"),
        need(lib, "fmi2SetTime"), need(lib, "fmi2SetContinuousStates"),
        need(lib, "fmi2GetContinuousStates"), need(lib, "fmi2GetDerivatives"),
        need(lib, "fmi2GetEventIndicators"), need(lib, "fmi2EnterEventMode"),
        need(lib, "fmi2NewDiscreteStates"), need(lib, "fmi2EnterContinuousTimeMode"),
        need(lib, "fmi2CompletedIntegratorStep"),
    };
    size_t nx = strtoul(argv[4], NULL, 10), nz = strtoul(argv[5], NULL, 10);
    double t_end = atof(argv[6]), rtol = atof(argv[7]), dt_out = atof(argv[8]);
    if (nx == 0 || nx > MAX_N || nz > MAX_N) return 2;
    fmi2ValueReference out[MAX_N];
    size_t n_out = 0;
    for (char *tok = strtok(argv[9], ","); tok && n_out < MAX_N; tok = strtok(NULL, ","))
        out[n_out++] = (fmi2ValueReference)strtoul(tok, NULL, 10);

    fmi2CallbackFunctions cb = {fmu_logger, calloc, free, NULL, NULL};
    Model m = {&api, NULL, nx, nz, 0};
    m.c = api.Instantiate("cvode", fmi2ModelExchange, argv[2], argv[3], &cb, fmi2False, fmi2True);
    if (!m.c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        return 1;
    }
    OK(api.SetupExperiment(m.c, fmi2False, 0.0, 0.0, fmi2True, t_end));
    for (int i = 10; i < argc; i++) {
        char *eq = strchr(argv[i], '=');
        if (!eq) return 2;
        fmi2ValueReference vr = (fmi2ValueReference)strtoul(argv[i], NULL, 10);
        fmi2Real v = atof(eq + 1);
        OK(api.SetReal(m.c, &vr, 1, &v));
    }
    OK(api.EnterInitializationMode(m.c));
    OK(api.ExitInitializationMode(m.c));
    int time_event = 0;
    double next_time = 0.0;
    event_iteration(&m, &time_event, &next_time);
    OK(api.EnterContinuousTimeMode(m.c));

    SUNContext ctx;
    if (SUNContext_Create(NULL, &ctx)) return 1;
    N_Vector y = N_VNew_Serial((sunindextype)m.nx, ctx);
    OK(api.GetContinuousStates(m.c, N_VGetArrayPointer(y), m.nx));
    void *cv = CVodeCreate(CV_BDF, ctx);
    CVodeSetErrHandlerFn(cv, cvode_handler, NULL);
    double t = 0.0;
    if (CVodeInit(cv, rhs, t, y) || CVodeSetUserData(cv, &m) || CVodeSStolerances(cv, rtol, rtol) ||
        CVodeRootInit(cv, (int)m.nz, roots) || CVodeSetMaxNumSteps(cv, 1000000))
        return 1;
    SUNMatrix A = SUNDenseMatrix((sunindextype)m.nx, (sunindextype)m.nx, ctx);
    SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
    if (CVodeSetLinearSolver(cv, LS, A)) return 1;

    double values[MAX_N];
    long k = 0;
    double t_out = 0.0;
    int rootsfound[MAX_N];
    for (;;) {
        /* Output at the output grid (exactly k * dt_out). */
        if (t >= t_out - 1e-12 * (1.0 > t ? 1.0 : t)) {
            OK(api.SetTime(m.c, t));
            OK(api.SetContinuousStates(m.c, N_VGetArrayPointer(y), m.nx));
            OK(api.GetReal(m.c, out, n_out, values));
            printf("row %.17g", t);
            for (size_t i = 0; i < n_out; i++) printf(" %.17g", values[i]);
            printf("\n");
            k++;
            t_out = k * dt_out;
        }
        if (t >= t_end - 1e-12 * t_end) break;
        double t_next = t_out < t_end ? t_out : t_end;
        if (time_event && next_time < t_next) t_next = next_time;
        CVodeSetStopTime(cv, t_next);
        int flag = CVode(cv, t_next, y, &t, CV_NORMAL);
        if (flag < 0) {
            printf("done %.17g -1\n", t);
            return 1;
        }
        OK(api.SetTime(m.c, t));
        OK(api.SetContinuousStates(m.c, N_VGetArrayPointer(y), m.nx));
        fmi2Boolean enter = fmi2False, terminate = fmi2False;
        OK(api.CompletedIntegratorStep(m.c, fmi2True, &enter, &terminate));
        int state_event = flag == CV_ROOT_RETURN;
        int at_time_event = time_event && t >= next_time - 1e-12 * (1.0 > t ? 1.0 : t);
        if (state_event || at_time_event || enter) {
            if (state_event) CVodeGetRootInfo(cv, rootsfound);
            printf("event %.17g %s\n", t, state_event ? "state" : at_time_event ? "time" : "step");
            OK(api.EnterEventMode(m.c));
            event_iteration(&m, &time_event, &next_time);
            OK(api.EnterContinuousTimeMode(m.c));
            OK(api.GetContinuousStates(m.c, N_VGetArrayPointer(y), m.nx));
            if (CVodeReInit(cv, t, y)) return 1;
        }
    }
    long steps = 0;
    CVodeGetNumSteps(cv, &steps);
    printf("done %.17g %ld\n", t, steps);
    OK(api.Terminate(m.c));
    api.FreeInstance(m.c);
    CVodeFree(&cv);
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(y);
    SUNContext_Free(&ctx);
    return cvode_errors ? 1 : 0;
}
