/* The size checks of the structs a caller allocates (sph2d.h, "Layouts"): a caller built
 * against another sph2d.h is refused before anything is written to its struct. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "simtest.h"

/* A small water block at rest, the stock plugins, 3 steps. */
static void small_tank(sph2d_case *c)
{
    tank_spec t = {0.02, 1.3, 0.4, 0.3, 0.2, 0.1, 10.0, 1000.0, 9.81, 3, "wendland", 0.02};
    assert_int_equal(tank_build(c, &t), 0);
    st_stock_plugins(c, 10.0);
    c->params.t_end = 1.0;
}

static void test_case_init_size(void **state)
{
    (void)state;
    unsigned char buf[sizeof(sph2d_case) + 16];
    memset(buf, 0xab, sizeof buf);
    /* a caller whose sph2d_case is 8 bytes smaller or larger: refused, nothing written */
    assert_int_equal(sph2d_case_init_sized((sph2d_case *)(void *)buf, sizeof(sph2d_case) - 8),
                     SPH2D_ERR_ABI);
    assert_int_equal(sph2d_case_init_sized((sph2d_case *)(void *)buf, sizeof(sph2d_case) + 8),
                     SPH2D_ERR_ABI);
    for (size_t k = 0; k < sizeof buf; k++)
        assert_int_equal(buf[k], 0xab);
    sph2d_case c;
    assert_int_equal(sph2d_case_init(&c), SPH2D_OK);
    assert_int_equal(c.struct_size, sizeof c);
    sph2d_case_free(&c);

    sph2d_error err = {0};
    assert_int_equal(sph2d_case_read_sized(tu_path("nothing.h5"), (sph2d_case *)(void *)buf,
                                           sizeof(sph2d_case) - 8, &err),
                     SPH2D_ERR_ABI);
    assert_non_null(strstr(err.message, "sph2d_case of"));
    assert_int_equal(buf[0], 0xab);

    sph2d_params p;
    assert_int_equal(sph2d_params_defaults_sized(&p, sizeof p - 8), SPH2D_ERR_ABI);
    assert_int_equal(sph2d_params_defaults(&p), SPH2D_OK);
    assert_true(p.cfl > 0);
}

/* A case not made by sph2d_case_init (a caller that zeroed and filled its own) is refused by
 * every function that takes one. */
static void test_case_struct_size(void **state)
{
    (void)state;
    sph2d_case c;
    small_tank(&c);
    sph2d_error err = {0};
    assert_int_equal(sph2d_case_check(&c, "tank", &err), SPH2D_OK);
    c.struct_size = sizeof c - 8;
    assert_int_equal(sph2d_case_check(&c, "tank", &err), SPH2D_ERR_ABI);
    assert_non_null(strstr(err.message, "struct_size"));
    sph2d_error_clear(&err);
    sph2d_registry *r = st_stock();
    sph2d_sim *s = NULL;
    assert_int_equal(sph2d_sim_create(&c, r, &s, &err), SPH2D_ERR_ABI);
    assert_null(s);
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_case_write(tu_tmpfile("layout.h5"), &c, &err), SPH2D_ERR_ABI);
    c.struct_size = sizeof c;
    sph2d_case_free(&c);
    sph2d_registry_free(r);
}

/* The structs the simulation fills: the size the caller's header gives must be ours. */
static void test_sample_sizes(void **state)
{
    (void)state;
    sph2d_case c;
    small_tank(&c);
    sph2d_registry *r = NULL;
    sph2d_sim *s = st_start(&c, &r);
    sph2d_error err = {0};
    sph2d_diagnostics d;
    assert_int_equal(sph2d_sim_diagnostics_sized(s, &d, sizeof d - 8, &err), SPH2D_ERR_ABI);
    assert_non_null(strstr(err.message, "sph2d_diagnostics"));
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_sim_diagnostics(s, &d, &err), SPH2D_OK);
    assert_true(d.mass > 0);
    sph2d_body_sample b;
    assert_int_equal(sph2d_sim_bodies_sized(s, &b, sizeof b + 8, &err), SPH2D_ERR_ABI);
    sph2d_error_clear(&err);
    sph2d_provenance prov;
    memset(&prov, 0, sizeof prov);
    assert_int_equal(sph2d_sim_provenance_sized(s, &prov, sizeof prov - 8, &err), SPH2D_ERR_ABI);
    assert_int_equal(prov.n_plugins, 0);
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_sim_provenance(s, &prov, &err), SPH2D_OK);
    assert_int_equal(prov.n_plugins, 3);
    st_finish(s, &c, r);
}

/* sph2d_run_options: the first layout and up; a larger struct only with a zero tail. */
static void test_run_options(void **state)
{
    (void)state;
    sph2d_case c;
    small_tank(&c);
    sph2d_registry *r = st_stock();
    struct {
        sph2d_run_options o;
        unsigned char newer[16]; /* what a newer header's fields would be */
    } big;
    memset(&big, 0, sizeof big);
    sph2d_run_options_init(&big.o);
    assert_int_equal(big.o.write_output, 1);
    assert_int_equal(big.o.checkpoint, 1);
    big.o.write_output = 0;
    big.o.max_steps = 3;
    sph2d_error err = {0};
    assert_int_equal(sph2d_run_sized(&c, r, "unused.h5", &big.o, sizeof big.o, &err), SPH2D_OK);
    /* a newer caller leaving its new fields at their zero defaults: run */
    assert_int_equal(sph2d_run_sized(&c, r, "unused.h5", &big.o, sizeof big, &err), SPH2D_OK);
    /* a newer caller asking for something this library does not know: refused */
    big.newer[5] = 1;
    assert_int_equal(sph2d_run_sized(&c, r, "unused.h5", &big.o, sizeof big, &err), SPH2D_ERR_ABI);
    assert_non_null(strstr(err.message, "newer sph2d"));
    sph2d_error_clear(&err);
    /* smaller than the first layout */
    assert_int_equal(sph2d_run_sized(&c, r, "unused.h5", &big.o, SPH2D_RUN_OPTIONS_SIZE_V0 - 4, &err),
                     SPH2D_ERR_ABI);
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_resume_sized("unused.h5", r, &big.o, 8, &err), SPH2D_ERR_ABI);
    assert_int_equal(sph2d_exit_code(SPH2D_ERR_ABI), 2);
    sph2d_case_free(&c);
    sph2d_registry_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_case_init_size),
        cmocka_unit_test(test_case_struct_size),
        cmocka_unit_test(test_sample_sizes),
        cmocka_unit_test(test_run_options),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
