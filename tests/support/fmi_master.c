/* A small FMI 2.0 and FMI 3.0 co-simulation master in C, one source for both platforms:
 *   gcc -std=c11 -O2 tests/support/fmi_master.c -ldl -o fmi_master                  (linux64)
 *   x86_64-w64-mingw32-gcc -std=c11 -O2 tests/support/fmi_master.c -o fmi_master.exe (win64, run under wine)
 *   fmi_master SCRIPT
 *
 * It knows no FMU: the script (written by tests/support/fmi_master.py from each modelDescription.xml)
 * names the shared libraries, GUIDs and value references. It makes the calls fmpy makes
 * (fmi2Instantiate with calloc/free and a logger, fmi2SetupExperiment, fmi2Enter/
 * ExitInitializationMode, fmi2Set/Get…, fmi2DoStep, fmi2Terminate, fmi2FreeInstance) and the
 * FMU-state calls, and prints what happens on stdout, one record a line:
 *   status CALL NAME CODE           the fmi2Status of every call (instantiate: 0, or 3 on NULL)
 *   log INSTANCE STATUS CATEGORY MESSAGE    every message of the FMUs' logger callback
 *   get NAME V…  /  row T V…        values read (%.17g: every double exactly)
 *   info NAME VERSION TYPES         fmi2GetVersion and fmi2GetTypesPlatform at load
 *
 * Script lines (tokens separated by blanks; '#' starts a comment; paths are the rest of a line):
 *   instantiate NAME GUID LOGGING RESOURCES-URI LIBRARY-PATH
 *                                                  load the library, fmi2Instantiate (CS)
 *   setup NAME START STOP                          fmi2SetupExperiment (stop time defined)
 *   enter NAME | exit NAME | terminate NAME | reset NAME | free NAME
 *   debug NAME ON [CATEGORY…]                      fmi2SetDebugLogging
 *   setr|seti|setb NAME VR VALUE [VR VALUE…]       fmi2SetReal / Integer / Boolean
 *   getr|geti|getb NAME VR…                        fmi2GetReal / Integer / Boolean
 *   step NAME T H                                  fmi2DoStep(T, H, noSetFMUStatePriorToCurrentPoint)
 *   connect FROM TO VR,VR… VR,VR…                  a Real connection: outputs of FROM to inputs of TO
 *   transfer [I…]                                  connections I (0-based; all by default) once
 *   record NAME VR,VR…                             Real columns of the rows `run` prints
 *   clear                                          forget the connections and the columns
 *   run K0 N H NAME…                               for k = K0…K0+N: t = k·H; transfer; print the
 *                                                  row; stop at k = K0+N; fmi2DoStep(t, H) on each
 *                                                  NAME in order (the schedule of the fmpy master)
 *   getstate NAME SLOT | setstate NAME SLOT | freestate NAME SLOT
 *   serialize NAME SLOT BUFFER                     size and bytes of state SLOT into buffer BUFFER
 *   deserialize NAME BUFFER SLOT                   a state of NAME from buffer BUFFER into SLOT
 * FMI 3.0 instances (the same commands where they apply; setup only records the start and stop
 * time that enter passes to fmi3EnterInitializationMode; values are lists: an array variable
 * holds several):
 *   instantiate3 NAME TOKEN LOGGING EVENTMODE EARLYRETURN RESOURCES LIBRARY-PATH
 *                                                  fmi3InstantiateCoSimulation (RESOURCES "-": NULL)
 *   set3 f64|i32|i64|bool NAME VR V…               one variable's values
 *   get3 f64|i32|i64|bool NAME N VR…               N values of the variables VR…
 *   connect3 FROM TO N VR,VR… VR,VR…               a Float64 connection of N values
 *   record3 NAME N VR,VR…                          N Float64 columns
 *   eventmode NAME | update NAME | stepmode NAME   fmi3EnterEventMode, fmi3UpdateDiscreteStates
 *                                                  until no update is needed, fmi3EnterStepMode
 * fmi3DoStep prints `dostep NAME EVENT EARLY LAST`; in `run` an FMU whose step asked for event
 * handling runs its event iteration (eventmode, update, stepmode) just before its outputs are
 * next read (its inputs are set by then), and at the latest after the transfer.
 *
 * The master goes on after a failed call (the script's reader judges the statuses); it exits 2
 * on a bad script or a library that does not load. */
#define _POSIX_C_SOURCE 200809L
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf/strtod on win64 (exact %.17g, "nan", "inf") */
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE Lib;
static Lib lib_open(const char *path) { return LoadLibraryA(path); }
static void *lib_sym(Lib lib, const char *name) {
    FARPROC f = GetProcAddress(lib, name);
    void *p;
    memcpy(&p, &f, sizeof p);
    return p;
}
static const char *lib_error(void) {
    static char buf[64];
    snprintf(buf, sizeof buf, "LoadLibrary error %lu", (unsigned long)GetLastError());
    return buf;
}
#else
#include <dlfcn.h>
typedef void *Lib;
static Lib lib_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(Lib lib, const char *name) { return dlsym(lib, name); }
static const char *lib_error(void) { return dlerror(); }
#endif

