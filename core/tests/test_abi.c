/* Tests of the plugin loader: the stock plugins load, objects built wrong are refused. */
#define _GNU_SOURCE /* dladdr */
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

#include "testutil.h"

static sph2d_registry *stock(void)
{
    sph2d_registry *r = sph2d_registry_create();
    assert_non_null(r);
    sph2d_registry_load_dir(r, tu_path("plugins"));
    return r;
}

static void test_stock_plugins_load(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    assert_int_equal(sph2d_registry_refused_count(r), 0);
    assert_int_equal(sph2d_registry_count(r), 8);
    const char *ids[][2] = {{"kernel", "cubic"},   {"kernel", "quadratic"},  {"kernel", "wendland"},
                            {"kernel", "gaussian"}, {"eos", "tait"},          {"rheology", "artificial"},
                            {"contact", "restitution"}, {"contact", "penalty"}};
    int kinds[] = {SPH2D_KIND_KERNEL, SPH2D_KIND_KERNEL, SPH2D_KIND_KERNEL,   SPH2D_KIND_KERNEL,
                   SPH2D_KIND_EOS,    SPH2D_KIND_RHEOLOGY, SPH2D_KIND_CONTACT, SPH2D_KIND_CONTACT};
    for (size_t k = 0; k < 8; k++) {
        const char *file = NULL;
        const sph2d_plugin_descriptor *p = sph2d_registry_find(r, kinds[k], ids[k][1], &file);
        assert_non_null(p);
        assert_string_equal(sph2d_kind_name((int)p->kind), ids[k][0]);
        assert_non_null(strstr(file, ".so"));
        assert_int_equal(SPH2D_ABI_MAJOR_OF(p->abi_version), SPH2D_ABI_MAJOR);
        assert_int_equal(SPH2D_ABI_MAJOR_OF(p->kind_version), SPH2D_ABI_MAJOR);
        assert_non_null(p->functions);
    }
    sph2d_registry_free(r);
}

/* Loads one fixture object and returns the refusal message (or "" when accepted). */
static void expect_refused(const char *fixture, const char *needle)
{
    sph2d_registry *r = stock();
    char rel[256];
    snprintf(rel, sizeof rel, "tests/plugins/%s.so", fixture);
    sph2d_error err = {0};
    int rc = sph2d_registry_load_file(r, tu_path(rel), &err);
    assert_int_equal(rc, SPH2D_ERR_PLUGIN);
    if (strstr(err.message, needle) == NULL)
        fail_msg("refusal of %s was '%s', expected it to mention '%s'", fixture, err.message, needle);
    assert_non_null(strstr(err.message, fixture)); /* names the file */
    assert_int_equal(sph2d_registry_refused_count(r), 1);
    const char *file = NULL;
    assert_non_null(strstr(sph2d_registry_refused(r, 0, &file), needle));
    assert_non_null(strstr(file, fixture));
    sph2d_registry_free(r);
}

static void test_no_entry_symbol(void **st)
{
    (void)st;
    expect_refused("bad_noentry", "no entry symbol sph2d_plugin_entry");
}

static void test_abi_major_mismatch(void **st)
{
    (void)st;
    expect_refused("bad_major", "built for ABI 3.0, this host speaks ABI 2.");
    expect_refused("bad_kind_version", "kernel 'kind_version': descriptor kind_version 3.0, this "
                   "host speaks ABI 2.");
}

/* An object built for ABI 1.x answers only a host of major 1: it is refused naming the version
 * it was built for (the host asks again as a 1.2, 1.1 and 1.0 host) and how to rebuild it. */
static void test_abi_1_object_refused(void **st)
{
    (void)st;
    expect_refused("old_abi_1_2", "built for plugin ABI 1.2");
    expect_refused("old_abi_1_2", "this host speaks ABI 2.0: rebuild it against plugin.h 2.0: "
                   "docs/plugin-abi.md, Changes");
}

