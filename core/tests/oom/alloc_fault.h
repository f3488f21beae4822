/* Allocation failure injection (`make test-oom`; docs/validation.md, "Reliability"): included
 * before every source of the core in that build (-include), it sends the core's own
 * malloc, calloc, realloc, strdup, strndup and posix_memalign through counting wrappers
 * (alloc_fault.c).
 * SPH2D_FAIL_ALLOC=N makes the N-th of them return NULL; SPH2D_COUNT_ALLOC=1 prints at exit
 * how many there were.  HDF5's, GSL's and the C library's own allocations are not counted:
 * the core's handling of a NULL is what is tested. */
#ifndef SPH2D_ALLOC_FAULT_H
#define SPH2D_ALLOC_FAULT_H

#include <stddef.h> /* only: the sources choose their feature macros before the C library's headers */

void *sph2d_fault_malloc(size_t n);
void *sph2d_fault_calloc(size_t n, size_t size);
void *sph2d_fault_realloc(void *p, size_t n);
char *sph2d_fault_strdup(const char *s);
char *sph2d_fault_strndup(const char *s, size_t n);
int sph2d_fault_posix_memalign(void **p, size_t align, size_t n);

#define malloc(n) sph2d_fault_malloc(n)
#define calloc(n, s) sph2d_fault_calloc(n, s)
#define realloc(p, n) sph2d_fault_realloc(p, n)
#define strdup(s) sph2d_fault_strdup(s)
#define strndup(s, n) sph2d_fault_strndup(s, n)
#define posix_memalign(p, a, n) sph2d_fault_posix_memalign(p, a, n)

#endif
