/* A minimal FMI 2.0 Co-Simulation host in C that flies the paper loop through the packaged FMUs'
 * binaries and writes a bit-exact trace. scripts/test-win64.sh builds it twice, natively with cc
 * (dlopen of binaries/linux64/<id>.so) and with x86_64-w64-mingw32-gcc (LoadLibrary of
 * binaries/win64/<id>.dll, run under wine), and requires the two traces to be identical.
 *
 * usage: paper_host DIR TRACE [METHOD [T_END]]
 *   DIR     folder holding the unpacked FMUs: DIR/<Model>/modelDescription.xml and
 *           DIR/<Model>/binaries/<platform>/<Model>.<so|dll>, for ReferenceTrajectory,
 *           SmcBpController and QuadrotorPlant
 *   TRACE   output file: a header line of column names, then one line per communication point
 *           t_k: k, then every Real output of the trajectory, the controller and the plant as the
 *           16 hex digits of its IEEE 754 bits (no decimal formatting, so no C library differences)
 *   METHOD  the controller's `method` (1 two_smc, 2 standard_bp, 3 improved_bp; default 3)
 *   T_END   end time [s] (default 60); h = 1 ms
 *
 * The GUIDs and value references come from each modelDescription.xml (wired by name, as the
 * Rust host does). Sampling order of docs/equations.md section 6: at each t_k read the trajectory
 * and plant outputs, set them on the controller, read U1..U4 (direct feedthrough), set them on
 * the plant, then doStep(t_k, h) on all three. Every status other than fmi2OK ends the run.
 */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define PLATFORM "win64"
#define LIBEXT "dll"
typedef HMODULE lib_handle;
static lib_handle lib_open(char *path)
{
    for (char *p = path; *p; p++)
        if (*p == '/')
            *p = '\\';
    return LoadLibraryA(path);
}
static void *lib_sym(lib_handle h, const char *name) { return (void *)GetProcAddress(h, name); }
static void lib_close(lib_handle h) { FreeLibrary(h); }
static const char *lib_error(void) { return "LoadLibrary/GetProcAddress failed"; }
#else
#include <dlfcn.h>
#define PLATFORM "linux64"
#define LIBEXT "so"
typedef void *lib_handle;
static lib_handle lib_open(char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(lib_handle h, const char *name) { return dlsym(h, name); }
static void lib_close(lib_handle h) { dlclose(h); }
static const char *lib_error(void) { const char *e = dlerror(); return e ? e : "dlopen/dlsym failed"; }
#endif

/* fmi2TypesPlatform.h / fmi2FunctionTypes.h, written out (only what this host uses). */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef const char *fmi2String;
typedef int fmi2Boolean;
typedef double fmi2Real;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Integer;
typedef int fmi2Status; /* fmi2OK = 0, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending */
enum { fmi2OK = 0, fmi2CoSimulation = 1 };
typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, int, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*Component)(fmi2Component);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

#define MAX_VARS 512
#define NAME_LEN 64

typedef struct {
    char name[NAME_LEN];
    fmi2ValueReference vr;
    char causality[16];
    int is_real;
} Var;

typedef struct {
    const char *model;
    lib_handle lib;
    fmi2Component c;
    char guid[64];
    Var vars[MAX_VARS];
    int n_vars;
    fmi2ValueReference out_vr[MAX_VARS]; /* Real outputs, in declaration order */
    double out[MAX_VARS];
    int n_out;
    Instantiate instantiate;
    FreeInstance free_instance;
    SetupExperiment setup_experiment;
    Component enter_init, exit_init, terminate;
    GetReal get_real;
    SetReal set_real;
    SetInteger set_integer;
    DoStep do_step;
} Fmu;

static void die(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("paper_host: error: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(1);
}

/* The variadic fmi2CallbackLogger: the message is a printf format with its arguments. */
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category, fmi2String message, ...)
{
    va_list ap;
    (void)env;
    va_start(ap, message);
    fprintf(stderr, "[%s] %s (status %d): ", instance ? instance : "?", category ? category : "?", status);
    vfprintf(stderr, message ? message : "", ap);
    fputc('\n', stderr);
    va_end(ap);
}