static void test_struct_too_small(void **st)
{
    (void)st;
    expect_refused("bad_small", "descriptor struct_size");
    expect_refused("bad_small", "is smaller than ABI 2.0's");
    expect_refused("small_functions", "kernel 'small_functions': functions struct_size");
}

static void test_unknown_kind(void **st)
{
    (void)st;
    expect_refused("bad_kind", "unknown kind 9");
}

static void test_duplicate_id(void **st)
{
    (void)st;
    expect_refused("dup_wendland", "duplicate kernel id 'wendland'");
}

static void test_not_a_shared_object(void **st)
{
    (void)st;
    const char *path = tu_tmpfile("not_a_plugin.so");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("this is text, not ELF\n", f);
    fclose(f);
    sph2d_registry *r = sph2d_registry_create();
    sph2d_error err = {0};
    assert_int_equal(sph2d_registry_load_file(r, path, &err), SPH2D_ERR_PLUGIN);
    assert_non_null(strstr(err.message, "not a loadable shared object"));
    assert_non_null(strstr(err.message, "not_a_plugin.so"));
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_registry_load_file(r, "/nonexistent/x.so", &err), SPH2D_ERR_PLUGIN);
    assert_non_null(strstr(err.message, "no such file"));
    sph2d_registry_free(r);
}

static void test_two_plugins_in_one_object(void **st)
{
    (void)st;
    sph2d_registry *r = sph2d_registry_create();
    sph2d_error err = {0};
    assert_int_equal(sph2d_registry_load_file(r, tu_path("tests/plugins/good_box.so"), &err), 0);
    assert_non_null(sph2d_registry_find(r, SPH2D_KIND_KERNEL, "box", NULL));
    assert_non_null(sph2d_registry_find(r, SPH2D_KIND_KERNEL, "box2", NULL));
    /* loading the same object again is a no-op, not a duplicate */
    assert_int_equal(sph2d_registry_load_file(r, tu_path("tests/plugins/good_box.so"), &err), 0);
    assert_int_equal(sph2d_registry_count(r), 2);
    sph2d_registry_free(r);
}

static sph2d_plugin_choice choice(const char *id)
{
    sph2d_plugin_choice c = {{0}, NULL, sph2d_paramset_create()};
    snprintf(c.id, sizeof c.id, "%s", id);
    return c;
}

static void test_create_failure(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    sph2d_plugin_choice c = choice("failing");
    c.file = strdup(tu_path("tests/plugins/fail_create.so"));
    sph2d_instance *in = NULL;
    sph2d_error err = {0};
    int rc = sph2d_instance_create(r, SPH2D_KIND_KERNEL, &c, "case.h5: /plugins/kernel", &in, &err);
    assert_int_equal(rc, SPH2D_ERR_PLUGIN);
    assert_null(in);
    assert_non_null(strstr(err.message, "create() failed"));
    assert_non_null(strstr(err.message, "deliberate failure in create()"));
    assert_non_null(strstr(err.message, "case.h5: /plugins/kernel"));
    free(c.file);
    sph2d_paramset_free(c.params);
    sph2d_registry_free(r);
}

/* A plugin needing a host extension this host lacks refuses create() (plugin.h: it asks
 * host->get_extension, which gives NULL for every id in 2.0), and is not run wrong. */
static void test_required_capabilities(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    sph2d_plugin_choice c = choice("needs_host");
    c.file = strdup(tu_path("tests/plugins/needs_host.so"));
    sph2d_instance *in = NULL;
    sph2d_error err = {0};
    int rc = sph2d_instance_create(r, SPH2D_KIND_KERNEL, &c, "case.h5: /plugins/kernel", &in, &err);
    assert_int_equal(rc, SPH2D_ERR_PLUGIN);
    assert_null(in);
    if (!strstr(err.message, "create() failed (unsupported)") ||
        !strstr(err.message, "needs the host extension 'sph2d.host.example/1'"))
        fail_msg("message: %s", err.message);
    free(c.file);
    sph2d_paramset_free(c.params);
    sph2d_registry_free(r);
}

