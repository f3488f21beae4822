/* The sph2d command line: run a case, list plugins, summarise a case or output file. */
#include <errno.h>
#include <getopt.h>
#include <glob.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "conform.h"
#include "sph2d/sph2d.h"

static volatile sig_atomic_t g_signal = 0;
static volatile int g_stop = 0;

static void on_signal(int sig)
{
    g_signal = sig;
    g_stop = 1;
}

static const char *const USAGE_MAIN =
    "usage: sph2d <command> [options]\n"
    "\n"
    "commands:\n"
    "  run CASE.h5 -o OUT.h5   run a case, writing frames and time series\n"
    "  plugins                 list the plugins found and the objects refused\n"
    "  info FILE.h5            summarise a case or output file\n"
    "  convert OLD.h5 NEW.h5   rewrite a case file of an earlier format in the current one\n"
    "  check-plugin PATH.so    run the conformance checks of a plugin object (CSV on stdout)\n"
    "\n"
    "sph2d --version | sph2d <command> --help\n"
    "\n"
    "exit codes: 0 done, 1 I/O error, 2 bad input, 3 instability, 4 a conformance check\n"
    "failed (check-plugin), 130/143 interrupted\n";

static const char *const USAGE_RUN =
    "usage: sph2d run CASE.h5 -o OUT.h5 [--threads N] [--plugin-path DIR] [--overwrite] [--quiet]\n"
    "       sph2d run --resume OUT.h5 [--threads N] [--plugin-path DIR] [--quiet]\n"
    "\n"
    "  -o, --output OUT.h5    output file (an existing one is kept unless --overwrite)\n"
    "      --resume OUT.h5    continue an interrupted or killed run from its last frame (its\n"
    "                         restart file OUT.restart.h5, written after each frame and removed\n"
    "                         when the run completes); the same final state, bit for bit\n"
    "      --no-restart       no restart file (a killed run then cannot be resumed)\n"
    "  -t, --threads N        OpenMP threads (default: OMP_NUM_THREADS or all cores)\n"
    "  -P, --plugin-path DIR  extra plugin folders, colon-separated, searched first\n"
    "      --overwrite        replace an existing output file\n"
    "  -q, --quiet            no progress on stderr\n"
    "      --max-steps N      stop after N steps (testing)\n"
    "\n"
    "exit codes: 0 done, 1 I/O error, 2 bad input, 3 instability, 130/143 interrupted\n";

static const char *const USAGE_PLUGINS =
    "usage: sph2d plugins [--plugin-path DIR] [--verbose]\n"
    "\n"
    "  -P, --plugin-path DIR  extra plugin folders, colon-separated, searched first\n"
    "  -v, --verbose          also each plugin's parameters (name, type, default, unit)\n";

static const char *const USAGE_INFO =
    "usage: sph2d info FILE.h5\n"
    "       sph2d info --parameters    the core parameters of a case file\n";

static const char *const USAGE_CONVERT =
    "usage: sph2d convert OLD.h5 NEW.h5\n"
    "\n"
    "Reads a case file of format 1, or one written without checksums, and writes it in the\n"
    "current case format (checksummed metadata and datasets, fixed-length strings), which\n"
    "`sph2d run` requires.  NEW.h5 is replaced; OLD.h5 is left as it is.\n";

static int usage_error(const char *usage, const char *fmt, const char *arg)
{
    fprintf(stderr, "sph2d: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n%s", usage);
    return 2;
}

static void print_version(void)
{
    printf("sph2d %s (plugin ABI %u.%u, case format %d)\n", SPH2D_VERSION, SPH2D_ABI_MAJOR,
           SPH2D_ABI_MINOR, SPH2D_CASE_FORMAT_VERSION);
}

/* The plugin folders of --plugin-path and $SPH2D_PLUGIN_PATH, checked before anything is
 * loaded: one that cannot be read is bad input (exit 2), not a folder silently skipped. */
static int plugin_folders_ok(const char *ppath)
{
    sph2d_error err = {0};
    if (sph2d_plugin_folders_check("--plugin-path", ppath, &err) == SPH2D_OK &&
        sph2d_plugin_folders_check("SPH2D_PLUGIN_PATH", getenv("SPH2D_PLUGIN_PATH"), &err) == SPH2D_OK)
        return 1;
    fprintf(stderr, "sph2d: %s\n", err.message);
    return 0;
}

/* ------------------------------------------------------------------ run */

