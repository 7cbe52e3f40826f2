/*
 * A minimal non-Python FMI 2.0 importer for the controller FMU tests: dlopen + dlsym, nothing else
 * (LoadLibrary + GetProcAddress when built for Windows with mingw-w64; test_portable.py runs it
 * under wine, and built for aarch64 under qemu).
 *
 *   master run  LIB.so GUID RESOURCE_URI N_OBS N_ACTION IN.bin OUT.bin
 *       reads N_STEPS x N_OBS doubles from IN.bin, does one fmi2DoStep per row with the default
 *       step size read from the FMU (passed as env FTDT_STEP, default 0.1), writes the outputs.
 *   master fuzz LIB.so GUID RESOURCE_URI N_OBS N_ACTION SEED N_CALLS
 *       random call sequences on up to 3 instances, checking each status against a model of the FMI
 *       state machine (the error state included: every fmi2Error enters it), with corrupted
 *       serialized states and steps above the FMU's bound (env FTDT_MAX_STEPS, default 6000);
 *       frees everything at the end (run it under valgrind).
 *   master errors LIB GUID RESOURCE_URI N_OBS N_ACTION MAX_STEPS
 *       scripted checks of the bound on one fmi2DoStep (MAX_STEPS model steps), the FMI error state
 *       and the validation of restored states; prints one line per check passed.
 * Exit status 0 on success; 1 with a message on stderr otherwise.
 */

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

/* The one platform difference an importer has: how it opens a shared library. */
#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library lib_open(const char *path) { return LoadLibraryA(path); }
static void *lib_sym(Library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
static void lib_close(Library lib) { FreeLibrary(lib); }
static const char *lib_error(void) {
    static char text[48];
    snprintf(text, sizeof text, "Windows error %lu", (unsigned long)GetLastError());
    return text;
}
#else
#include <dlfcn.h>
typedef void *Library;
static Library lib_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(Library lib, const char *name) { return dlsym(lib, name); }
static void lib_close(Library lib) { dlclose(lib); }
static const char *lib_error(void) { return dlerror(); }
#endif

#define N_INST 3
#define N_SNAP 4

static int log_count = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char buf[1024];
    va_list ap;
    (void)env; (void)name; (void)status; (void)category;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap); /* treat it as a format string, as many importers do */
    va_end(ap);
    log_count++;
    if (getenv("FTDT_MASTER_VERBOSE")) fprintf(stderr, "[%d] %s: %s\n", status, category, buf);
}

typedef struct {
    Library lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serial_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    fmi2GetRealStatusTYPE *get_real_status;
    fmi2GetVersionTYPE *get_version;
} Api;

static void *sym(Library lib, const char *name) {
    void *p = lib_sym(lib, name);
    if (p == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(1);
    }
    return p;
}