/* An extension is asked for after create() and checked: one smaller than its 2.0 layout
 * refuses the instance, naming the extension, the field and its value. */
static void test_extension_checked(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    sph2d_plugin_choice c = choice("ext_small");
    c.file = strdup(tu_path("tests/plugins/eos_ext_small.so"));
    sph2d_instance *in = NULL;
    sph2d_error err = {0};
    int rc = sph2d_instance_create(r, SPH2D_KIND_EOS, &c, "case.h5: /plugins/eos", &in, &err);
    assert_int_equal(rc, SPH2D_ERR_PLUGIN);
    assert_null(in);
    if (!strstr(err.message, "case.h5: /plugins/eos (eos 'ext_small')") ||
        !strstr(err.message, "extension 'sph2d.eos.internal_energy/1': struct_size 8 is smaller "
                             "than ABI 2.0's"))
        fail_msg("message: %s", err.message);
    free(c.file);
    sph2d_paramset_free(c.params);
    /* the stock tait gives its internal energy, checked */
    c = choice("tait");
    sph2d_paramset_set_double(c.params, "c0", 20.0);
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_EOS, &c, "w", &in, &err), SPH2D_OK);
    const sph2d_eos_internal_energy_ext *ie =
        sph2d_instance_extension(in, SPH2D_EXT_EOS_INTERNAL_ENERGY);
    assert_non_null(ie);
    assert_int_equal(ie->struct_size, sizeof(sph2d_eos_internal_energy_ext));
    assert_null(sph2d_instance_extension(in, SPH2D_EXT_RHEOLOGY_STRESS));
    assert_null(sph2d_instance_extension(in, "sph2d.no.such/1"));
    sph2d_instance_free(in);
    sph2d_paramset_free(c.params);
    sph2d_registry_free(r);
}

/* Parameter specs are checked when the object loads: size, name, default inside bounds. */
static void test_parameter_specs(void **st)
{
    (void)st;
    expect_refused("spec_badname", "invalid name 'Scale factor'");
    expect_refused("spec_badsize", "struct_size 8");
    expect_refused("spec_outside", "a default outside its own bounds (default 1, bounds [2, inf])");
}

/* An instance whose create() reads a default other than its spec's fails, naming both. */
static void test_spec_default_mismatch(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    sph2d_plugin_choice c = choice("spec_mismatch");
    c.file = strdup(tu_path("tests/plugins/spec_mismatch.so"));
    sph2d_instance *in = NULL;
    sph2d_error err = {0};
    int rc = sph2d_instance_create(r, SPH2D_KIND_KERNEL, &c, "case.h5: /plugins/kernel", &in, &err);
    assert_int_equal(rc, SPH2D_ERR_PLUGIN);
    assert_null(in);
    if (!strstr(err.message, "reads parameter 'scale' with the default 2, its spec declares 1"))
        fail_msg("message: %s", err.message);
    free(c.file);
    sph2d_paramset_free(c.params);
    sph2d_registry_free(r);
}

/* Makes an instance of kernel `id` from `file` and evaluates it at q = 0.5. */
static double kernel_at_half(sph2d_registry *r, const char *file, const char *id)
{
    sph2d_plugin_choice c = choice(id);
    c.file = strdup(tu_path(file));
    sph2d_instance *in = NULL;
    sph2d_error err = {0};
    int rc = sph2d_instance_create(r, SPH2D_KIND_KERNEL, &c, "test", &in, &err);
    if (rc != SPH2D_OK)
        fail_msg("%s: %s", id, err.message);
    const sph2d_kernel_functions *k = sph2d_instance_functions(in);
    double q = 0.5, w = NAN;
    assert_int_equal(k->evaluate(sph2d_instance_state(in), 1, &q, &w, NULL), SPH2D_OK);
    sph2d_instance_free(in);
    free(c.file);
    sph2d_paramset_free(c.params);
    return w;
}