typedef void *Component;
typedef unsigned int Vr;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, int);
    void *env;
} Callbacks;

typedef struct {
    const char *(*GetVersion)(void);
    const char *(*GetTypesPlatform)(void);
    Component (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
    void (*FreeInstance)(Component);
    int (*SetDebugLogging)(Component, int, size_t, const char *const *);
    int (*SetupExperiment)(Component, int, double, double, int, double);
    int (*EnterInitializationMode)(Component);
    int (*ExitInitializationMode)(Component);
    int (*Terminate)(Component);
    int (*Reset)(Component);
    int (*GetReal)(Component, const Vr *, size_t, double *);
    int (*GetInteger)(Component, const Vr *, size_t, int *);
    int (*GetBoolean)(Component, const Vr *, size_t, int *);
    int (*SetReal)(Component, const Vr *, size_t, const double *);
    int (*SetInteger)(Component, const Vr *, size_t, const int *);
    int (*SetBoolean)(Component, const Vr *, size_t, const int *);
    int (*DoStep)(Component, double, double, int);
    int (*GetFMUstate)(Component, void **);
    int (*SetFMUstate)(Component, void *);
    int (*FreeFMUstate)(Component, void **);
    int (*SerializedFMUstateSize)(Component, void *, size_t *);
    int (*SerializeFMUstate)(Component, void *, char *, size_t);
    int (*DeSerializeFMUstate)(Component, const char *, size_t, void **);
} Api;

/* FMI 3.0: fmi3Boolean is a one-byte C bool, lengths are size_t, values are counted apart
 * from value references. */
typedef void (*LogMessage)(void *, int, const char *, const char *);
typedef struct {
    const char *(*GetVersion)(void);
    Component (*InstantiateCoSimulation)(const char *, const char *, const char *, bool, bool, bool, bool,
                                         const Vr *, size_t, void *, LogMessage, void *);
    void (*FreeInstance)(Component);
    int (*SetDebugLogging)(Component, bool, size_t, const char *const *);
    int (*EnterInitializationMode)(Component, bool, double, double, bool, double);
    int (*ExitInitializationMode)(Component);
    int (*EnterEventMode)(Component);
    int (*EnterStepMode)(Component);
    int (*UpdateDiscreteStates)(Component, bool *, bool *, bool *, bool *, bool *, double *);
    int (*Terminate)(Component);
    int (*Reset)(Component);
    int (*GetFloat64)(Component, const Vr *, size_t, double *, size_t);
    int (*SetFloat64)(Component, const Vr *, size_t, const double *, size_t);
    int (*GetInt32)(Component, const Vr *, size_t, int32_t *, size_t);
    int (*SetInt32)(Component, const Vr *, size_t, const int32_t *, size_t);
    int (*GetInt64)(Component, const Vr *, size_t, int64_t *, size_t);
    int (*SetInt64)(Component, const Vr *, size_t, const int64_t *, size_t);
    int (*GetBoolean)(Component, const Vr *, size_t, bool *, size_t);
    int (*SetBoolean)(Component, const Vr *, size_t, const bool *, size_t);
    int (*DoStep)(Component, double, double, bool, bool *, bool *, bool *, double *);
    int (*GetFMUState)(Component, void **);
    int (*SetFMUState)(Component, void *);
    int (*FreeFMUState)(Component, void **);
    int (*SerializedFMUStateSize)(Component, void *, size_t *);
    int (*SerializeFMUState)(Component, void *, unsigned char *, size_t);
    int (*DeserializeFMUState)(Component, const unsigned char *, size_t, void **);
} Api3;

#define MAX_FMUS 8
#define MAX_VRS 256
#define MAX_SLOTS 8
#define MAX_CONNECTIONS 8
#define MAX_COLUMNS 16

typedef struct {
    char name[64];
    bool v3; /* an FMI 3.0 instance */
    Api api;
    Api3 api3;
    Component c;
    void *states[MAX_SLOTS];
    double start, stop; /* FMI 3.0: the experiment for fmi3EnterInitializationMode */
    bool pending;       /* FMI 3.0: the last step asked for event handling */
} Fmu;

typedef struct {
    int from, to;
    size_t n, nout, nin; /* values; value references out and in (FMI 2.0: all n) */
    Vr out[MAX_VRS], in[MAX_VRS];
} Connection;

typedef struct {
    int fmu;
    size_t n, nvr; /* values; value references */
    Vr vr[MAX_VRS];
} Columns;

static Fmu fmus[MAX_FMUS];
static int n_fmus;
static Connection connections[MAX_CONNECTIONS];
static int n_connections;
static Columns columns[MAX_COLUMNS];
static int n_columns;
static char *buffers[MAX_SLOTS];
static size_t buffer_sizes[MAX_SLOTS];
static int line_no;

static void die(const char *what, const char *detail) {
    fprintf(stderr, "fmi_master: line %d: %s%s%s\n", line_no, what, detail ? ": " : "", detail ? detail : "");
    exit(2);
}

static void logger(void *env, const char *instance, int status, const char *category, const char *format, ...) {
    (void)env;
    char msg[4096];
    va_list args;
    va_start(args, format);
    vsnprintf(msg, sizeof msg, format, args);
    va_end(args);
    for (char *p = msg; *p; p++)
        if (*p == '\n' || *p == '\r') *p = ' ';
    printf("log %s %d %s %s\n", instance ? instance : "(null)", status, category ? category : "(null)", msg);
}

static const Callbacks callbacks = {logger, calloc, free, NULL, NULL};

static void *symbol(Lib lib, const char *name) {
    void *p = lib_sym(lib, name);
    if (!p) die("the library does not export", name);
    return p;
}

#define LOAD(field) memcpy(&api->field, &(void *){symbol(lib, "fmi2" #field)}, sizeof api->field)

static void load_api(Api *api, const char *path) {
    Lib lib = lib_open(path);
    if (!lib) die(lib_error(), path);
    LOAD(GetVersion);
    LOAD(GetTypesPlatform);
    LOAD(Instantiate);
    LOAD(FreeInstance);
    LOAD(SetDebugLogging);
    LOAD(SetupExperiment);
    LOAD(EnterInitializationMode);
    LOAD(ExitInitializationMode);
    LOAD(Terminate);
    LOAD(Reset);
    LOAD(GetReal);
    LOAD(GetInteger);
    LOAD(GetBoolean);
    LOAD(SetReal);
    LOAD(SetInteger);
    LOAD(SetBoolean);
    LOAD(DoStep);
    LOAD(GetFMUstate);
    LOAD(SetFMUstate);
    LOAD(FreeFMUstate);
    LOAD(SerializedFMUstateSize);
    LOAD(SerializeFMUstate);
    LOAD(DeSerializeFMUstate);
}

#define LOAD3(field) memcpy(&api->field, &(void *){symbol(lib, "fmi3" #field)}, sizeof api->field)

static void load_api3(Api3 *api, const char *path) {
    Lib lib = lib_open(path);
    if (!lib) die(lib_error(), path);
    LOAD3(GetVersion);
    LOAD3(InstantiateCoSimulation);
    LOAD3(FreeInstance);
    LOAD3(SetDebugLogging);
    LOAD3(EnterInitializationMode);
    LOAD3(ExitInitializationMode);
    LOAD3(EnterEventMode);
    LOAD3(EnterStepMode);
    LOAD3(UpdateDiscreteStates);
    LOAD3(Terminate);
    LOAD3(Reset);
    LOAD3(GetFloat64);
    LOAD3(SetFloat64);
    LOAD3(GetInt32);
    LOAD3(SetInt32);
    LOAD3(GetInt64);
    LOAD3(SetInt64);
    LOAD3(GetBoolean);
    LOAD3(SetBoolean);
    LOAD3(DoStep);
    LOAD3(GetFMUState);
    LOAD3(SetFMUState);
    LOAD3(FreeFMUState);
    LOAD3(SerializedFMUStateSize);
    LOAD3(SerializeFMUState);
    LOAD3(DeserializeFMUState);
}

/* The FMI 3.0 logger: the instance environment is the Fmu, which names the instance. */
static void logger3(void *env, int status, const char *category, const char *message) {
    const Fmu *f = env;
    char msg[4096];
    snprintf(msg, sizeof msg, "%s", message ? message : "(null)");
    for (char *p = msg; *p; p++)
        if (*p == '\n' || *p == '\r') *p = ' ';
    printf("log %s %d %s %s\n", f ? f->name : "(null)", status, category ? category : "(null)", msg);
}

/* --- the script's tokens ------------------------------------------------------------------ */
static char *rest; /* the unread part of the current line */

static char *next_token(void) {
    while (*rest == ' ' || *rest == '\t') rest++;
    if (!*rest) return NULL;
    char *t = rest;
    while (*rest && *rest != ' ' && *rest != '\t') rest++;
    if (*rest) *rest++ = '\0';
    return t;
}

static char *token(const char *what) {
    char *t = next_token();
    if (!t) die("missing", what);
    return t;
}

static char *rest_of_line(const char *what) {
    while (*rest == ' ' || *rest == '\t') rest++;
    if (!*rest) die("missing", what);
    return rest;
}

static double number(const char *what) {
    char *t = token(what), *end;
    double v = strtod(t, &end);
    if (*end) die("not a number", t);
    return v;
}

static long integer(const char *what) {
    char *t = token(what), *end;
    long v = strtol(t, &end, 10);
    if (*end) die("not an integer", t);
    return v;
}

static int slot(void) {
    long s = integer("slot");
    if (s < 0 || s >= MAX_SLOTS) die("slot out of range", NULL);
    return (int)s;
}

static int find(const char *name) {
    for (int i = 0; i < n_fmus; i++)
        if (strcmp(fmus[i].name, name) == 0) return i;
    die("no FMU named", name);
    return -1;
}

static Fmu *fmu(void) { return &fmus[find(token("FMU name"))]; }

static size_t vr_list(Vr *out, const char *what) {
    char *t = token(what), *end;
    size_t n = 0;
    for (;;) {
        if (n == MAX_VRS) die("too many value references", NULL);
        out[n++] = (Vr)strtoul(t, &end, 10);
        if (end == t) die("not a value reference list", what);
        if (*end == '\0') return n;
        if (*end != ',') die("not a value reference list", what);
        t = end + 1;
    }
}

static void status(const char *call, const Fmu *f, int s) { printf("status %s %s %d\n", call, f->name, s); }

/* --- the co-simulation ---------------------------------------------------------------------- */
static int event_iteration(Fmu *f);

static int transfer_one(int i) {
    const Connection *k = &connections[i];
    Fmu *from = &fmus[k->from], *to = &fmus[k->to];
    double v[MAX_VRS];
    if (from->v3) {
        if (from->pending && event_iteration(from) != 0) return 3;
        int s = from->api3.GetFloat64(from->c, k->out, k->nout, v, k->n);
        if (s != 0) { status("fmi3GetFloat64", from, s); return s; }
    } else {
        int s = from->api.GetReal(from->c, k->out, k->n, v);
        if (s != 0) { status("fmi2GetReal", from, s); return s; }
    }
    int s = to->v3 ? to->api3.SetFloat64(to->c, k->in, k->nin, v, k->n) : to->api.SetReal(to->c, k->in, k->n, v);
    if (s != 0) { status(to->v3 ? "fmi3SetFloat64" : "fmi2SetReal", to, s); return s; }
    return 0;
}

static int transfer(void) {
    for (int i = 0; i < n_connections; i++) {
        int s = transfer_one(i);
        if (s != 0) return s;
    }
    for (int i = 0; i < n_fmus; i++) /* events of FMUs no connection reads */
        if (fmus[i].v3 && fmus[i].pending && event_iteration(&fmus[i]) != 0) return 3;
    return 0;
}

static int print_row(double t) {
    printf("row %.17g", t);
    for (int i = 0; i < n_columns; i++) {
        const Columns *col = &columns[i];
        Fmu *f = &fmus[col->fmu];
        double v[MAX_VRS];
        int s = f->v3 ? f->api3.GetFloat64(f->c, col->vr, col->nvr, v, col->n) : f->api.GetReal(f->c, col->vr, col->n, v);
        if (s != 0) { printf("\n"); status(f->v3 ? "fmi3GetFloat64" : "fmi2GetReal", f, s); return s; }
        for (size_t j = 0; j < col->n; j++) printf(" %.17g", v[j]);
    }
    printf("\n");
    return 0;
}

/* FMI 3.0 event mode: fmi3EnterEventMode (unless in event mode already), fmi3UpdateDiscreteStates
 * until no further update is needed, fmi3EnterStepMode. */
static int event_iteration(Fmu *f) {
    int s = f->pending ? f->api3.EnterEventMode(f->c) : 0;
    if (s != 0) { status("fmi3EnterEventMode", f, s); return s; }
    bool again = true, terminate, nominals, values, defined;
    double next = 0.0;
    for (int k = 0; again && k < 100; k++) {
        s = f->api3.UpdateDiscreteStates(f->c, &again, &terminate, &nominals, &values, &defined, &next);
        if (s != 0) { status("fmi3UpdateDiscreteStates", f, s); return s; }
    }
    s = f->api3.EnterStepMode(f->c);
    if (s != 0) { status("fmi3EnterStepMode", f, s); return s; }
    f->pending = false;
    return 0;
}

static void run(void) {
    long k0 = integer("K0");
    long n = integer("N");
    double h = number("H");
    int order[MAX_FMUS], m = 0;
    for (char *t; (t = next_token());) {
        if (m == MAX_FMUS) die("too many FMUs", NULL);
        order[m++] = find(t);
    }
    for (long k = k0; k <= k0 + n; k++) {
        double t = (double)k * h;
        if (transfer() != 0 || print_row(t) != 0) return;
        if (k == k0 + n) break;
        for (int i = 0; i < m; i++) {
            Fmu *f = &fmus[order[i]];
            if (f->v3) {
                bool event = false, terminate = false, early = false;
                double last = 0.0;
                int s = f->api3.DoStep(f->c, t, h, true, &event, &terminate, &early, &last);
                if (s != 0) { status("fmi3DoStep", f, s); return; }
                if (early) { printf("dostep %s %d %d %.17g\n", f->name, event, early, last); return; }
                f->pending = event;
            } else {
                int s = f->api.DoStep(f->c, t, h, 1);
                if (s != 0) { status("fmi2DoStep", f, s); return; }
            }
        }
    }
    printf("run done\n");
}

/* --- one script line ------------------------------------------------------------------------- */
static void fmi3_command(const char *cmd);

static void command(const char *cmd) {
    if (strcmp(cmd, "instantiate3") == 0 || strcmp(cmd, "set3") == 0 || strcmp(cmd, "get3") == 0 ||
        strcmp(cmd, "connect3") == 0 || strcmp(cmd, "record3") == 0 || strcmp(cmd, "eventmode") == 0 ||
        strcmp(cmd, "update") == 0 || strcmp(cmd, "stepmode") == 0) {
        fmi3_command(cmd);
        return;
    }
    {
        /* The commands of both standards on an FMI 3.0 instance. */
        static const char *both[] = {"setup", "enter", "exit", "terminate", "reset", "free", "debug", "step",
                                     "getstate", "setstate", "freestate", "serialize", "deserialize"};
        const char *name = rest + strspn(rest, " \t"); /* the FMU name, not consumed */
        size_t len = strcspn(name, " \t");
        for (size_t i = 0; i < sizeof both / sizeof *both; i++) {
            if (strcmp(cmd, both[i]) != 0) continue;
            for (int j = 0; j < n_fmus; j++) {
                if (fmus[j].v3 && strlen(fmus[j].name) == len && strncmp(fmus[j].name, name, len) == 0) {
                    fmi3_command(cmd);
                    return;
                }
            }
        }
    }
    if (strcmp(cmd, "instantiate") == 0) {
        if (n_fmus == MAX_FMUS) die("too many FMUs", NULL);
        Fmu *f = &fmus[n_fmus];
        snprintf(f->name, sizeof f->name, "%s", token("name"));
        const char *guid = token("GUID");
        int logging = (int)integer("logging");
        const char *resources = token("resources URI");
        load_api(&f->api, rest_of_line("library path"));
        printf("info %s %s %s\n", f->name, f->api.GetVersion(), f->api.GetTypesPlatform());
        f->c = f->api.Instantiate(f->name, 1 /* fmi2CoSimulation */, guid, resources, &callbacks, 0, logging);
        status("fmi2Instantiate", f, f->c ? 0 : 3);
        if (f->c) n_fmus++;
    } else if (strcmp(cmd, "setup") == 0) {
        Fmu *f = fmu();
        double start = number("START"), stop = number("STOP");
        status("fmi2SetupExperiment", f, f->api.SetupExperiment(f->c, 0, 0.0, start, 1, stop));
    } else if (strcmp(cmd, "enter") == 0) {
        Fmu *f = fmu();
        status("fmi2EnterInitializationMode", f, f->api.EnterInitializationMode(f->c));
    } else if (strcmp(cmd, "exit") == 0) {
        Fmu *f = fmu();
        status("fmi2ExitInitializationMode", f, f->api.ExitInitializationMode(f->c));
    } else if (strcmp(cmd, "terminate") == 0) {
        Fmu *f = fmu();
        status("fmi2Terminate", f, f->api.Terminate(f->c));
    } else if (strcmp(cmd, "reset") == 0) {
        Fmu *f = fmu();
        status("fmi2Reset", f, f->api.Reset(f->c));
    } else if (strcmp(cmd, "free") == 0) {
        Fmu *f = fmu();
        f->api.FreeInstance(f->c);
        f->c = NULL;
        status("fmi2FreeInstance", f, 0);
    } else if (strcmp(cmd, "debug") == 0) {
        Fmu *f = fmu();
        int on = (int)integer("ON");
        const char *cats[16];
        size_t n = 0;
        for (char *t; n < 16 && (t = next_token());) cats[n++] = t;
        status("fmi2SetDebugLogging", f, f->api.SetDebugLogging(f->c, on, n, cats));
    } else if (strcmp(cmd, "setr") == 0 || strcmp(cmd, "seti") == 0 || strcmp(cmd, "setb") == 0) {
        Fmu *f = fmu();
        Vr vr[MAX_VRS];
        double r[MAX_VRS];
        int i[MAX_VRS];
        size_t n = 0;
        for (char *t; (t = next_token());) {
            if (n == MAX_VRS) die("too many values", NULL);
            char *end;
            vr[n] = (Vr)strtoul(t, &end, 10);
            if (*end) die("not a value reference", t);
            if (cmd[3] == 'r') r[n] = number("value");
            else i[n] = (int)integer("value");
            n++;
        }
        int s = cmd[3] == 'r' ? f->api.SetReal(f->c, vr, n, r)
              : cmd[3] == 'i' ? f->api.SetInteger(f->c, vr, n, i)
                              : f->api.SetBoolean(f->c, vr, n, i);
        status(cmd[3] == 'r' ? "fmi2SetReal" : cmd[3] == 'i' ? "fmi2SetInteger" : "fmi2SetBoolean", f, s);
    } else if (strcmp(cmd, "getr") == 0 || strcmp(cmd, "geti") == 0 || strcmp(cmd, "getb") == 0) {
        Fmu *f = fmu();
        Vr vr[MAX_VRS];
        size_t n = 0;
        for (char *t; (t = next_token());) {
            if (n == MAX_VRS) die("too many value references", NULL);
            char *end;
            vr[n++] = (Vr)strtoul(t, &end, 10);
            if (*end) die("not a value reference", t);
        }
        double r[MAX_VRS] = {0}; /* what a failed call leaves is printed as 0 */
        int i[MAX_VRS] = {0};
        int s = cmd[3] == 'r' ? f->api.GetReal(f->c, vr, n, r)
              : cmd[3] == 'i' ? f->api.GetInteger(f->c, vr, n, i)
                              : f->api.GetBoolean(f->c, vr, n, i);
        status(cmd[3] == 'r' ? "fmi2GetReal" : cmd[3] == 'i' ? "fmi2GetInteger" : "fmi2GetBoolean", f, s);
        printf("get %s", f->name);
        for (size_t j = 0; j < n; j++) {
            if (cmd[3] == 'r') printf(" %.17g", r[j]);
            else printf(" %d", i[j]);
        }
        printf("\n");
    } else if (strcmp(cmd, "step") == 0) {
        Fmu *f = fmu();
        double t = number("T"), h = number("H");
        status("fmi2DoStep", f, f->api.DoStep(f->c, t, h, 1));
    } else if (strcmp(cmd, "connect") == 0) {
        if (n_connections == MAX_CONNECTIONS) die("too many connections", NULL);
        Connection *k = &connections[n_connections++];
        k->from = find(token("FROM"));
        k->to = find(token("TO"));
        k->n = vr_list(k->out, "output value references");
        if (vr_list(k->in, "input value references") != k->n) die("the two lists differ in length", NULL);
        k->nout = k->nin = k->n;
    } else if (strcmp(cmd, "transfer") == 0) {
        int s = 0, any = 0;
        for (char *t; s == 0 && (t = next_token()); any = 1) {
            char *end;
            long i = strtol(t, &end, 10);
            if (*end || i < 0 || i >= n_connections) die("no connection", t);
            s = transfer_one((int)i);
        }
        if (!any) s = transfer();
        printf("status transfer - %d\n", s);
    } else if (strcmp(cmd, "clear") == 0) {
        n_connections = 0;
        n_columns = 0;
    } else if (strcmp(cmd, "record") == 0) {
        if (n_columns == MAX_COLUMNS) die("too many record lines", NULL);
        Columns *col = &columns[n_columns++];
        col->fmu = find(token("FMU name"));
        col->n = col->nvr = vr_list(col->vr, "value references");
    } else if (strcmp(cmd, "run") == 0) {
        run();
    } else if (strcmp(cmd, "getstate") == 0) {
        Fmu *f = fmu();
        int s = slot();
        status("fmi2GetFMUstate", f, f->api.GetFMUstate(f->c, &f->states[s]));
    } else if (strcmp(cmd, "setstate") == 0) {
        Fmu *f = fmu();
        int s = slot();
        status("fmi2SetFMUstate", f, f->api.SetFMUstate(f->c, f->states[s]));
    } else if (strcmp(cmd, "freestate") == 0) {
        Fmu *f = fmu();
        int s = slot();
        status("fmi2FreeFMUstate", f, f->api.FreeFMUstate(f->c, &f->states[s]));
    } else if (strcmp(cmd, "serialize") == 0) {
        Fmu *f = fmu();
        int s = slot(), b = slot();
        size_t size = 0;
        int st = f->api.SerializedFMUstateSize(f->c, f->states[s], &size);
        status("fmi2SerializedFMUstateSize", f, st);
        if (st != 0) return;
        free(buffers[b]);
        buffers[b] = malloc(size ? size : 1);
        buffer_sizes[b] = size;
        status("fmi2SerializeFMUstate", f, f->api.SerializeFMUstate(f->c, f->states[s], buffers[b], size));
        printf("serialized %s %lu\n", f->name, (unsigned long)size);
    } else if (strcmp(cmd, "deserialize") == 0) {
        Fmu *f = fmu();
        int b = slot(), s = slot();
        if (!buffers[b]) die("empty buffer", NULL);
        status("fmi2DeSerializeFMUstate", f,
               f->api.DeSerializeFMUstate(f->c, buffers[b], buffer_sizes[b], &f->states[s]));
    } else {
        die("unknown command", cmd);
    }
}

/* --- FMI 3.0 instances ---------------------------------------------------------------------- */
static Fmu *fmu3(void) {
    Fmu *f = fmu();
    if (!f->v3) die("not an FMI 3.0 instance", f->name);
    return f;
}

static void fmi3_command(const char *cmd) {
    if (strcmp(cmd, "instantiate3") == 0) {
        if (n_fmus == MAX_FMUS) die("too many FMUs", NULL);
        Fmu *f = &fmus[n_fmus];
        snprintf(f->name, sizeof f->name, "%s", token("name"));
        f->v3 = true;
        const char *token_ = token("instantiation token");
        bool logging = integer("logging") != 0, event_mode = integer("event mode") != 0,
             early_return = integer("early return") != 0;
        const char *resources = token("resources path");
        if (strcmp(resources, "-") == 0) resources = NULL;
        load_api3(&f->api3, rest_of_line("library path"));
        printf("info %s %s\n", f->name, f->api3.GetVersion());
        f->c = f->api3.InstantiateCoSimulation(f->name, token_, resources, false, logging, event_mode, early_return,
                                               NULL, 0, f, logger3, NULL);
        status("fmi3InstantiateCoSimulation", f, f->c ? 0 : 3);
        if (f->c) n_fmus++;
    } else if (strcmp(cmd, "setup") == 0) {
        Fmu *f = fmu3();
        f->start = number("START");
        f->stop = number("STOP");
    } else if (strcmp(cmd, "enter") == 0) {
        Fmu *f = fmu3();
        status("fmi3EnterInitializationMode", f, f->api3.EnterInitializationMode(f->c, false, 0.0, f->start, true, f->stop));
    } else if (strcmp(cmd, "exit") == 0) {
        Fmu *f = fmu3();
        status("fmi3ExitInitializationMode", f, f->api3.ExitInitializationMode(f->c));
    } else if (strcmp(cmd, "eventmode") == 0) {
        Fmu *f = fmu3();
        status("fmi3EnterEventMode", f, f->api3.EnterEventMode(f->c));
    } else if (strcmp(cmd, "update") == 0) {
        Fmu *f = fmu3();
        bool again = true, terminate = false, nominals, values, defined = false;
        double next = 0.0;
        int s = 0;
        for (int k = 0; s == 0 && again && k < 100; k++)
            s = f->api3.UpdateDiscreteStates(f->c, &again, &terminate, &nominals, &values, &defined, &next);
        status("fmi3UpdateDiscreteStates", f, s);
        if (defined) printf("update %s %.17g\n", f->name, next);
        else printf("update %s none\n", f->name);
    } else if (strcmp(cmd, "stepmode") == 0) {
        Fmu *f = fmu3();
        status("fmi3EnterStepMode", f, f->api3.EnterStepMode(f->c));
    } else if (strcmp(cmd, "terminate") == 0) {
        Fmu *f = fmu3();
        status("fmi3Terminate", f, f->api3.Terminate(f->c));
    } else if (strcmp(cmd, "reset") == 0) {
        Fmu *f = fmu3();
        status("fmi3Reset", f, f->api3.Reset(f->c));
    } else if (strcmp(cmd, "free") == 0) {
        Fmu *f = fmu3();
        f->api3.FreeInstance(f->c);
        f->c = NULL;
        status("fmi3FreeInstance", f, 0);
    } else if (strcmp(cmd, "debug") == 0) {
        Fmu *f = fmu3();
        bool on = integer("ON") != 0;
        const char *cats[16];
        size_t n = 0;
        for (char *t; n < 16 && (t = next_token());) cats[n++] = t;
        status("fmi3SetDebugLogging", f, f->api3.SetDebugLogging(f->c, on, n, cats));
    } else if (strcmp(cmd, "set3") == 0) {
        const char *type = token("type");
        Fmu *f = fmu3();
        Vr vr = (Vr)integer("value reference");
        double r[MAX_VRS];
        int32_t i32[MAX_VRS];
        int64_t i64[MAX_VRS];
        bool b[MAX_VRS];
        size_t n = 0;
        for (char *t; (t = next_token()); n++) {
            if (n == MAX_VRS) die("too many values", NULL);
            char *end;
            r[n] = strtod(t, &end);
            if (*end) die("not a number", t);
            i32[n] = (int32_t)r[n];
            i64[n] = (int64_t)r[n];
            b[n] = r[n] != 0.0;
        }
        int s;
        const char *call;
        if (strcmp(type, "f64") == 0) { call = "fmi3SetFloat64"; s = f->api3.SetFloat64(f->c, &vr, 1, r, n); }
        else if (strcmp(type, "i32") == 0) { call = "fmi3SetInt32"; s = f->api3.SetInt32(f->c, &vr, 1, i32, n); }
        else if (strcmp(type, "i64") == 0) { call = "fmi3SetInt64"; s = f->api3.SetInt64(f->c, &vr, 1, i64, n); }
        else if (strcmp(type, "bool") == 0) { call = "fmi3SetBoolean"; s = f->api3.SetBoolean(f->c, &vr, 1, b, n); }
        else die("not a type", type);
        status(call, f, s);
    } else if (strcmp(cmd, "get3") == 0) {
        const char *type = token("type");
        Fmu *f = fmu3();
        size_t n = (size_t)integer("N");
        if (n > MAX_VRS) die("too many values", NULL);
        Vr vr[MAX_VRS];
        size_t nvr = 0;
        for (char *t; (t = next_token());) {
            if (nvr == MAX_VRS) die("too many value references", NULL);
            char *end;
            vr[nvr++] = (Vr)strtoul(t, &end, 10);
            if (*end) die("not a value reference", t);
        }
        double r[MAX_VRS] = {0};
        int32_t i32[MAX_VRS] = {0};
        int64_t i64[MAX_VRS] = {0};
        bool b[MAX_VRS] = {0};
        int s;
        const char *call;
        if (strcmp(type, "f64") == 0) { call = "fmi3GetFloat64"; s = f->api3.GetFloat64(f->c, vr, nvr, r, n); }
        else if (strcmp(type, "i32") == 0) { call = "fmi3GetInt32"; s = f->api3.GetInt32(f->c, vr, nvr, i32, n); }
        else if (strcmp(type, "i64") == 0) { call = "fmi3GetInt64"; s = f->api3.GetInt64(f->c, vr, nvr, i64, n); }
        else if (strcmp(type, "bool") == 0) { call = "fmi3GetBoolean"; s = f->api3.GetBoolean(f->c, vr, nvr, b, n); }
        else die("not a type", type);
        status(call, f, s);
        printf("get %s", f->name);
        for (size_t j = 0; j < n; j++) {
            if (type[0] == 'f') printf(" %.17g", r[j]);
            else if (type[1] == '3') printf(" %ld", (long)i32[j]);
            else if (type[0] == 'i') printf(" %lld", (long long)i64[j]);
            else printf(" %d", b[j]);
        }
        printf("\n");
    } else if (strcmp(cmd, "step") == 0) {
        Fmu *f = fmu3();
        double t = number("T"), h = number("H");
        bool event = false, terminate = false, early = false;
        double last = 0.0;
        status("fmi3DoStep", f, f->api3.DoStep(f->c, t, h, true, &event, &terminate, &early, &last));
        printf("dostep %s %d %d %.17g\n", f->name, event, early, last);
        f->pending = event;
    } else if (strcmp(cmd, "connect3") == 0) {
        if (n_connections == MAX_CONNECTIONS) die("too many connections", NULL);
        Connection *k = &connections[n_connections++];
        k->from = find(token("FROM"));
        k->to = find(token("TO"));
        k->n = (size_t)integer("N");
        if (k->n > MAX_VRS) die("too many values", NULL);
        k->nout = vr_list(k->out, "output value references");
        k->nin = vr_list(k->in, "input value references");
    } else if (strcmp(cmd, "record3") == 0) {
        if (n_columns == MAX_COLUMNS) die("too many record lines", NULL);
        Columns *col = &columns[n_columns++];
        col->fmu = find(token("FMU name"));
        col->n = (size_t)integer("N");
        if (col->n > MAX_VRS) die("too many values", NULL);
        col->nvr = vr_list(col->vr, "value references");
    } else if (strcmp(cmd, "getstate") == 0) {
        Fmu *f = fmu3();
        int s = slot();
        status("fmi3GetFMUState", f, f->api3.GetFMUState(f->c, &f->states[s]));
    } else if (strcmp(cmd, "setstate") == 0) {
        Fmu *f = fmu3();
        int s = slot();
        status("fmi3SetFMUState", f, f->api3.SetFMUState(f->c, f->states[s]));
    } else if (strcmp(cmd, "freestate") == 0) {
        Fmu *f = fmu3();
        int s = slot();
        status("fmi3FreeFMUState", f, f->api3.FreeFMUState(f->c, &f->states[s]));
    } else if (strcmp(cmd, "serialize") == 0) {
        Fmu *f = fmu3();
        int s = slot(), b = slot();
        size_t size = 0;
        int st = f->api3.SerializedFMUStateSize(f->c, f->states[s], &size);
        status("fmi3SerializedFMUStateSize", f, st);
        if (st != 0) return;
        free(buffers[b]);
        buffers[b] = malloc(size ? size : 1);
        buffer_sizes[b] = size;
        status("fmi3SerializeFMUState", f,
               f->api3.SerializeFMUState(f->c, f->states[s], (unsigned char *)buffers[b], size));
        printf("serialized %s %lu\n", f->name, (unsigned long)size);
    } else if (strcmp(cmd, "deserialize") == 0) {
        Fmu *f = fmu3();
        int b = slot(), s = slot();
        if (!buffers[b]) die("empty buffer", NULL);
        status("fmi3DeserializeFMUState", f,
               f->api3.DeserializeFMUState(f->c, (const unsigned char *)buffers[b], buffer_sizes[b], &f->states[s]));
    } else {
        die("unknown command", cmd);
    }
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s SCRIPT\n", argv[0]);
        return 2;
    }
    FILE *script = fopen(argv[1], "r");
    if (!script) die("cannot open", argv[1]);
    static char line[65536];
    while (fgets(line, sizeof line, script)) {
        line_no++;
        line[strcspn(line, "#\r\n")] = '\0';
        rest = line;
        char *cmd = next_token();
        if (!cmd) continue;
        command(cmd);
        if (strcmp(cmd, "instantiate") != 0 && strcmp(cmd, "instantiate3") != 0 && next_token())
            die("unexpected token after the command", NULL);
    }
    fclose(script);
    for (int i = 0; i < MAX_SLOTS; i++) free(buffers[i]);
    fflush(stdout);
    return 0;
}
