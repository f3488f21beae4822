/* Tests of the cell-linked list: the neighbours it finds are exactly the brute-force ones. */
#include <math.h>

#include "sim.h"
#include "testutil.h"

/* A fixed-seed generator, the same on every machine. */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double uniform(void)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

/* Neighbour count of every particle through the grid (the way the force loop searches). */
static void grid_counts(const sph2d_grid *g, size_t n, const double *x, const double *y,
                        double r2max, long *count, double *sumd)
{
    for (size_t a = 0; a < n; a++) {
        count[a] = 0;
        sumd[a] = 0.0;
        int32_t lo[SPH2D_GRID_ROWS], hi[SPH2D_GRID_ROWS];
        int nr = sph2d_grid_near(g, x[a], y[a], lo, hi);
        for (int r = 0; r < nr; r++) {
            for (int32_t k = lo[r]; k < hi[r]; k++) {
                int32_t b = g->order[k];
                double dx = x[a] - x[b], dy = y[a] - y[b];
                if ((size_t)b != a && dx * dx + dy * dy < r2max) {
                    count[a]++;
                    sumd[a] += (double)b; /* a checksum of which neighbours */
                }
            }
        }
    }
}

static void check_against_brute_force(size_t n, const double *x, const double *y, double xmin,
                                      double xmax, double ymin, double ymax, double support)
{
    sph2d_grid g;
    assert_int_equal(sph2d_grid_init(&g, xmin, xmax, ymin, ymax, support, n), 0);
    sph2d_grid_build(&g, n, x, y);
    /* order is a permutation, sorted by cell, storage order kept inside a cell */
    char *seen = calloc(n, 1);
    for (size_t k = 0; k < n; k++) {
        assert_false(seen[g.order[k]]);
        seen[g.order[k]] = 1;
        if (k > 0) {
            int32_t c0 = g.cellof[g.order[k - 1]], c1 = g.cellof[g.order[k]];
            assert_true(c0 < c1 || (c0 == c1 && g.order[k - 1] < g.order[k]));
        }
    }
    free(seen);
    long *cg = malloc(n * sizeof *cg);
    double *sg = malloc(n * sizeof *sg);
    grid_counts(&g, n, x, y, support * support, cg, sg);
    for (size_t a = 0; a < n; a++) {
        long cb = 0;
        double sb = 0.0;
        for (size_t b = 0; b < n; b++) {
            double dx = x[a] - x[b], dy = y[a] - y[b];
            if (b != a && dx * dx + dy * dy < support * support) {
                cb++;
                sb += (double)b;
            }
        }
        if (cb != cg[a] || sb != sg[a])
            fail_msg("particle %zu at (%.17g, %.17g): grid finds %ld neighbours, brute force %ld", a,
                     x[a], y[a], cg[a], cb);
    }
    free(cg);
    free(sg);
    sph2d_grid_free(&g);
}

static void test_random_sets(void **st)
{
    (void)st;
    for (int trial = 0; trial < 5; trial++) {
        size_t n = 500 + 300 * (size_t)trial;
        double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
        double w = 1.0 + trial, hgt = 0.5 + 0.3 * trial, support = 0.05 + 0.02 * trial;
        for (size_t k = 0; k < n; k++) {
            x[k] = w * uniform();
            y[k] = hgt * uniform();
        }
        check_against_brute_force(n, x, y, 0.0, w, 0.0, hgt, support);
        free(x), free(y);
    }
}

/* Particles exactly on cell edges and on the domain's edges, and clustered in one cell. */
static void test_cell_edges(void **st)
{
    (void)st;
    const double cell = 0.1;
    size_t n = 0, cap = 2000;
    double *x = malloc(cap * sizeof *x), *y = malloc(cap * sizeof *y);
    for (int i = 0; i <= 10; i++)
        for (int j = 0; j <= 10; j++) {
            x[n] = i * cell, y[n] = j * cell, n++;             /* on the grid lines */
            x[n] = i * cell, y[n] = j * cell + 0.5 * cell, n++; /* on vertical lines */
        }
    for (int k = 0; k < 200; k++) /* a cluster in one cell */
        x[n] = 0.55 + 0.01 * uniform(), y[n] = 0.55 + 0.01 * uniform(), n++;
    for (int k = 0; k < 200; k++) /* pairs at exactly the support distance */
        x[n] = 0.3, y[n] = 0.3 + cell * (k % 2), n++;
    check_against_brute_force(n, x, y, 0.0, 1.0, 0.0, 1.0, cell);
    /* support twice the spacing: the grid's half-support cells fall on the lattice lines */
    check_against_brute_force(n, x, y, 0.0, 1.0, 0.0, 1.0, 2.0 * cell);
    /* a domain that is not a multiple of the cell */
    check_against_brute_force(n, x, y, 0.0, 1.03, 0.0, 1.07, cell);
    free(x), free(y);
}

/* Many cells, few particles: the build stays O(N + cells) and correct. */
static void test_sparse_domain(void **st)
{
    (void)st;
    size_t n = 300;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    for (size_t k = 0; k < n; k++) {
        x[k] = 10.0 * uniform();
        y[k] = 10.0 * uniform();
    }
    check_against_brute_force(n, x, y, 0.0, 10.0, 0.0, 10.0, 0.5);
    free(x), free(y);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_sets),
        cmocka_unit_test(test_cell_edges),
        cmocka_unit_test(test_sparse_domain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