static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        die("cannot open %s", path);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n)
        die("cannot read %s", path);
    buf[n] = 0;
    fclose(f);
    return buf;
}

/* The value of attribute `attr` in [start, end) into out (empty if absent). */
static void attribute(const char *start, const char *end, const char *attr, char *out, size_t cap)
{
    char key[32];
    snprintf(key, sizeof key, " %s=\"", attr);
    out[0] = 0;
    const char *p = strstr(start, key);
    if (!p || p >= end)
        return;
    p += strlen(key);
    const char *q = strchr(p, '"');
    if (!q || q >= end || (size_t)(q - p) >= cap)
        die("attribute %s too long or unterminated", attr);
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = 0;
}

static void read_model_description(Fmu *m, const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s/modelDescription.xml", dir, m->model);
    char *xml = read_file(path);
    char *root = strstr(xml, "<fmiModelDescription");
    if (!root)
        die("%s: no fmiModelDescription", path);
    attribute(root, root + strcspn(root, ">"), "guid", m->guid, sizeof m->guid);
    if (!m->guid[0])
        die("%s: no guid", path);
    for (char *p = strstr(xml, "<ScalarVariable"); p; p = strstr(p + 1, "<ScalarVariable")) {
        char *end = strstr(p, "</ScalarVariable>");
        char *open_end = p + strcspn(p, ">");
        if (!end)
            die("%s: unterminated ScalarVariable", path);
        if (m->n_vars == MAX_VARS)
            die("%s: more than %d variables", path, MAX_VARS);
        Var *v = &m->vars[m->n_vars++];
        char vr[16];
        attribute(p, open_end, "name", v->name, sizeof v->name);
        attribute(p, open_end, "valueReference", vr, sizeof vr);
        attribute(p, open_end, "causality", v->causality, sizeof v->causality);
        if (!v->name[0] || !vr[0])
            die("%s: a ScalarVariable without name or valueReference", path);
        v->vr = (fmi2ValueReference)strtoul(vr, NULL, 10);
        char *real = strstr(open_end, "<Real");
        v->is_real = real && real < end;
        if (v->is_real && strcmp(v->causality, "output") == 0) {
            m->out_vr[m->n_out++] = v->vr;
        }
    }
    free(xml);
}

static const Var *find_var(const Fmu *m, const char *name)
{
    for (int i = 0; i < m->n_vars; i++)
        if (strcmp(m->vars[i].name, name) == 0)
            return &m->vars[i];
    return NULL;
}

static void *sym(Fmu *m, const char *name)
{
    void *p = lib_sym(m->lib, name);
    if (!p)
        die("%s: no symbol %s: %s", m->model, name, lib_error());
    return p;
}

static void load(Fmu *m, const char *dir, const fmi2CallbackFunctions *cb)
{
    char path[1024];
    read_model_description(m, dir);
    snprintf(path, sizeof path, "%s/%s/binaries/%s/%s.%s", dir, m->model, PLATFORM, m->model, LIBEXT);
    m->lib = lib_open(path);
    if (!m->lib)
        die("cannot load %s: %s", path, lib_error());
    m->instantiate = (Instantiate)sym(m, "fmi2Instantiate");
    m->free_instance = (FreeInstance)sym(m, "fmi2FreeInstance");
    m->setup_experiment = (SetupExperiment)sym(m, "fmi2SetupExperiment");
    m->enter_init = (Component)sym(m, "fmi2EnterInitializationMode");
    m->exit_init = (Component)sym(m, "fmi2ExitInitializationMode");
    m->terminate = (Component)sym(m, "fmi2Terminate");
    m->get_real = (GetReal)sym(m, "fmi2GetReal");
    m->set_real = (SetReal)sym(m, "fmi2SetReal");
    m->set_integer = (SetInteger)sym(m, "fmi2SetInteger");
    m->do_step = (DoStep)sym(m, "fmi2DoStep");
    /* The FMUs have no resources; NULL is accepted (tests/c_abi_bad_input.rs). */
    m->c = m->instantiate(m->model, fmi2CoSimulation, m->guid, NULL, cb, 0, 0);
    if (!m->c)
        die("%s: fmi2Instantiate returned NULL", m->model);
}

