/* Instantiates, runs a few steps, terminates and frees an FMU `n` times, for valgrind:
 *   cc tests/fmu_cycles.c -ldl -o fmu_cycles && valgrind --leak-check=full ./fmu_cycles X.so GUID n
 * Also takes, serializes, restores and frees an FMU state in every cycle. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *C;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*alloc)(size_t, size_t);
    void (*free)(void *);
    void *step_finished;
    void *env;
} Callbacks;

static void logger(void *env, const char *name, int status, const char *cat, const char *fmt, ...) {
    (void)env; (void)name; (void)status; (void)cat; (void)fmt;
}

typedef C (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef void (*Free)(C);
typedef int (*Setup)(C, int, double, double, int, double);
typedef int (*Call)(C);
typedef int (*Step)(C, double, double, int);
typedef int (*GetState)(C, void **);
typedef int (*SetState)(C, void *);
typedef int (*StateSize)(C, void *, size_t *);
typedef int (*Serialize)(C, void *, char *, size_t);
typedef int (*Deserialize)(C, const char *, size_t, void **);

#define SYM(T, name) T name = (T)dlsym(lib, #name); if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }

int main(int argc, char **argv) {
    if (argc < 4) { fprintf(stderr, "usage: %s FMU.so GUID CYCLES\n", argv[0]); return 2; }
    void *lib = dlopen(argv[1], RTLD_NOW);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    SYM(Instantiate, fmi2Instantiate);
    SYM(Free, fmi2FreeInstance);
    SYM(Setup, fmi2SetupExperiment);
    SYM(Call, fmi2EnterInitializationMode);
    SYM(Call, fmi2ExitInitializationMode);
    SYM(Step, fmi2DoStep);
    SYM(Call, fmi2Terminate);
    SYM(GetState, fmi2GetFMUstate);
    SYM(SetState, fmi2SetFMUstate);
    SYM(GetState, fmi2FreeFMUstate);
    SYM(StateSize, fmi2SerializedFMUstateSize);
    SYM(Serialize, fmi2SerializeFMUstate);
    SYM(Deserialize, fmi2DeSerializeFMUstate);
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    int n = atoi(argv[3]);
    for (int i = 0; i < n; i++) {
        C c = fmi2Instantiate("cycle", 1, argv[2], "file:///tmp", &cb, 0, 0);
        if (!c) { fprintf(stderr, "instantiate failed in cycle %d\n", i); return 1; }
        int s = fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) | fmi2EnterInitializationMode(c) | fmi2ExitInitializationMode(c);
        for (int k = 0; k < 3; k++) s |= fmi2DoStep(c, k * 1e-3, 1e-3, 1);
        void *state = NULL, *copy = NULL;
        size_t size = 0;
        s |= fmi2GetFMUstate(c, &state) | fmi2SerializedFMUstateSize(c, state, &size);
        char *buf = malloc(size);
        s |= fmi2SerializeFMUstate(c, state, buf, size) | fmi2DeSerializeFMUstate(c, buf, size, &copy);
        s |= fmi2SetFMUstate(c, copy) | fmi2FreeFMUstate(c, &state) | fmi2FreeFMUstate(c, &copy);
        free(buf);
        s |= fmi2Terminate(c);
        /* A wrong-GUID instantiation must return NULL without leaking. */
        if (fmi2Instantiate("bad", 1, "{nope}", "", &cb, 0, 0)) { fprintf(stderr, "wrong GUID accepted\n"); return 1; }
        fmi2FreeInstance(c);
        if (s != 0) { fprintf(stderr, "an FMI call failed in cycle %d\n", i); return 1; }
    }
    dlclose(lib);
    printf("%d cycles done\n", n);
    return 0;
}
