/* The conformance checks of `sph2d check-plugin` (check_plugin.c): one runner per plugin kind
 * (conform_kernel.c, conform_eos.c, conform_rheology.c, conform_contact.c), each writing one CSV
 * row per check through conform_row().  docs/plugin-verification.md says what each computes. */
#ifndef SPH2D_CLI_CONFORM_H
#define SPH2D_CLI_CONFORM_H

#include <stddef.h>

#include "sph2d/sph2d.h"

/* The plugin instance under test and the tally of its checks. */
typedef struct conform_ctx {
    sph2d_instance *inst;
    const char *kind; /* "kernel", "eos", "rheology", "contact" */
    const char *id;
    int quiet;        /* no human-readable line on stderr for a failed check */
    int passed, failed, na; /* rows so far: passed, failed, not applicable */
} conform_ctx;

/* A check's outcome for conform_row(). */
enum { CONFORM_FAIL = 0, CONFORM_PASS = 1, CONFORM_NA = -1 };

/* The detail of a row: at most this many bytes. */
#define CONFORM_DETAIL 512

/* Before a check starts: "check: <id> <check>" on stderr, flushed, so that a harness knows
 * which check was running when the plugin crashed or hung. */
void conform_begin(conform_ctx *c, const char *check);
/* After it: the CSV row kind,id,check,value,tolerance,passed,detail on stdout, flushed.
 * CONFORM_NA leaves value, tolerance and passed empty (it counts as neither pass nor fail). */
void conform_row(conform_ctx *c, const char *check, double value, double tolerance, int outcome,
                 const char *detail);
/* passed for value <= tolerance (a NaN value fails). */
int conform_le(double value, double tolerance);
/* The detail for a plugin call that returned `status`: "<call>() returned <name>: <message>". */
void conform_call_failed(const conform_ctx *c, int status, const char *call, char *detail);
/* The index of the first non-finite value of x[0..n), or n when all are finite. */
size_t conform_first_nonfinite(size_t n, const double *x);

/* Composite Gauss-Legendre quadrature of f over [a, b]: panels of 10 nodes (exact for
 * polynomials of degree 19 on each), their ends at a + k width (the last one shorter), so that
 * a breakpoint of f at such a point costs no accuracy.  f fills y[k] = f(x[k]) for the n nodes
 * of one panel and returns 0, or non-zero to stop (the integral is then NaN). */
typedef int (*conform_fn)(void *user, size_t n, const double *x, double *y);
double conform_integrate(conform_fn f, void *user, double a, double b, double width);

/* The runners: every check of that kind, in order. */
void conform_kernel(conform_ctx *c);
void conform_eos(conform_ctx *c);
void conform_rheology(conform_ctx *c);
void conform_contact(conform_ctx *c);

/* `sph2d check-plugin` (check_plugin.c): its exit code. */
int cmd_check_plugin(int argc, char **argv);

#endif