static void check(fmi2Status s, const Fmu *m, const char *what, double t)
{
    if (s != fmi2OK)
        die("%s: %s at t = %.17g returned status %d", m->model, what, t, s);
}

/* A connection: the controller input `dst` takes the output `src_vr` of `src`. */
typedef struct {
    Fmu *src;
    int src_index; /* index into src->out */
    fmi2ValueReference dst_vr;
} Link;

static int output_index(const Fmu *m, const char *name)
{
    const Var *v = find_var(m, name);
    if (!v || strcmp(v->causality, "output") != 0 || !v->is_real)
        return -1;
    for (int i = 0; i < m->n_out; i++)
        if (m->out_vr[i] == v->vr)
            return i;
    return -1;
}

static void read_outputs(Fmu *m, double t)
{
    check(m->get_real(m->c, m->out_vr, (size_t)m->n_out, m->out), m, "fmi2GetReal(outputs)", t);
}

static void put_hex(FILE *f, double x)
{
    uint64_t u;
    char b[18];
    memcpy(&u, &x, sizeof u);
    b[0] = ' ';
    for (int i = 16; i >= 1; i--) {
        b[i] = "0123456789abcdef"[u & 15];
        u >>= 4;
    }
    b[17] = 0;
    fputs(b, f);
}

int main(int argc, char **argv)
{
    if (argc < 3 || argc > 5)
        die("usage: paper_host DIR TRACE [METHOD [T_END]]");
    const char *dir = argv[1];
    const int method = argc > 3 ? atoi(argv[3]) : 3;
    const double t_end = argc > 4 ? atof(argv[4]) : 60.0;
    const double h = 1e-3;
    const long n_steps = (long)(t_end / h + 0.5);
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};

    Fmu traj = {.model = "ReferenceTrajectory"}, ctrl = {.model = "SmcBpController"}, plant = {.model = "QuadrotorPlant"};
    Fmu *all[3] = {&traj, &ctrl, &plant};
    for (int i = 0; i < 3; i++)
        load(all[i], dir, &cb);

    /* Wire by name: every controller input comes from the trajectory or plant output of the same
     * name, except the body rates p q r, which the controller reads only with
     * rate_input = body_rates (the paper's plant reports Euler-angle rates); the plant's inputs
     * are the controller's outputs of the same name (U1..U4), except those only its options read:
     * the rotor commands w1..w4 (actuation = rotors) and the host wind (0 when unwired). */
    Link to_ctrl[MAX_VARS], to_plant[8];
    int n_ctrl = 0, n_plant = 0;
    for (int i = 0; i < ctrl.n_vars; i++) {
        const Var *v = &ctrl.vars[i];
        if (strcmp(v->causality, "input") != 0)
            continue;
        if (strcmp(v->name, "p") == 0 || strcmp(v->name, "q") == 0 || strcmp(v->name, "r") == 0)
            continue;
        int k;
        if ((k = output_index(&traj, v->name)) >= 0)
            to_ctrl[n_ctrl++] = (Link){&traj, k, v->vr};
        else if ((k = output_index(&plant, v->name)) >= 0)
            to_ctrl[n_ctrl++] = (Link){&plant, k, v->vr};
        else
            die("controller input %s has no source", v->name);
    }
    for (int i = 0; i < plant.n_vars; i++) {
        const Var *v = &plant.vars[i];
        if (strcmp(v->causality, "input") != 0)
            continue;
        static const char *const option_inputs[] = {"w1", "w2", "w3", "w4", "wind_x", "wind_y", "wind_z"};
        int option_input = 0;
        for (size_t j = 0; j < sizeof option_inputs / sizeof option_inputs[0]; j++)
            option_input |= strcmp(v->name, option_inputs[j]) == 0;
        if (option_input)
            continue;
        int k = output_index(&ctrl, v->name);
        if (k < 0 || n_plant == 8)
            die("plant input %s has no source", v->name);
        to_plant[n_plant++] = (Link){&ctrl, k, v->vr};
    }
    if (n_ctrl != 30 || n_plant != 4)
        die("expected 30 controller and 4 plant inputs, wired %d and %d", n_ctrl, n_plant);

    const Var *mv = find_var(&ctrl, "method");
    if (!mv)
        die("controller has no variable 'method'");
    check(ctrl.set_integer(ctrl.c, &mv->vr, 1, &method), &ctrl, "fmi2SetInteger(method)", 0.0);

    FILE *trace = fopen(argv[2], "wb"); /* binary: the same bytes on both platforms */
    if (!trace)
        die("cannot write %s", argv[2]);
    fputs("k", trace);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < all[i]->n_vars; j++)
            if (all[i]->vars[j].is_real && strcmp(all[i]->vars[j].causality, "output") == 0)
                fprintf(trace, " %s.%s", all[i]->model, all[i]->vars[j].name);
    fputc('\n', trace);

    double vals[MAX_VARS];
    fmi2ValueReference vrs[MAX_VARS];
    /* One exchange: trajectory and plant outputs -> controller -> U -> plant. */
