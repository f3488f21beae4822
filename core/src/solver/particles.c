/* The particle arrays (struct of arrays) and their reordering by cell. */
#include <stdlib.h>
#include <string.h>

#include "sim.h"

#define DOUBLE_FIELDS SPH2D_PARTICLE_DOUBLES
#define NORMAL_FIELDS SPH2D_PARTICLE_NORMALS

int sph2d_particles_alloc(sph2d_particles *pa, size_t n)
{
    memset(pa, 0, sizeof *pa);
    pa->n = n;
    int bad = 0;
#define ALLOC(f) bad |= (pa->f = calloc(n, sizeof *pa->f)) == NULL;
    DOUBLE_FIELDS(ALLOC)
    ALLOC(id) ALLOC(body) ALLOC(kind)
#undef ALLOC
    if (bad) {
        sph2d_particles_free(pa);
        return SPH2D_ERR_NOMEM;
    }
    return SPH2D_OK;
}

int sph2d_particles_alloc_normals(sph2d_particles *pa)
{
    int bad = 0;
#define ALLOC(f) bad |= (pa->f = calloc(pa->n ? pa->n : 1, sizeof *pa->f)) == NULL;
    NORMAL_FIELDS(ALLOC)
#undef ALLOC
    return bad ? SPH2D_ERR_NOMEM : SPH2D_OK; /* freed with the rest */
}

void sph2d_particles_free(sph2d_particles *pa)
{
#define FREE(f) free(pa->f);
    DOUBLE_FIELDS(FREE)
    NORMAL_FIELDS(FREE)
    FREE(id) FREE(body) FREE(kind)
#undef FREE
    memset(pa, 0, sizeof *pa);
}

/* One array into the spare buffer, new[k] = old[order[k]], which then becomes the array:
 * the old array is the next spare (n doubles, like every array here). */
static void permute_double(double **a, const int32_t *order, double **spare, size_t n)
{
    double *src = *a, *dst = *spare;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++)
        dst[k] = src[order[k]];
    *a = dst;
    *spare = src;
}

void sph2d_particles_permute(sph2d_particles *pa, const int32_t *order, double **spare)
{
    size_t n = pa->n;
#define PERM(f) permute_double(&pa->f, order, spare, n);
    DOUBLE_FIELDS(PERM)
    if (pa->nx != NULL) {
        NORMAL_FIELDS(PERM)
    }
#undef PERM
    double *scratch = *spare;
    /* the integer arrays fit in the same scratch (8 bytes per particle) */
    int32_t *i32 = (int32_t *)scratch;
    for (size_t k = 0; k < n; k++)
        i32[k] = pa->id[order[k]];
    memcpy(pa->id, i32, n * sizeof *i32);
    for (size_t k = 0; k < n; k++)
        i32[k] = pa->body[order[k]];
    memcpy(pa->body, i32, n * sizeof *i32);
    uint8_t *u8 = (uint8_t *)scratch;
    for (size_t k = 0; k < n; k++)
        u8[k] = pa->kind[order[k]];
    memcpy(pa->kind, u8, n);
}