static void load(Api *api, const char *path) {
    api->lib = lib_open(path);
    if (api->lib == NULL) {
        fprintf(stderr, "cannot load %s: %s\n", path, lib_error());
        exit(1);
    }
    api->instantiate = (fmi2InstantiateTYPE *)sym(api->lib, "fmi2Instantiate");
    api->free_instance = (fmi2FreeInstanceTYPE *)sym(api->lib, "fmi2FreeInstance");
    api->setup = (fmi2SetupExperimentTYPE *)sym(api->lib, "fmi2SetupExperiment");
    api->enter_init = (fmi2EnterInitializationModeTYPE *)sym(api->lib, "fmi2EnterInitializationMode");
    api->exit_init = (fmi2ExitInitializationModeTYPE *)sym(api->lib, "fmi2ExitInitializationMode");
    api->terminate = (fmi2TerminateTYPE *)sym(api->lib, "fmi2Terminate");
    api->reset = (fmi2ResetTYPE *)sym(api->lib, "fmi2Reset");
    api->set_real = (fmi2SetRealTYPE *)sym(api->lib, "fmi2SetReal");
    api->get_real = (fmi2GetRealTYPE *)sym(api->lib, "fmi2GetReal");
    api->get_integer = (fmi2GetIntegerTYPE *)sym(api->lib, "fmi2GetInteger");
    api->do_step = (fmi2DoStepTYPE *)sym(api->lib, "fmi2DoStep");
    api->get_state = (fmi2GetFMUstateTYPE *)sym(api->lib, "fmi2GetFMUstate");
    api->set_state = (fmi2SetFMUstateTYPE *)sym(api->lib, "fmi2SetFMUstate");
    api->free_state = (fmi2FreeFMUstateTYPE *)sym(api->lib, "fmi2FreeFMUstate");
    api->serial_size = (fmi2SerializedFMUstateSizeTYPE *)sym(api->lib, "fmi2SerializedFMUstateSize");
    api->serialize = (fmi2SerializeFMUstateTYPE *)sym(api->lib, "fmi2SerializeFMUstate");
    api->deserialize = (fmi2DeSerializeFMUstateTYPE *)sym(api->lib, "fmi2DeSerializeFMUstate");
    api->set_debug_logging = (fmi2SetDebugLoggingTYPE *)sym(api->lib, "fmi2SetDebugLogging");
    api->get_real_status = (fmi2GetRealStatusTYPE *)sym(api->lib, "fmi2GetRealStatus");
    api->get_version = (fmi2GetVersionTYPE *)sym(api->lib, "fmi2GetVersion");
    if (strcmp(api->get_version(), "2.0") != 0) {
        fprintf(stderr, "fmi2GetVersion is not 2.0\n");
        exit(1);
    }
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static double step_size(void) {
    const char *s = getenv("FTDT_STEP");
    return s ? atof(s) : 0.1;
}

static int run(const Api *api, const char *guid, const char *uri, int n_obs, int n_action, const char *in_path,
               const char *out_path) {
    FILE *in = fopen(in_path, "rb"), *out = fopen(out_path, "wb");
    double h = step_size(), t = 0.0;
    double *x = calloc((size_t)n_obs, sizeof(double)), *y = calloc((size_t)n_action, sizeof(double));
    fmi2ValueReference *vin = calloc((size_t)n_obs, sizeof *vin), *vout = calloc((size_t)n_action, sizeof *vout);
    fmi2Component c;
    long k = 0;
    if (!in || !out || !x || !y || !vin || !vout) {
        fprintf(stderr, "cannot open files or allocate\n");
        return 1;
    }
    for (int i = 0; i < n_obs; ++i) vin[i] = (fmi2ValueReference)i;
    for (int i = 0; i < n_action; ++i) vout[i] = (fmi2ValueReference)(n_obs + i);
    c = api->instantiate("master", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
    if (c == NULL || api->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
        api->enter_init(c) != fmi2OK || api->exit_init(c) != fmi2OK) {
        fprintf(stderr, "initialization failed\n");
        return 1;
    }
    while (fread(x, sizeof(double), (size_t)n_obs, in) == (size_t)n_obs) {
        fmi2Status st;
        if (api->set_real(c, vin, (size_t)n_obs, x) != fmi2OK) return fprintf(stderr, "setReal failed\n"), 1;
        st = api->do_step(c, t, h, fmi2True);
        if (st != fmi2OK && st != fmi2Warning) return fprintf(stderr, "doStep %ld failed: %d\n", k, st), 1;
        if (api->get_real(c, vout, (size_t)n_action, y) != fmi2OK) return fprintf(stderr, "getReal failed\n"), 1;
        fwrite(y, sizeof(double), (size_t)n_action, out);
        t = (double)(++k) * h;
    }
    api->terminate(c);
    api->free_instance(c);
    fclose(in);
    fclose(out);
    free(x); free(y); free(vin); free(vout);
    return 0;
}

/* ---- fuzzing ---------------------------------------------------------------------------------- */

enum { P_NONE = 0, P_INST = 1, P_INIT = 2, P_STEP = 4, P_TERM = 8, P_ERR = 16 };

/* Serialized layout of ftdt_fmi2.c (version 2): header of 88 bytes, u32 phase, u32 pad, then these. */
#define OFF_START_TIME 96
#define OFF_TIME 104
#define OFF_INPUTS 120

typedef struct {
    fmi2Component c;
    int phase;
    double t;
    fmi2FMUstate snap[N_SNAP];
    int snap_phase[N_SNAP];
    double snap_t[N_SNAP];
} Slot;

static uint64_t rng_state;

static uint32_t rnd(void) {
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state >> 32);
}

static double rnd_unit(void) { return (double)rnd() / 4294967296.0; }

static int failures = 0;

static void expect(int ok, long call, const char *what, fmi2Status st) {
    if (!ok) {
        fprintf(stderr, "call %ld: %s returned unexpected status %d\n", call, what, st);
        failures++;
    }
}

static long max_steps(void) {
    const char *s = getenv("FTDT_MAX_STEPS");
    return s ? atol(s) : 6000;
}

static int fuzz(const Api *api, const char *guid, const char *uri, int n_obs, int n_action, uint64_t seed,
                long n_calls) {
    Slot slots[N_INST];
    double h0 = step_size();
    int n_vr = n_obs + n_action;
    memset(slots, 0, sizeof slots);
    rng_state = seed * 2654435761u + 88172645463325252ull;
    /* A wrong GUID and a Model Exchange request must both be refused with NULL. */
    if (api->instantiate("x", fmi2CoSimulation, "{wrong}", uri, &callbacks, 0, 0) != NULL ||
        api->instantiate("x", fmi2ModelExchange, guid, uri, &callbacks, 0, 0) != NULL) {
        fprintf(stderr, "instantiate accepted a wrong GUID or type\n");
        return 1;
    }
    for (long call = 0; call < n_calls; ++call) {
        Slot *s = &slots[rnd() % N_INST];
        int op = (int)(rnd() % 20);
        fmi2Status st = fmi2OK;
        if (s->c == NULL) {
            s->c = api->instantiate("fuzz", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, rnd() % 2);
            if (s->c == NULL) return fprintf(stderr, "instantiate failed\n"), 1;
            s->phase = P_INST;
            s->t = 0.0;
            continue;
        }
        switch (op) {
        case 0:
            st = api->setup(s->c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
            expect((st == fmi2OK) == (s->phase == P_INST), call, "setupExperiment", st);
            if (st == fmi2OK) s->t = 0.0;
            break;
        case 1:
            st = api->enter_init(s->c);
            expect((st == fmi2OK) == (s->phase == P_INST), call, "enterInitializationMode", st);
            if (st == fmi2OK) s->phase = P_INIT;
            break;
        case 2:
            st = api->exit_init(s->c);
            expect((st == fmi2OK) == (s->phase == P_INIT), call, "exitInitializationMode", st);
            if (st == fmi2OK) s->phase = P_STEP;
            break;
        case 3: case 4: case 5: { /* doStep, mostly valid */
            int n = 1 + (int)(rnd() % 3);
            int valid = rnd() % 8 != 0;
            double h = valid ? n * h0 : h0 * (rnd_unit() * 3.0 - 0.5);
            st = api->do_step(s->c, s->t, h, fmi2True);
            if (s->phase != P_STEP) expect(st == fmi2Error, call, "doStep in wrong state", st);
            else if (valid) expect(st == fmi2OK || st == fmi2Warning, call, "doStep", st);
            else expect(st == fmi2Error || fabs(h / h0 - floor(h / h0 + 0.5)) < 1e-8, call, "doStep bad h", st);
            if (st == fmi2OK || st == fmi2Warning) s->t += h;
            break;
        }
        case 6: case 7: { /* setReal on random references, sometimes non-finite values or outputs */
            fmi2ValueReference vr[4];
            double v[4];
            int any_output = 0;
            for (int i = 0; i < 4; ++i) {
                vr[i] = (fmi2ValueReference)(rnd() % (unsigned)(n_vr + 2));
                if ((int)vr[i] >= n_obs) any_output = 1;
                switch (rnd() % 10) {
                case 0: v[i] = NAN; break;
                case 1: v[i] = INFINITY; break;
                case 2: v[i] = 1e300; break;
                default: v[i] = (rnd_unit() - 0.5) * 2000.0;
                }
            }
            st = api->set_real(s->c, vr, 4, v);
            expect((st == fmi2OK) == (!any_output && (s->phase & (P_INST | P_INIT | P_STEP))), call, "setReal", st);
            break;
        }
        case 8: { /* getReal of everything; outputs must be finite */
            fmi2ValueReference vr[64];
            double v[64];
            int n = n_vr < 64 ? n_vr : 64;
            for (int i = 0; i < n; ++i) vr[i] = (fmi2ValueReference)i;
            st = api->get_real(s->c, vr, (size_t)n, v);
            expect((st == fmi2OK) == ((s->phase & (P_INIT | P_STEP | P_TERM | P_ERR)) != 0), call, "getReal", st);
            if (st == fmi2OK)
                for (int i = n_obs; i < n; ++i)
                    if (!isfinite(v[i])) expect(0, call, "getReal output not finite", st);
            break;
        }
        case 9: { /* get a snapshot into a random slot (new or reused) */
            int k = (int)(rnd() % N_SNAP);
            st = api->get_state(s->c, &s->snap[k]);
            expect(st == fmi2OK, call, "getFMUstate", st);
            s->snap_phase[k] = s->phase;
            s->snap_t[k] = s->t;
            break;
        }
        case 10: {
            int k = (int)(rnd() % N_SNAP);
            if (s->snap[k] == NULL) break;
            st = api->set_state(s->c, s->snap[k]);
            expect(st == fmi2OK, call, "setFMUstate", st);
            s->phase = s->snap_phase[k];
            s->t = s->snap_t[k];
            break;
        }
        case 11: {
            int k = (int)(rnd() % N_SNAP);
            st = api->free_state(s->c, &s->snap[k]);
            expect(st == fmi2OK && s->snap[k] == NULL, call, "freeFMUstate", st);
            break;
        }
        case 12: { /* serialize, maybe corrupt, deserialize */
            int k = (int)(rnd() % N_SNAP), corrupt = rnd() % 3 == 0;
            size_t size = 0;
            fmi2Byte *buf;
            fmi2FMUstate restored = NULL;
            if (s->snap[k] == NULL) break;
            st = api->serial_size(s->c, s->snap[k], &size);
            expect(st == fmi2OK && size > 0, call, "serializedFMUstateSize", st);
            buf = malloc(size + 1);
            st = api->serialize(s->c, s->snap[k], buf, size);
            expect(st == fmi2OK, call, "serializeFMUstate", st);
            st = api->serialize(s->c, s->snap[k], buf, size - 1);
            expect(st == fmi2Error, call, "serializeFMUstate into a short buffer", st);
            s->phase = P_ERR; /* serialization and deserialization are allowed there */
            if (corrupt) buf[rnd() % 30] ^= (fmi2Byte)0x5a;
            st = api->deserialize(s->c, buf, corrupt && rnd() % 2 ? size + 1 : size, &restored);
            /* every byte of the header is checked, so a corrupt one is always refused */
            expect((st == fmi2OK) == !corrupt, call, "deSerializeFMUstate", st);
            if (st == fmi2OK) {
                st = api->set_state(s->c, restored);
                expect(st == fmi2OK, call, "setFMUstate of deserialized", st);
                s->phase = s->snap_phase[k];
                s->t = s->snap_t[k];
                api->free_state(s->c, &restored);
            } else {
                s->phase = P_ERR;
            }
            free(buf);
            st = fmi2OK; /* the phase is already set */
            break;
        }
        case 13:
            st = api->reset(s->c);
            expect(st == fmi2OK, call, "reset", st);
            s->phase = P_INST;
            s->t = 0.0;
            break;
        case 14:
            st = api->terminate(s->c);
            expect((st == fmi2OK) == (s->phase == P_STEP), call, "terminate", st);
            if (st == fmi2OK) s->phase = P_TERM;
            break;
        case 15: { /* odd arguments that must be refused without a crash */
            fmi2ValueReference vr = 0;
            fmi2Integer iv = 0;
            double t = 0.0;
            const char *bad_category[] = {"noSuchCategory"};
            st = api->get_real_status(s->c, fmi2LastSuccessfulTime, &t);
            expect((st == fmi2OK) == ((s->phase & (P_STEP | P_TERM)) != 0), call, "getRealStatus", st);
            expect(api->get_integer(s->c, &vr, 1, &iv) == fmi2Error, call, "getInteger", fmi2Error);
            expect(api->get_state(s->c, NULL) == fmi2Error, call, "getFMUstate(NULL)", fmi2Error);
            expect(api->set_state(s->c, NULL) == fmi2Error, call, "setFMUstate(NULL)", fmi2Error);
            expect(api->set_debug_logging(s->c, fmi2True, 1, bad_category) == fmi2Error, call, "debug", fmi2Error);
            expect(api->do_step(NULL, 0.0, h0, fmi2True) == fmi2Error, call, "doStep(NULL)", fmi2Error);
            api->free_instance(NULL);
            st = fmi2Error; /* the refused calls above put the instance in the error state */
            break;
        }
        case 16: { /* a serialized state whose payload breaks an invariant: refused, error state */
            int k = (int)(rnd() % N_SNAP), how = (int)(rnd() % 4);
            size_t size = 0;
            fmi2Byte *buf;
            fmi2FMUstate restored = NULL;
            double nan = NAN, off_grid;
            float fnan = NAN;
            if (s->snap[k] == NULL) break;
            api->serial_size(s->c, s->snap[k], &size);
            buf = malloc(size);
            st = api->serialize(s->c, s->snap[k], buf, size);
            expect(st == fmi2OK, call, "serializeFMUstate", st);
            switch (how) {
            case 0: memcpy(buf + OFF_TIME, &nan, 8); break;
            case 1:
                memcpy(&off_grid, buf + OFF_TIME, 8);
                off_grid += 0.5 * h0;
                memcpy(buf + OFF_TIME, &off_grid, 8);
                break;
            case 2: memcpy(buf + OFF_INPUTS + 8 * (size_t)(n_obs + (int)(rnd() % (unsigned)n_action)), &nan, 8); break;
            default: {
                size_t n_state = (size - OFF_INPUTS - 8 * (size_t)(n_obs + n_action)) / 4;
                if (n_state == 0) memcpy(buf + OFF_START_TIME, &nan, 8);
                else memcpy(buf + size - 4 * (1 + rnd() % n_state), &fnan, 4);
            }
            }
            st = api->deserialize(s->c, buf, size, &restored);
            expect(st == fmi2Error && restored == NULL, call, "deSerializeFMUstate of a broken payload", st);
            free(buf);
            break;
        }
        case 17: /* a step above the FMU's bound on the work of one call */
            st = api->do_step(s->c, s->t, (double)(max_steps() + 1 + (long)(rnd() % 3)) * h0, fmi2True);
            expect(st == fmi2Error, call, "doStep above the bound", st);
            break;
        default: { /* free the instance with its snapshots */
            for (int k = 0; k < N_SNAP; ++k) api->free_state(s->c, &s->snap[k]);
            api->free_instance(s->c);
            memset(s, 0, sizeof *s);
            break;
        }
        }
        if (st == fmi2Error && s->c != NULL) s->phase = P_ERR; /* every fmi2Error enters the error state */
    }
    for (int i = 0; i < N_INST; ++i) {
        if (slots[i].c == NULL) continue;
        for (int k = 0; k < N_SNAP; ++k) api->free_state(slots[i].c, &slots[i].snap[k]);
        api->free_instance(slots[i].c);
    }
    fprintf(stderr, "fuzz: %ld calls, %d log messages, %d failures\n", n_calls, log_count, failures);
    return failures ? 1 : 0;
}

/* ---- scripted checks of the error handling ---------------------------------------------------- */

static int check_failures = 0;

static void check(int ok, const char *what) {
    if (ok) {
        fprintf(stdout, "ok: %s\n", what);
    } else {
        fprintf(stderr, "FAILED: %s\n", what);
        check_failures++;
    }
}

static fmi2Component started(const Api *api, const char *guid, const char *uri) {
    fmi2Component c = api->instantiate("checks", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
    if (c == NULL || api->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK || api->enter_init(c) != fmi2OK ||
        api->exit_init(c) != fmi2OK) {
        fprintf(stderr, "initialization failed\n");
        exit(1);
    }
    return c;
}

static void set_inputs(const Api *api, fmi2Component c, int n_obs, double value) {
    fmi2ValueReference vr[64];
    double x[64];
    for (int i = 0; i < n_obs && i < 64; ++i) {
        vr[i] = (fmi2ValueReference)i;
        x[i] = value * (1.0 + 0.1 * i);
    }
    api->set_real(c, vr, (size_t)(n_obs < 64 ? n_obs : 64), x);
}

static void get_outputs(const Api *api, fmi2Component c, int n_obs, int n_action, double *y) {
    fmi2ValueReference vr[16];
    for (int i = 0; i < n_action && i < 16; ++i) vr[i] = (fmi2ValueReference)(n_obs + i);
    api->get_real(c, vr, (size_t)(n_action < 16 ? n_action : 16), y);
}

static int same(const double *a, const double *b, int n) {
    for (int i = 0; i < n; ++i)
        if (a[i] != b[i]) return 0;
    return 1;
}

static int errors(const Api *api, const char *guid, const char *uri, int n_obs, int n_action, long bound) {
    double h = step_size(), y0[16], y1[16], t;
    fmi2Component c = started(api, guid, uri);
    fmi2FMUstate good = NULL, restored = NULL;
    size_t size = 0;
    fmi2Byte *blob, *bad;
    double nan = NAN;
    float fnan = NAN;
    uint64_t too_many;

    /* 1. the bound on the work of one call */
    set_inputs(api, c, n_obs, 1.0);
    check(api->do_step(c, 0.0, (double)bound * h, fmi2True) == fmi2OK, "a step of exactly the bound runs");
    t = (double)bound * h;
    get_outputs(api, c, n_obs, n_action, y0);
    api->get_state(c, &good);
    check(api->do_step(c, t, (double)(bound + 1) * h, fmi2True) == fmi2Error, "a step above the bound is refused");
    get_outputs(api, c, n_obs, n_action, y1);
    check(same(y0, y1, n_action), "the refused step changed no output");
    check(api->do_step(c, t, h, fmi2True) == fmi2Error, "after an fmi2Error the instance is in the error state: "
                                                         "fmi2DoStep is refused");
    /* 2. the error state: what is legal there, and how to leave it */
    check(api->set_real(c, NULL, 0, NULL) == fmi2Error, "fmi2SetReal is refused in the error state");
    check(api->terminate(c) == fmi2Error, "fmi2Terminate is refused in the error state");
    check(api->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2Error,
          "fmi2SetupExperiment is refused in the error state");
    {
        fmi2ValueReference vr = (fmi2ValueReference)n_obs;
        double v = NAN;
        check(api->get_real(c, &vr, 1, &v) == fmi2OK && v == y0[0], "fmi2GetReal works in the error state");
    }
    {
        fmi2FMUstate in_error = NULL;
        check(api->get_state(c, &in_error) == fmi2OK, "fmi2GetFMUstate works in the error state");
        check(api->free_state(c, &in_error) == fmi2OK, "fmi2FreeFMUstate works in the error state");
    }
    check(api->set_state(c, good) == fmi2OK, "fmi2SetFMUstate of a state taken before the error succeeds");
    set_inputs(api, c, n_obs, 1.0);
    check(api->do_step(c, t, h, fmi2True) == fmi2OK, "... and leaves the error state: stepping goes on");
    check(api->do_step(c, t, h, fmi2True) == fmi2Error, "a step from a communication point other than the "
                                                        "instance's time is refused");
    check(api->reset(c) == fmi2OK, "fmi2Reset works in the error state");
    check(api->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK && api->enter_init(c) == fmi2OK &&
              api->exit_init(c) == fmi2OK && api->do_step(c, 0.0, h, fmi2True) == fmi2OK,
          "after fmi2Reset the instance initializes and steps again");

    /* 3. restored states are validated in full; a bad one is refused and changes nothing */
    api->set_state(c, good);
    api->serial_size(c, good, &size);
    blob = malloc(size);
    bad = malloc(size);
    api->serialize(c, good, blob, size);
    check(api->deserialize(c, blob, size, &restored) == fmi2OK && restored != NULL,
          "a state serialized by the FMU deserializes");
    api->free_state(c, &restored);
    get_outputs(api, c, n_obs, n_action, y0);
#define REFUSED(what)                                                                                   \
    do {                                                                                                \
        restored = NULL;                                                                                \
        check(api->deserialize(c, bad, size, &restored) == fmi2Error && restored == NULL, what);        \
        get_outputs(api, c, n_obs, n_action, y1);                                                       \
        check(same(y0, y1, n_action), "... and the instance keeps its values");                        \
        check(api->set_state(c, good) == fmi2OK, "... and a good state restores it");                   \
    } while (0)
    memcpy(bad, blob, size);
    memcpy(bad + OFF_TIME, &nan, 8);
    REFUSED("a state with a NaN time is refused");
    memcpy(bad, blob, size);
    {
        double off = t + 0.5 * h;
        memcpy(bad + OFF_TIME, &off, 8);
    }
    REFUSED("a state whose time is off the sample grid is refused");
    memcpy(bad, blob, size);
    memcpy(bad + OFF_START_TIME, &nan, 8);
    REFUSED("a state with a NaN start time is refused");
    memcpy(bad, blob, size);
    too_many = (uint64_t)bound + 5u;
    memcpy(bad + OFF_TIME + 8, &too_many, 8);
    REFUSED("a state that counts more model steps than periods passed is refused");
    memcpy(bad, blob, size);
    memcpy(bad + OFF_INPUTS + 8 * (size_t)n_obs, &nan, 8);
    REFUSED("a state with a NaN output is refused");
    if (size > OFF_INPUTS + 8 * (size_t)(n_obs + n_action)) {
        memcpy(bad, blob, size);
        memcpy(bad + size - 4, &fnan, 4);
        REFUSED("a state with a NaN network-state value is refused");
    }
    memcpy(bad, blob, size);
    bad[OFF_START_TIME - 8] = 0x7f; /* the phase */
    REFUSED("a state with an unknown phase is refused");
#undef REFUSED
    {
        double in0[64];
        fmi2ValueReference vr[64];
        for (int i = 0; i < n_obs && i < 64; ++i) vr[i] = (fmi2ValueReference)i;
        /* inputs may be anything (NaN inputs are the FMU's to handle in fmi2DoStep): still accepted */
        memcpy(bad, blob, size);
        memcpy(bad + OFF_INPUTS, &nan, 8);
        restored = NULL;
        check(api->deserialize(c, bad, size, &restored) == fmi2OK && api->set_state(c, restored) == fmi2OK &&
                  api->get_real(c, vr, 1, in0) == fmi2OK && isnan(in0[0]),
              "a state with a NaN input is accepted as it is");
        api->free_state(c, &restored);
    }
    free(blob);
    free(bad);
    api->free_state(c, &good);
    api->free_instance(c);
    fprintf(stdout, "%d failed\n", check_failures);
    return check_failures ? 1 : 0;
}

int main(int argc, char **argv) {
    Api api;
    int rc;
    if (argc < 8) {
        fprintf(stderr, "usage: master run|fuzz LIB GUID URI N_OBS N_ACTION ...\n");
        return 1;
    }
    load(&api, argv[2]);
    if (strcmp(argv[1], "run") == 0 && argc == 9)
        rc = run(&api, argv[3], argv[4], atoi(argv[5]), atoi(argv[6]), argv[7], argv[8]);
    else if (strcmp(argv[1], "errors") == 0 && argc == 8)
        rc = errors(&api, argv[3], argv[4], atoi(argv[5]), atoi(argv[6]), atol(argv[7]));
    else if (strcmp(argv[1], "fuzz") == 0 && argc == 9)
        rc = fuzz(&api, argv[3], argv[4], atoi(argv[5]), atoi(argv[6]), strtoull(argv[7], NULL, 10), atol(argv[8]));
    else {
        fprintf(stderr, "bad arguments\n");
        rc = 1;
    }
    lib_close(api.lib);
    return rc;
}