/* A descriptor of a later minor version (a larger struct) loads and runs: minor versions
 * only append fields. */
static void test_newer_minor_version(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    const char *file = NULL;
    assert_true(kernel_at_half(r, "tests/plugins/newer_minor.so", "newer_minor") > 0.3);
    const sph2d_plugin_descriptor *p =
        sph2d_registry_find(r, SPH2D_KIND_KERNEL, "newer_minor", &file);
    assert_non_null(p);
    assert_int_equal(SPH2D_ABI_MINOR_OF(p->abi_version), 9);
    assert_int_equal(p->struct_size, sizeof(sph2d_plugin_descriptor) + 32);
    assert_int_equal(sph2d_registry_refused_count(r), 0);
    sph2d_registry_free(r);
}

/* A plugin written in C++17 against plugin.h (tests/plugins/cpp_kernel.cpp) loads, and its
 * Wendland C2 kernel agrees with the stock C one. */
static void test_cpp_plugin(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    double w_cpp = kernel_at_half(r, "tests/plugins/cpp_kernel.so", "cpp_wendland");
    double w_c = kernel_at_half(r, "plugins/kernel-wendland.so", "wendland");
    assert_true(fabs(w_cpp - w_c) < 1e-14);
    sph2d_registry_free(r);
}

typedef struct captured {
    int calls, level;
    char source[96], message[256];
} captured;

static void capture_log(void *user, int level, const char *source, const char *message)
{
    captured *c = user;
    c->calls++;
    c->level = level;
    snprintf(c->source, sizeof c->source, "%s", source);
    snprintf(c->message, sizeof c->message, "%s", message);
}

/* A plugin's log goes to the handler the caller set, and the library itself prints nothing:
 * without a handler the message is dropped, stderr untouched. */
static void test_log_handler(void **st)
{
    (void)st;
    captured c = {0};
    for (int with = 1; with >= 0; with--) {
        sph2d_set_log_handler(with ? capture_log : NULL, &c);
        fflush(stderr);
        int saved = dup(2);
        char path[] = "/tmp/sph2d-stderr-XXXXXX";
        int fd = mkstemp(path);
        assert_true(saved >= 0 && fd >= 0);
        dup2(fd, 2);
        sph2d_registry *r = stock();
        double w = kernel_at_half(r, "tests/plugins/logs.so", "logs");
        sph2d_registry_free(r);
        fflush(stderr);
        dup2(saved, 2);
        close(saved);
        off_t written = lseek(fd, 0, SEEK_END);
        close(fd);
        unlink(path);
        assert_true(w > 0.3);
        assert_int_equal(written, 0);
    }
    assert_int_equal(c.calls, 1);
    assert_int_equal(c.level, SPH2D_LOG_WARN);
    assert_string_equal(c.source, "kernel logs");
    assert_string_equal(c.message, "a warning from create()");
}