typedef struct progress {
    int tty;
    double start, last;
    int last_decile;
} progress;

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void on_progress(void *user, double t, double t_end, int64_t steps)
{
    progress *pr = user;
    double now = wall(), frac = t / t_end;
    int decile = (int)(frac * 10.0 + 1e-9);
    if (pr->tty ? now - pr->last < 1.0 : decile <= pr->last_decile)
        return;
    pr->last = now;
    pr->last_decile = decile;
    double el = now - pr->start, rate = el > 0 ? (double)steps / el : 0.0;
    double eta = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
    fprintf(stderr, "%st = %.4g of %.4g s (%3.0f%%), %lld steps, %.0f steps/s, ETA %.0f s%s",
            pr->tty ? "\r" : "", t, t_end, 100.0 * frac, (long long)steps, rate, eta,
            pr->tty ? "   " : "\n");
    fflush(stderr);
}

static int cmd_run(int argc, char **argv)
{
    static const struct option opts[] = {{"output", required_argument, 0, 'o'},
                                         {"threads", required_argument, 0, 't'},
                                         {"plugin-path", required_argument, 0, 'P'},
                                         {"overwrite", no_argument, 0, 'W'},
                                         {"quiet", no_argument, 0, 'q'},
                                         {"max-steps", required_argument, 0, 'M'},
                                         {"resume", required_argument, 0, 'R'},
                                         {"no-restart", no_argument, 0, 'N'},
                                         {"help", no_argument, 0, 'h'},
                                         {"version", no_argument, 0, 'V'},
                                         {0, 0, 0, 0}};
    const char *out = NULL, *ppath = NULL, *resume = NULL;
    int threads = 0, overwrite = 0, quiet = 0, restart = 1, c;
    long long max_steps = 0;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":o:t:P:qhV", opts, NULL)) != -1) {
        char *end = NULL;
        switch (c) {
        case 'o': out = optarg; break;
        case 't':
            threads = (int)strtol(optarg, &end, 10);
            if (*end || threads < 1 || threads > 1024)
                return usage_error(USAGE_RUN, "--threads wants a whole number >= 1, not '%s'", optarg);
            break;
        case 'P': ppath = optarg; break;
        case 'R': resume = optarg; break;
        case 'N': restart = 0; break;
        case 'W': overwrite = 1; break;
        case 'q': quiet = 1; break;
        case 'M':
            max_steps = strtoll(optarg, &end, 10);
            if (*end || max_steps < 1)
                return usage_error(USAGE_RUN, "--max-steps wants a whole number >= 1, not '%s'", optarg);
            break;
        case 'h': printf("%s", USAGE_RUN); return 0;
        case 'V': print_version(); return 0;
        case ':': return usage_error(USAGE_RUN, "option %s needs a value", argv[optind - 1]);
        default: return usage_error(USAGE_RUN, "unknown option '%s'", argv[optind - 1]);
        }
    }
    if (resume && (optind != argc || out || overwrite))
        return usage_error(USAGE_RUN, "%s", "--resume OUT.h5 takes no CASE.h5, -o or --overwrite: "
                                            "the run continues from its own");
    if (!resume && optind != argc - 1)
        return usage_error(USAGE_RUN, "%s", optind >= argc ? "run needs one CASE.h5" : "run takes one CASE.h5");
    if (!resume && out == NULL)
        return usage_error(USAGE_RUN, "%s", "run needs -o OUT.h5");
    const char *case_path = resume ? NULL : argv[optind];

    sph2d_error err = {0};
    sph2d_case cs; /* sph2d_case_read initialises it; zeroed, sph2d_case_free has nothing to do */
    memset(&cs, 0, sizeof cs);
    int rc = resume ? SPH2D_OK : sph2d_case_read(case_path, &cs, &err);
    if (rc != SPH2D_OK) {
        fprintf(stderr, "sph2d: %s\n", err.message);
        return sph2d_exit_code(rc);
    }
    if (!resume && access(out, F_OK) == 0 && !overwrite) {
        fprintf(stderr, "sph2d: %s exists (use --overwrite to replace it)\n", out);
        sph2d_case_free(&cs);
        return 2;
    }
    if (!plugin_folders_ok(ppath)) {
        sph2d_case_free(&cs);
        return 2;
    }
    sph2d_registry *reg = sph2d_registry_create();
    if (reg == NULL) {
        fprintf(stderr, "sph2d: out of memory\n");
        sph2d_case_free(&cs);
        return 1;
    }
    sph2d_registry_load_search_path(reg, ppath);

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    progress pr = {isatty(STDERR_FILENO), wall(), 0.0, 0};
    sph2d_run_options ro;
    sph2d_run_options_init(&ro);
    ro.threads = threads;
    ro.overwrite = overwrite;
    ro.case_path = case_path;
    ro.stop = &g_stop;
    ro.progress = quiet ? NULL : on_progress;
    ro.progress_user = &pr;
    ro.max_steps = max_steps;
    ro.checkpoint = restart;
    rc = resume ? sph2d_resume(resume, reg, &ro, &err) : sph2d_run(&cs, reg, out, &ro, &err);
    if (resume)
        out = resume;
    if (!quiet && pr.tty)
        fprintf(stderr, "\n");
    int code = sph2d_exit_code(rc);
    /* A signal caught before the stepping began (while the case's plugins load, say) may end
     * the set-up with another failure, an interrupted system call: the signal is the cause */
    if (rc == SPH2D_ERR_INTERRUPTED || (rc != SPH2D_OK && g_signal != 0))
        code = g_signal == SIGTERM ? 143 : 130;
    if (rc != SPH2D_OK)
        fprintf(stderr, "sph2d: %s: %s\n", sph2d_status_name(rc), err.message);
    else if (!quiet)
        fprintf(stderr, "sph2d: done, %s written\n", out);
    sph2d_registry_free(reg);
    sph2d_case_free(&cs);
    return code;
}

