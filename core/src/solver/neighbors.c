/* Cell-linked list neighbour search: a counting sort of particles by cell, O(N) per build. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

int sph2d_grid_init(sph2d_grid *g, double xmin, double xmax, double ymin, double ymax,
                    double support, size_t n)
{
    memset(g, 0, sizeof *g);
    g->x0 = xmin;
    g->y0 = ymin;
    /* support / SPH2D_GRID_REACH and a hair more: two particles closer than the support are
     * then at most REACH cells apart even when rounding moves each across a cell line */
    g->cell = support / SPH2D_GRID_REACH * (1.0 + 1e-9);
    g->inv_cell = 1.0 / g->cell;
    double nx = ceil((xmax - xmin) / g->cell), ny = ceil((ymax - ymin) / g->cell);
    if (nx < 1)
        nx = 1;
    if (ny < 1)
        ny = 1;
    if (nx * ny > 1e8) /* 400 MB of cell offsets: the domain is far too large for h */
        return SPH2D_ERR_INPUT;
    g->ncx = (int)nx;
    g->ncy = (int)ny;
    size_t nc = (size_t)g->ncx * (size_t)g->ncy;
    g->start = calloc(nc + 1, sizeof *g->start);
    g->cellof = malloc((n ? n : 1) * sizeof *g->cellof);
    g->order = malloc((n ? n : 1) * sizeof *g->order);
    g->xs = calloc(n + SPH2D_SCAN_PAD, sizeof *g->xs);
    g->ys = calloc(n + SPH2D_SCAN_PAD, sizeof *g->ys);
    g->n_alloc = n;
    if (!g->start || !g->cellof || !g->order || !g->xs || !g->ys) {
        sph2d_grid_free(g);
        return SPH2D_ERR_NOMEM;
    }
    return SPH2D_OK;
}

void sph2d_grid_free(sph2d_grid *g)
{
    free(g->start);
    free(g->cellof);
    free(g->order);
    free(g->xs);
    free(g->ys);
    memset(g, 0, sizeof *g);
}

void sph2d_grid_build(sph2d_grid *g, size_t n, const double *x, const double *y)
{
    size_t nc = (size_t)g->ncx * (size_t)g->ncy;
    int32_t *start = g->start, *cellof = g->cellof;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++) {
        int cx, cy;
        sph2d_grid_cell(g, x[k], y[k], &cx, &cy);
        cellof[k] = cy * g->ncx + cx;
    }
    /* Counting sort; the scatter is serial so that the order within a cell is the
     * storage order, whatever the thread count.  Only start[lo..hi] can change: below the
     * first occupied cell of this build and the last start[] is 0, above their last one it is
     * n (unless n changed), so the cost is O(n + hi - lo), not O(cells). */
    size_t cmin = nc, cmax = 0;
    for (size_t k = 0; k < n; k++) {
        size_t c = (size_t)cellof[k];
        cmin = c < cmin ? c : cmin;
        cmax = c > cmax ? c : cmax;
    }
    if (n == 0)
        cmin = cmax = 0;
    size_t lo = 0, hi = nc;
    if (n == g->n_built) {
        lo = cmin < g->c_lo ? cmin : g->c_lo;
        hi = cmax + 1 > g->c_hi ? cmax + 1 : g->c_hi;
    }
    memset(start + lo, 0, (hi - lo + 1) * sizeof *start);
    for (size_t k = 0; k < n; k++)
        start[cellof[k] + 1]++;
    for (size_t c = lo; c < hi; c++)
        start[c + 1] += start[c];
    /* start[c] is now the first slot of cell c; fill using start as a cursor, then shift */
    for (size_t k = 0; k < n; k++)
        g->order[start[cellof[k]]++] = (int32_t)k;
    for (size_t c = hi; c > lo; c--)
        start[c] = start[c - 1];
    start[lo] = 0;
    g->c_lo = cmin;
    g->c_hi = cmax + 1;
    g->n_built = n;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++) {
        g->xs[k] = x[g->order[k]];
        g->ys[k] = y[g->order[k]];
    }
}

void sph2d_grid_sorted(sph2d_grid *g, size_t n, const double *x, const double *y)
{
    /* storage k now holds the particle that was at order[k]: the cells and their offsets are
     * unchanged, and the stable counting sort of this storage would be the identity */
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; k++) {
        g->order[k] = (int32_t)k;
        g->xs[k] = x[k];
        g->ys[k] = y[k];
    }
}