static void test_parameter_checks(void **st)
{
    (void)st;
    sph2d_registry *r = stock();
    sph2d_instance *in = NULL;
    sph2d_error err = {0};

    sph2d_plugin_choice c = choice("nope");
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_KERNEL, &c, "w", &in, &err), SPH2D_ERR_INPUT);
    assert_non_null(strstr(err.message, "w: field 'id' = \"nope\": no kernel plugin of that id"));
    assert_non_null(strstr(err.message, "wendland")); /* lists what exists */
    sph2d_paramset_free(c.params);

    c = choice("tait");
    sph2d_paramset_set_double(c.params, "c0", 20.0);
    sph2d_paramset_set_double(c.params, "zzz", 1.0);
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_EOS, &c, "w", &in, &err), SPH2D_ERR_INPUT);
    assert_non_null(strstr(err.message, "w: parameter 'zzz': not a parameter of eos 'tait'"));
    sph2d_paramset_free(c.params);

    c = choice("tait");
    sph2d_paramset_set_string(c.params, "c0", "fast");
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_EOS, &c, "w", &in, &err), SPH2D_ERR_INPUT);
    assert_non_null(strstr(err.message, "parameter 'c0' is a string, expected a number"));
    sph2d_paramset_free(c.params);

    c = choice("tait");
    sph2d_paramset_set_double(c.params, "c0", -3.0);
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_EOS, &c, "w", &in, &err), SPH2D_ERR_INPUT);
    assert_non_null(strstr(err.message, "'c0' = -3"));
    sph2d_paramset_free(c.params);

    c = choice("tait"); /* c0 is required */
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_EOS, &c, "w", &in, &err), SPH2D_ERR_INPUT);
    assert_non_null(strstr(err.message, "w: parameter 'c0': missing, a required parameter of eos 'tait'"));
    sph2d_paramset_free(c.params);

    c = choice("tait");
    sph2d_paramset_set_int(c.params, "c0", 30); /* an integer is fine for a number */
    sph2d_error_clear(&err);
    assert_int_equal(sph2d_instance_create(r, SPH2D_KIND_EOS, &c, "w", &in, &err), SPH2D_OK);
    const sph2d_paramset *eff = sph2d_instance_params(in);
    long k = sph2d_paramset_find(eff, "gamma"); /* defaults are recorded for provenance */
    assert_true(k >= 0);
    assert_true(sph2d_paramset_get_double(eff, (size_t)k) == 7.0);
    sph2d_instance_free(in);
    sph2d_paramset_free(c.params);
    sph2d_registry_free(r);
}

/* A copy of the stock wendland kernel cut to its first n bytes, as <dir>/<name>. */
static void cut_copy(const char *dir, const char *name, long n)
{
    char src[4096], dst[4096];
    snprintf(src, sizeof src, "%s", tu_path("plugins/kernel-wendland.so"));
    snprintf(dst, sizeof dst, "%s/%s", dir, name);
    FILE *in = fopen(src, "rb"), *out = fopen(dst, "wb");
    assert_non_null(in);
    assert_non_null(out);
    for (long k = 0; k < n; k++) {
        int ch = fgetc(in);
        assert_true(ch != EOF);
        fputc(ch, out);
    }
    fclose(in);
    assert_int_equal(fclose(out), 0);
}

static long file_size(const char *path)
{
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    return (long)st.st_size;
}

/* A fresh, empty folder <build>/tests/tmp/<tag>. */
static const char *fresh_dir(const char *tag)
{
    static char dir[4096];
    snprintf(dir, sizeof dir, "%s", tu_tmpfile(tag));
    char cmd[8300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir);
    assert_int_equal(system(cmd), 0);
    return dir;
}

/* A shared object cut short maps segments past the end of its file, and the first touch of
 * one was SIGBUS: eight cuts, from inside the ELF header to one byte short, are each refused
 * with their reason, from a folder and through SPH2D_PLUGIN_PATH. */