#define EXCHANGE(t)                                                                          \
    do {                                                                                     \
        read_outputs(&traj, (t));                                                            \
        read_outputs(&plant, (t));                                                           \
        for (int i = 0; i < n_ctrl; i++) {                                                   \
            vrs[i] = to_ctrl[i].dst_vr;                                                      \
            vals[i] = to_ctrl[i].src->out[to_ctrl[i].src_index];                             \
        }                                                                                    \
        check(ctrl.set_real(ctrl.c, vrs, (size_t)n_ctrl, vals), &ctrl, "fmi2SetReal", (t));  \
        read_outputs(&ctrl, (t));                                                            \
        for (int i = 0; i < n_plant; i++) {                                                  \
            vrs[i] = to_plant[i].dst_vr;                                                     \
            vals[i] = to_plant[i].src->out[to_plant[i].src_index];                           \
        }                                                                                    \
        check(plant.set_real(plant.c, vrs, (size_t)n_plant, vals), &plant, "fmi2SetReal", (t)); \
    } while (0)

    for (int i = 0; i < 3; i++) {
        check(all[i]->setup_experiment(all[i]->c, 0, 0.0, 0.0, 1, t_end), all[i], "fmi2SetupExperiment", 0.0);
        check(all[i]->enter_init(all[i]->c), all[i], "fmi2EnterInitializationMode", 0.0);
    }
    EXCHANGE(0.0);
    for (int i = 0; i < 3; i++)
        check(all[i]->exit_init(all[i]->c), all[i], "fmi2ExitInitializationMode", 0.0);

    for (long k = 0; k <= n_steps; k++) {
        const double t = (double)k * h;
        EXCHANGE(t);
        fprintf(trace, "%ld", k);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < all[i]->n_out; j++)
                put_hex(trace, all[i]->out[j]);
        fputc('\n', trace);
        if (k == n_steps)
            break;
        for (int i = 0; i < 3; i++)
            check(all[i]->do_step(all[i]->c, t, h, 1), all[i], "fmi2DoStep", t);
    }
    if (fclose(trace) != 0)
        die("writing %s failed", argv[2]);

    for (int i = 0; i < 3; i++) {
        check(all[i]->terminate(all[i]->c), all[i], "fmi2Terminate", t_end);
        all[i]->free_instance(all[i]->c);
        lib_close(all[i]->lib);
    }
    printf("paper_host (%s): method %d, %ld steps of h = 1 ms to t = %g s: final x y z = %.6f %.6f %.6f m\n", PLATFORM, method,
           n_steps, t_end, plant.out[0], plant.out[1], plant.out[2]);
    return 0;
}