/* ------------------------------------------------------------------ plugins */

static void print_param_spec(const sph2d_param_spec *sp)
{
    const char *type = sp->type == SPH2D_PARAM_STRING ? "string"
                       : sp->type == SPH2D_PARAM_INT  ? "int"
                                                      : "double";
    printf("      %-18s %-6s ", sp->name, type);
    if (sp->flags & SPH2D_PARAM_REQUIRED)
        printf("required  ");
    else if (sp->type == SPH2D_PARAM_STRING)
        printf("= %-7s ", sp->default_string ? sp->default_string : "");
    else
        printf("= %-7g ", sp->default_value);
    printf("[%s] %s\n", sp->unit ? sp->unit : "", sp->description ? sp->description : "");
}

static int cmd_plugins(int argc, char **argv)
{
    static const struct option opts[] = {{"plugin-path", required_argument, 0, 'P'},
                                         {"verbose", no_argument, 0, 'v'},
                                         {"help", no_argument, 0, 'h'},
                                         {"version", no_argument, 0, 'V'},
                                         {0, 0, 0, 0}};
    const char *ppath = NULL;
    int verbose = 0, c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":P:vhV", opts, NULL)) != -1) {
        switch (c) {
        case 'P': ppath = optarg; break;
        case 'v': verbose = 1; break;
        case 'h': printf("%s", USAGE_PLUGINS); return 0;
        case 'V': print_version(); return 0;
        case ':': return usage_error(USAGE_PLUGINS, "option %s needs a value", argv[optind - 1]);
        default: return usage_error(USAGE_PLUGINS, "unknown option '%s'", argv[optind - 1]);
        }
    }
    if (optind != argc)
        return usage_error(USAGE_PLUGINS, "unexpected argument '%s'", argv[optind]);
    if (!plugin_folders_ok(ppath))
        return 2;
    sph2d_registry *reg = sph2d_registry_create();
    if (reg == NULL)
        return 1;
    sph2d_registry_load_search_path(reg, ppath);
    printf("%-9s %-12s %-8s %-4s %s\n", "KIND", "ID", "VERSION", "ABI", "FILE");
    for (size_t k = 0; k < sph2d_registry_count(reg); k++) {
        const char *file = NULL;
        const sph2d_plugin_descriptor *p = sph2d_registry_get(reg, k, &file);
        printf("%-9s %-12s %-8s %u.%-2u %s\n", sph2d_kind_name((int)p->kind), p->id, p->version,
               SPH2D_ABI_MAJOR_OF(p->abi_version), SPH2D_ABI_MINOR_OF(p->abi_version), file);
        if (verbose) {
            printf("    %s\n    reference: %s\n", p->description ? p->description : "",
                   p->reference ? p->reference : "");
            for (size_t j = 0; p->params && p->params[j]; j++)
                print_param_spec(p->params[j]);
        }
    }
    size_t nref = sph2d_registry_refused_count(reg);
    if (nref > 0) {
        printf("\nrefused:\n");
        for (size_t k = 0; k < nref; k++) {
            const char *file = NULL;
            const char *why = sph2d_registry_refused(reg, k, &file);
            printf("  %s: %s\n", file, why);
        }
    }
    sph2d_registry_free(reg);
    return 0;
}

/* ------------------------------------------------------------------ info */