static void test_truncated_objects_refused(void **st)
{
    (void)st;
    long size = file_size(tu_path("plugins/kernel-wendland.so"));
    const long cuts[] = {10, 64, 600, 1000, 2500, size / 4, size / 2, size - 1};
    const size_t n_cuts = sizeof cuts / sizeof cuts[0];
    const char *dir = fresh_dir("cut_plugins");
    for (size_t k = 0; k < n_cuts; k++) {
        char name[64];
        snprintf(name, sizeof name, "cut_%06ld.so", cuts[k]);
        cut_copy(dir, name, cuts[k]);
    }
    for (int via_env = 0; via_env < 2; via_env++) {
        sph2d_registry *r = sph2d_registry_create();
        if (via_env) {
            setenv("SPH2D_PLUGIN_PATH", dir, 1);
            assert_int_equal(sph2d_registry_load_search_path(r, NULL), SPH2D_OK);
            unsetenv("SPH2D_PLUGIN_PATH");
        } else {
            sph2d_registry_load_dir(r, dir);
        }
        size_t found = 0;
        for (size_t j = 0; j < sph2d_registry_refused_count(r); j++) {
            const char *file = NULL, *why = sph2d_registry_refused(r, j, &file);
            if (strstr(file, "/cut_") == NULL)
                continue;
            found++;
            if (strstr(why, "not a loadable shared object: ") == NULL ||
                (strstr(why, "truncated: ") == NULL && strstr(why, "too short") == NULL))
                fail_msg("%s refused as '%s'", file, why);
        }
        assert_int_equal(found, n_cuts);
        sph2d_registry_free(r);
    }
    /* the reason says where the file ends and what it lacks */
    sph2d_registry *r = sph2d_registry_create();
    char path[4200];
    snprintf(path, sizeof path, "%s/cut_001000.so", dir);
    sph2d_error err = {0};
    assert_int_equal(sph2d_registry_load_file(r, path, &err), SPH2D_ERR_PLUGIN);
    assert_non_null(strstr(err.message, "(PT_LOAD) ends at byte"));
    assert_non_null(strstr(err.message, "the file has 1000 bytes"));
    sph2d_registry_free(r);
}

/* Only regular files are opened: a folder named like a plugin is refused with what it is. */
static void test_directory_refused(void **st)
{
    (void)st;
    const char *dir = fresh_dir("dir_plugin");
    char sub[4200];
    snprintf(sub, sizeof sub, "%s/y.so", dir);
    assert_int_equal(mkdir(sub, 0755), 0);
    sph2d_registry *r = sph2d_registry_create();
    sph2d_registry_load_dir(r, dir);
    assert_int_equal(sph2d_registry_refused_count(r), 1);
    const char *file = NULL;
    assert_string_equal(sph2d_registry_refused(r, 0, &file), "not a regular file (a directory)");
    assert_non_null(strstr(file, "/y.so"));
    sph2d_registry_free(r);
}

/* A case's /plugins/<kind>/file that is refused is named with the case file and field. */
static void test_case_file_refusal_names_the_field(void **st)
{
    (void)st;
    const char *dir = fresh_dir("case_file_plugin");
    char sub[4200];
    snprintf(sub, sizeof sub, "%s/y.so", dir);
    assert_int_equal(mkdir(sub, 0755), 0);
    sph2d_registry *r = stock();
    sph2d_plugin_choice c = choice("wendland");
    c.file = strdup(sub);
    sph2d_instance *in = NULL;
    sph2d_error err = {0};
    int rc = sph2d_instance_create(r, SPH2D_KIND_KERNEL, &c, "case.h5: /plugins/kernel", &in, &err);
    assert_int_equal(rc, SPH2D_ERR_PLUGIN);
    char want[4400];
    snprintf(want, sizeof want, "case.h5: /plugins/kernel/file = '%s': not a regular file (a directory)", sub);
    assert_string_equal(err.message, want);
    free(c.file);
    sph2d_paramset_free(c.params);
    sph2d_registry_free(r);
}

/* Objects are loaded through /proc/self/fd/N of the checked descriptor, and the dynamic
 * loader returns an object already loaded under a name without opening anything: an object
 * still loaded under an earlier registry's descriptor name (held by another reference) must
 * not be taken for the next file given that descriptor number. */
