/* The counting allocation wrappers of alloc_fault.h (compiled into the core of `make test-oom`
 * only).  It is built with the rest of the core, under alloc_fault.h: here the names must be
 * the C library's own, before its headers declare them. */
#undef malloc
#undef calloc
#undef realloc
#undef strdup
#undef strndup
#undef posix_memalign

#include <errno.h>
#include <execinfo.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_fault.h" /* the wrappers' declarations; included first by -include, so its
                            macros, undefined above, stay undefined */

static atomic_long g_calls;
static long g_fail_at = -1; /* the call that fails, counting from 1; -1: none */

static void report(void)
{
    if (getenv("SPH2D_COUNT_ALLOC"))
        fprintf(stderr, "sph2d-alloc-count: %ld\n", (long)atomic_load(&g_calls));
}

__attribute__((constructor)) static void fault_init(void)
{
    const char *v = getenv("SPH2D_FAIL_ALLOC");
    if (v && *v)
        g_fail_at = atol(v);
    atexit(report);
}

/* 1 when this call is the one to fail (with SPH2D_ALLOC_TRACE set, where it is called from
 * goes to stderr: `addr2line` or gdb turn the addresses into lines). */
static int fail_now(void)
{
    long k = atomic_fetch_add(&g_calls, 1) + 1;
    if (k != g_fail_at)
        return 0;
    if (getenv("SPH2D_ALLOC_TRACE")) {
        void *frames[16];
        int n = backtrace(frames, 16);
        fprintf(stderr, "sph2d-alloc-fail: allocation %ld fails here:\n", k);
        backtrace_symbols_fd(frames, n, 2);
    }
    return 1;
}

void *sph2d_fault_malloc(size_t n) { return fail_now() ? NULL : malloc(n); }
void *sph2d_fault_calloc(size_t n, size_t size) { return fail_now() ? NULL : calloc(n, size); }
void *sph2d_fault_realloc(void *p, size_t n) { return fail_now() ? NULL : realloc(p, n); }
char *sph2d_fault_strdup(const char *s) { return fail_now() ? NULL : strdup(s); }
char *sph2d_fault_strndup(const char *s, size_t n) { return fail_now() ? NULL : strndup(s, n); }
int sph2d_fault_posix_memalign(void **p, size_t align, size_t n)
{
    return fail_now() ? ENOMEM : posix_memalign(p, align, n);
}