static void print_core_parameters(void)
{
    size_t n;
    const sph2d_core_param *t = sph2d_core_params(&n);
    printf("core parameters (attributes of /parameters):\n");
    for (size_t k = 0; k < n; k++) {
        const sph2d_param_spec *sp = &t[k].spec;
        if (t[k].choices) {
            printf("      %-18s %-6s = %-7s [%s] %s (%s)\n", sp->name, "string",
                   sp->default_string, sp->unit, sp->description, t[k].choices);
            continue;
        }
        print_param_spec(sp);
    }
}

static int cmd_info(int argc, char **argv)
{
    static const struct option opts[] = {{"parameters", no_argument, 0, 'p'},
                                         {"help", no_argument, 0, 'h'},
                                         {"version", no_argument, 0, 'V'},
                                         {0, 0, 0, 0}};
    int c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":phV", opts, NULL)) != -1) {
        switch (c) {
        case 'p': print_core_parameters(); return 0;
        case 'h': printf("%s", USAGE_INFO); return 0;
        case 'V': print_version(); return 0;
        default: return usage_error(USAGE_INFO, "unknown option '%s'", argv[optind - 1]);
        }
    }
    if (optind != argc - 1)
        return usage_error(USAGE_INFO, "%s", "info needs one FILE.h5");
    sph2d_error err = {0};
    int rc = sph2d_file_info(argv[optind], stdout, &err);
    if (rc != SPH2D_OK) {
        fprintf(stderr, "sph2d: %s\n", err.message);
        return sph2d_exit_code(rc);
    }
    return 0;
}

/* ------------------------------------------------------------------ convert */

/* What a conversion child killed while writing left: the library writes NEW beside it as
 * NEW.partial-PID-N (NEW's folder's links resolved) and renames it onto NEW once whole, so
 * NEW itself is as it was. */
static void remove_partials(const char *path, pid_t pid)
{
    char *full = realpath(path, NULL);
    if (full == NULL) {
        const char *slash = strrchr(path, '/');
        char *dir = slash ? strndup(path, (size_t)(slash - path) + (slash == path)) : strdup(".");
        char *rdir = dir ? realpath(dir, NULL) : NULL;
        const char *base = slash ? slash + 1 : path;
        size_t len = rdir ? strlen(rdir) + strlen(base) + 2 : 0;
        if (rdir && (full = malloc(len)) != NULL)
            snprintf(full, len, "%s%s%s", rdir, strcmp(rdir, "/") == 0 ? "" : "/", base);
        free(dir);
        free(rdir);
    }
    size_t len = full ? strlen(full) + 40 : 0;
    char *pattern = full ? malloc(len) : NULL;
    glob_t g;
    if (pattern) {
        snprintf(pattern, len, "%s.partial-%ld-*", full, (long)pid);
        if (glob(pattern, GLOB_NOSORT | GLOB_NOESCAPE, NULL, &g) == 0) {
            for (size_t k = 0; k < g.gl_pathc; k++) {
                struct stat st;
                if (lstat(g.gl_pathv[k], &st) == 0 && S_ISREG(st.st_mode))
                    unlink(g.gl_pathv[k]);
            }
            globfree(&g);
        }
    }
    free(pattern);
    free(full);
}

/* The conversion reads a file without checksums, which HDF5 may crash or loop on when it is
 * damaged: it runs in a child process, so that sph2d can say so (exit 2) and remove what the
 * child left of NEW.h5.  SPH2D_CONVERT_TIMEOUT (seconds, default 600) bounds it; a value
 * that is not a number > 0 is refused (exit 2), not replaced by the default: "5s" or "0"
 * meant a limit, and running 600 s instead would be another run than the one asked for. */