static void test_descriptor_names_not_reused(void **st)
{
    (void)st;
    sph2d_registry *r = sph2d_registry_create();
    sph2d_error err = {0};
    assert_int_equal(sph2d_registry_load_file(r, tu_path("tests/plugins/good_box.so"), &err), 0);
    void *held = dlopen(tu_path("tests/plugins/good_box.so"), RTLD_NOW | RTLD_NOLOAD);
    assert_non_null(held); /* the same file: the loaded object, one reference more */
    sph2d_registry_free(r); /* its descriptor closes, its number is free again */
    r = sph2d_registry_create();
    assert_int_equal(sph2d_registry_load_file(r, tu_path("plugins/kernel-cubic.so"), &err), 0);
    assert_int_equal(sph2d_registry_count(r), 1);
    const sph2d_plugin_descriptor *cubic = sph2d_registry_find(r, SPH2D_KIND_KERNEL, "cubic", NULL);
    assert_non_null(cubic);
    assert_null(sph2d_registry_find(r, SPH2D_KIND_KERNEL, "box", NULL));
    /* and it was still loaded through a descriptor of the checked file (another number), not
     * by its path: the dynamic loader names an object by what dlopen was given */
    Dl_info where;
    assert_int_not_equal(dladdr(cubic, &where), 0);
    if (access("/proc/self/fd", R_OK) == 0 && strncmp(where.dli_fname, "/proc/self/fd/", 14) != 0)
        fail_msg("kernel-cubic.so loaded as '%s'", where.dli_fname);
    sph2d_registry_free(r);
    dlclose(held);
}

static void test_search_path_env(void **st)
{
    (void)st;
    char both[8192];
    snprintf(both, sizeof both, "/nonexistent:%s", tu_path("tests/plugins"));
    setenv("SPH2D_PLUGIN_PATH", both, 1);
    sph2d_registry *r = sph2d_registry_create();
    /* a folder that is not there is said, not skipped; the others still load */
    assert_int_equal(sph2d_registry_load_search_path(r, tu_path("plugins")), SPH2D_ERR_INPUT);
    unsetenv("SPH2D_PLUGIN_PATH");
    const char *label = NULL;
    const char *why = sph2d_registry_refused(r, 0, &label);
    assert_string_equal(label, "SPH2D_PLUGIN_PATH");
    assert_non_null(strstr(why, "'/nonexistent' is not a folder sph2d can read"));
    assert_non_null(strstr(why, both)); /* the value, in full */
    /* extra dirs first: the stock wendland wins, the fixture copy is the duplicate */
    const char *file = NULL;
    assert_non_null(sph2d_registry_find(r, SPH2D_KIND_KERNEL, "wendland", &file));
    assert_non_null(strstr(file, "kernel-wendland.so"));
    assert_non_null(sph2d_registry_find(r, SPH2D_KIND_KERNEL, "box", NULL));
    size_t dup = 0;
    for (size_t k = 0; k < sph2d_registry_refused_count(r); k++)
        dup += strstr(sph2d_registry_refused(r, k, NULL), "duplicate kernel id 'wendland'") != NULL;
    assert_int_equal(dup, 1);
    sph2d_registry_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stock_plugins_load),  cmocka_unit_test(test_no_entry_symbol),
        cmocka_unit_test(test_abi_major_mismatch),  cmocka_unit_test(test_abi_1_object_refused),
        cmocka_unit_test(test_struct_too_small),
        cmocka_unit_test(test_unknown_kind),        cmocka_unit_test(test_duplicate_id),
        cmocka_unit_test(test_not_a_shared_object), cmocka_unit_test(test_two_plugins_in_one_object),
        cmocka_unit_test(test_create_failure),      cmocka_unit_test(test_parameter_checks),
        cmocka_unit_test(test_search_path_env),
        cmocka_unit_test(test_required_capabilities), cmocka_unit_test(test_extension_checked),
        cmocka_unit_test(test_parameter_specs),
        cmocka_unit_test(test_spec_default_mismatch), cmocka_unit_test(test_newer_minor_version),
        cmocka_unit_test(test_cpp_plugin),           cmocka_unit_test(test_log_handler),
        cmocka_unit_test(test_truncated_objects_refused), cmocka_unit_test(test_directory_refused),
        cmocka_unit_test(test_case_file_refusal_names_the_field),
        cmocka_unit_test(test_descriptor_names_not_reused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