static int cmd_convert(int argc, char **argv)
{
    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "--help") == 0 || strcmp(argv[k], "-h") == 0) {
            printf("%s", USAGE_CONVERT);
            return 0;
        }
        if (argv[k][0] == '-' && argv[k][1] != '\0')
            return usage_error(USAGE_CONVERT, "unknown option '%s'", argv[k]);
    }
    if (argc != 3)
        return usage_error(USAGE_CONVERT, "%s", "convert needs OLD.h5 and NEW.h5");
    const char *tv = getenv("SPH2D_CONVERT_TIMEOUT");
    double limit = 600.0;
    if (tv != NULL && *tv != '\0') {
        char *end = NULL;
        limit = strtod(tv, &end);
        if (end == tv || *end != '\0' || !isfinite(limit) || !(limit > 0.0)) {
            fprintf(stderr, "sph2d: SPH2D_CONVERT_TIMEOUT in the environment takes a number of "
                            "seconds > 0 (600 when unset or empty); it is '%s'\n", tv);
            return 2;
        }
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        fprintf(stderr, "sph2d: cannot start the conversion: %s\n", strerror(errno));
        return 1;
    }
    if (pid == 0) {
        sph2d_error err = {0};
        int rc = sph2d_case_convert(argv[1], argv[2], &err);
        if (rc != SPH2D_OK)
            fprintf(stderr, "sph2d: %s\n", err.message);
        else
            fprintf(stderr, "sph2d: %s written (case format %d)\n", argv[2], SPH2D_CASE_FORMAT_VERSION);
        fflush(NULL);
        _exit(sph2d_exit_code(rc));
    }
    double start = wall();
    int status = 0;
    pid_t got;
    while ((got = waitpid(pid, &status, WNOHANG)) == 0 && wall() - start < limit)
        nanosleep(&(struct timespec){0, 10000000}, NULL);
    if (got == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        remove_partials(argv[2], pid);
        fprintf(stderr, "sph2d: %s: HDF5 did not finish reading it in %g s: the file is damaged "
                        "(build the case again)\n", argv[1], limit);
        return 2;
    }
    if (got < 0 || WIFSIGNALED(status)) {
        remove_partials(argv[2], pid);
        fprintf(stderr, "sph2d: %s: reading it crashed HDF5 (signal %d): the file is damaged "
                        "(build the case again)\n", argv[1], got < 0 ? 0 : WTERMSIG(status));
        return 2;
    }
    return WEXITSTATUS(status);
}

static int dispatch(int argc, char **argv);

/* Whether every level of the library's messages is printed (SPH2D_VERBOSE=1). */
static int g_verbose = 0;

/* SPH2D_VERBOSE: "1" every level, "0" or unset or empty warnings and errors.  Any other value
 * is refused (exit 2) rather than read as one of those: "yes" or "2" says the user wanted
 * something, and which one is not ours to guess.  0 when it is accepted. */
static int read_verbose(void)
{
    const char *v = getenv("SPH2D_VERBOSE");
    if (v == NULL || *v == '\0' || strcmp(v, "0") == 0 || strcmp(v, "1") == 0) {
        g_verbose = v != NULL && strcmp(v, "1") == 0;
        return 0;
    }
    fprintf(stderr, "sph2d: SPH2D_VERBOSE in the environment takes 1 (every message of the "
                    "plugins) or 0 (warnings and errors; also when unset or empty); it is '%s'\n", v);
    return 2;
}

/* The library's messages (the plugins' logs): warnings and errors on stderr, every level
 * with SPH2D_VERBOSE=1. */
static void print_log(void *user, int level, const char *source, const char *message)
{
    (void)user;
    if (level < SPH2D_LOG_WARN && !g_verbose)
        return;
    static const char *const names[] = {"debug", "info", "warning", "error"};
    fprintf(stderr, "sph2d: %s: %s: %s\n", source, (level >= 0 && level <= 3) ? names[level] : "log",
            message);
}

int main(int argc, char **argv)
{
    sph2d_set_log_handler(print_log, NULL);
    int code = read_verbose();
    if (code == 0)
        code = dispatch(argc, argv);
    if (code == 1 || code == 2) {
        /* After HDF5 refused a damaged file, or a write failed (a full disk), its library may
         * not shut down cleanly: HDF5 1.10 leaks internal references on some of those error
         * paths, and its exit handler then prints "infinite loop closing library" or, for a
         * file whose close failed, crashes.  Every file of ours is closed (or given up) by
         * now, so the process ends without that handler. */
        fflush(NULL);
        _exit(code);
    }
    return code;
}

static int dispatch(int argc, char **argv)
{
    if (argc < 2)
        return usage_error(USAGE_MAIN, "%s", "a command is needed");
    const char *cmd = argv[1];
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "-V") == 0) {
        print_version();
        return 0;
    }
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        printf("%s", USAGE_MAIN);
        return 0;
    }
    if (strcmp(cmd, "run") == 0)
        return cmd_run(argc - 1, argv + 1);
    if (strcmp(cmd, "plugins") == 0)
        return cmd_plugins(argc - 1, argv + 1);
    if (strcmp(cmd, "info") == 0)
        return cmd_info(argc - 1, argv + 1);
    if (strcmp(cmd, "convert") == 0)
        return cmd_convert(argc - 1, argv + 1);
    if (strcmp(cmd, "check-plugin") == 0)
        return cmd_check_plugin(argc - 1, argv + 1);
    return usage_error(USAGE_MAIN, "unknown command '%s'", cmd);
}
