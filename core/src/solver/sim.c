/* A simulation: set-up from a case, the step, state access, diagnostics and provenance. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include "bodies.h"
#include "contact.h"
#include "layout.h"
#include "sim.h"

static int copy_doubles(double **dst, const double *src, size_t n)
{
    *dst = NULL;
    if (src == NULL || n == 0)
        return SPH2D_OK;
    *dst = malloc(n * sizeof **dst);
    if (*dst == NULL)
        return SPH2D_ERR_NOMEM;
    memcpy(*dst, src, n * sizeof **dst);
    return SPH2D_OK;
}

static int copy_names(char ***dst, char *const *src, size_t n)
{
    *dst = NULL;
    if (n == 0)
        return SPH2D_OK;
    *dst = calloc(n, sizeof **dst);
    if (*dst == NULL)
        return SPH2D_ERR_NOMEM;
    for (size_t k = 0; k < n; k++) {
        (*dst)[k] = strdup(src && src[k] ? src[k] : "");
        if ((*dst)[k] == NULL)
            return SPH2D_ERR_NOMEM;
    }
    return SPH2D_OK;
}

static void free_names(char **v, size_t n)
{
    for (size_t k = 0; v && k < n; k++)
        free(v[k]);
    free(v);
}

static int copy_probes(sph2d_probes *d, const sph2d_probes *p)
{
    memset(d, 0, sizeof *d);
    d->n_pressure = p->n_pressure;
    d->n_height = p->n_height;
    int rc = copy_doubles(&d->px, p->px, p->n_pressure);
    rc |= copy_doubles(&d->py, p->py, p->n_pressure);
    rc |= copy_names(&d->pname, p->pname, p->n_pressure);
    rc |= copy_doubles(&d->psupport, p->psupport, p->n_pressure);
    if (p->pbody != NULL && p->n_pressure > 0) {
        d->pbody = malloc(p->n_pressure * sizeof *d->pbody);
        if (d->pbody != NULL)
            memcpy(d->pbody, p->pbody, p->n_pressure * sizeof *d->pbody);
        rc |= d->pbody == NULL;
    }
    rc |= copy_doubles(&d->hx, p->hx, p->n_height);
    rc |= copy_doubles(&d->hy0, p->hy0, p->n_height);
    rc |= copy_doubles(&d->hy1, p->hy1, p->n_height);
    rc |= copy_names(&d->hname, p->hname, p->n_height);
    return rc ? SPH2D_ERR_NOMEM : SPH2D_OK;
}

static void free_probes(sph2d_probes *p)
{
    free(p->px), free(p->py), free(p->psupport), free(p->pbody), free(p->hx), free(p->hy0);
    free(p->hy1);
    free_names(p->pname, p->n_pressure);
    free_names(p->hname, p->n_height);
    memset(p, 0, sizeof *p);
}

/* Per-thread neighbour buffers for at least the current thread count. */
static int ensure_buffers(sph2d_sim *s)
{
    int want = omp_get_max_threads();
    if (want <= s->nthreads)
        return SPH2D_OK;
    /* on cache lines of their own (sph2d_block_buf is 64-byte aligned) */
    void *mem = NULL;
    if (posix_memalign(&mem, 64, (size_t)want * sizeof(sph2d_block_buf)) != 0)
        return SPH2D_ERR_NOMEM;
    sph2d_block_buf *b = mem;
    memset(b, 0, (size_t)want * sizeof *b);
    if (s->nthreads > 0)
        memcpy(b, s->bufs, (size_t)s->nthreads * sizeof *b);
    free(s->bufs);
    s->bufs = b;
    for (int t = s->nthreads; t < want; t++)
        if (sph2d_block_buf_reserve(&b[t], 128) != SPH2D_OK) {
            s->nthreads = t;
            return SPH2D_ERR_NOMEM;
        }
    s->nthreads = want;
    return SPH2D_OK;
}

void sph2d_sim_free(sph2d_sim *s)
{
    if (s == NULL)
        return;
    sph2d_particles_free(&s->pa);
    sph2d_grid_free(&s->grid);
    sph2d_kernel_table_free(&s->kt);
    sph2d_instance_free(s->kernel);
    sph2d_instance_free(s->eos);
    sph2d_instance_free(s->rheology);
    sph2d_instance_free(s->contact);
    for (int t = 0; t < s->nthreads; t++)
        sph2d_block_buf_free(&s->bufs[t]);
    free(s->bufs);
    free(s->scratch);
    free(s->pr);
    free(s->vol);
    free(s->ks);
    free(s->grx);
    free(s->gry);
    sph2d_contacts_free(s);
    sph2d_bodies_free(s);
    free_probes(&s->probes);
    free(s);
}

static int create_instances(sph2d_sim *s, const sph2d_case *c, sph2d_registry *r, sph2d_error *err)
{
    const char *src = c->source ? c->source : "case";
    char where[4200];
    struct {
        int kind;
        const sph2d_plugin_choice *choice;
        sph2d_instance **slot;
        int required;
    } want[] = {{SPH2D_KIND_KERNEL, &c->kernel, &s->kernel, 1},
                {SPH2D_KIND_EOS, &c->eos, &s->eos, 1},
                {SPH2D_KIND_RHEOLOGY, &c->rheology, &s->rheology, 1},
                {SPH2D_KIND_CONTACT, &c->contact, &s->contact, 0}};
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        snprintf(where, sizeof where, "%s: /plugins/%s", src, sph2d_kind_name(want[k].kind));
        if (want[k].choice->id[0] == '\0') {
            if (want[k].required)
                return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: no plugin id", where);
            continue;
        }
        int rc = sph2d_instance_create(r, want[k].kind, want[k].choice, where, want[k].slot, err);
        if (rc != SPH2D_OK)
            return rc;
    }
    s->eos_d = sph2d_instance_functions(s->eos);
    s->eos_ie = sph2d_instance_extension(s->eos, SPH2D_EXT_EOS_INTERNAL_ENERGY);
    s->rheo_d = sph2d_instance_functions(s->rheology);
    return SPH2D_OK;
}

int sph2d_sim_create(const sph2d_case *c, sph2d_registry *r, sph2d_sim **out, sph2d_error *err)
{
    *out = NULL;
    const char *src = c->source ? c->source : "case";
    int rc = sph2d_case_check(c, src, err);
    if (rc != SPH2D_OK)
        return rc;
    sph2d_sim *s = calloc(1, sizeof *s);
    if (s == NULL)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory");
    s->prm = c->params;
    /* first: an environment the run cannot honour is refused before any plugin's create() */
    if ((rc = sph2d_pair_loop_select(&s->pair_loop, err)) != SPH2D_OK)
        goto fail;
    if ((rc = create_instances(s, c, r, err)) != SPH2D_OK)
        goto fail;
    rc = s->eos_d->reference(sph2d_instance_state(s->eos), &s->rho0, &s->c0);
    if (rc != SPH2D_OK) {
        rc = sph2d_instance_fail(s->eos, rc, "reference", err);
        goto fail;
    }
    if ((rc = sph2d_params_plausible(s, src, err)) != SPH2D_OK)
        goto fail;
    if ((rc = sph2d_kernel_table_build(&s->kt, s->kernel, s->prm.h, err)) != SPH2D_OK)
        goto fail;
    s->caps = (sph2d_rheology_caps){SPH2D_HEADER(sph2d_rheology_caps), 0, 0, 0.0};
    rc = s->rheo_d->query(sph2d_instance_state(s->rheology), &s->caps);
    if (rc != SPH2D_OK) {
        rc = sph2d_instance_fail(s->rheology, rc, "query", err);
        goto fail;
    }
    const char *rheo_id = sph2d_instance_descriptor(s->rheology)->id;
    if (sph2d_instance_extension(s->rheology, SPH2D_EXT_RHEOLOGY_STRESS) != NULL) {
        rc = sph2d_error_set(err, SPH2D_ERR_UNSUPPORTED,
                             "%s: /plugins/rheology '%s' offers " SPH2D_EXT_RHEOLOGY_STRESS
                             " (the per-particle stress path: velocity gradient, deviatoric "
                             "stress), which this host (sph2d %s) does not run yet",
                             src, rheo_id, SPH2D_VERSION);
        goto fail;
    }
    if (s->rheo_d->pair_terms == NULL) { /* a law must give one of the two (plugin.h) */
        rc = sph2d_error_set(err, SPH2D_ERR_PLUGIN,
                             "%s: /plugins/rheology '%s': its functions' pair_terms is NULL and "
                             "it offers no " SPH2D_EXT_RHEOLOGY_STRESS " extension: it gives "
                             "no stress at all", src, rheo_id);
        goto fail;
    }
    if (s->prm.hydrostatic_init && !(s->prm.gravity_y < 0.0)) {
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT,
                             "%s: /parameters/hydrostatic_init, gravity_y = 1, %g: a hydrostatic start "
                             "needs gravity_y < 0",
                             src, s->prm.gravity_y);
        goto fail;
    }

    const size_t n = c->n;
    s->scratch = malloc(n * sizeof(double));
    s->pr = malloc(n * sizeof(double));
    s->vol = malloc(n * sizeof(double));
    s->ks = calloc(n + SPH2D_SCAN_PAD, 1);
    const int antuono = s->prm.delta_sph_variant == SPH2D_DELTA_ANTUONO;
    if (antuono) {
        s->grx = malloc(n * sizeof(double));
        s->gry = malloc(n * sizeof(double));
    }
    if (sph2d_particles_alloc(&s->pa, n) != SPH2D_OK || !s->scratch || !s->pr || !s->vol || !s->ks ||
        (antuono && (!s->grx || !s->gry))) {
        rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory for %zu particles", n);
        goto fail;
    }
    sph2d_particles *pa = &s->pa;
    for (size_t k = 0; k < n; k++) {
        pa->x[k] = pa->x0[k] = c->x[k];
        pa->y[k] = pa->y0[k] = c->y[k];
        pa->vx[k] = c->vx[k];
        pa->vy[k] = c->vy[k];
        pa->rho[k] = c->rho[k];
        pa->mass[k] = c->mass[k];
        pa->kind[k] = c->kind[k];
        pa->body[k] = c->body ? c->body[k] : -1;
        pa->id[k] = (int32_t)k;
        s->n_fluid += c->kind[k] == SPH2D_FLUID;
    }
    if (c->nx != NULL && c->ny != NULL) {
        if (sph2d_particles_alloc_normals(pa) != SPH2D_OK) {
            rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory for %zu particles", n);
            goto fail;
        }
        for (size_t k = 0; k < n; k++) {
            pa->nx[k] = pa->nx0[k] = c->nx[k];
            pa->ny[k] = pa->ny0[k] = c->ny[k];
        }
    }
    rc = sph2d_grid_init(&s->grid, s->prm.domain_xmin, s->prm.domain_xmax, s->prm.domain_ymin,
                         s->prm.domain_ymax, s->kt.support, n);
    if (rc != SPH2D_OK) {
        rc = sph2d_error_set(err, rc,
                             "%s: /parameters/h = %.17g m: the domain /parameters/domain_xmin, "
                             "domain_xmax, domain_ymin, domain_ymax = %.17g, %.17g, %.17g, %.17g m "
                             "holds too many cells of side %g m (half the kernel support)",
                             src, s->prm.h, s->prm.domain_xmin, s->prm.domain_xmax,
                             s->prm.domain_ymin, s->prm.domain_ymax, s->kt.support / SPH2D_GRID_REACH);
        goto fail;
    }
    if (ensure_buffers(s) != SPH2D_OK || copy_probes(&s->probes, &c->probes) != SPH2D_OK) {
        rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory");
        goto fail;
    }
    if (s->prm.hydrostatic_init && (rc = sph2d_hydrostatic_init(s, err)) != SPH2D_OK) {
        if (rc != SPH2D_ERR_NOMEM) /* the EOS cannot hold the column: the input's fault */
            rc = sph2d_hydrostatic_refused(s, src, err);
        goto fail;
    }
    if ((rc = sph2d_bodies_init(s, c, err)) != SPH2D_OK)
        goto fail;
    if ((rc = sph2d_contacts_init(s, err)) != SPH2D_OK) /* the particles in the case's order */
        goto fail;
    if ((rc = sph2d_eos_update(s, err)) != SPH2D_OK)
        goto fail;
    if ((rc = sph2d_start_plausible(s, c->source ? c->source : "case", err)) != SPH2D_OK)
        goto fail;
    *out = s;
    return SPH2D_OK;
fail:
    sph2d_sim_free(s);
    return rc;
}

int sph2d_sim_step(sph2d_sim *s, sph2d_error *err)
{
    if (ensure_buffers(s) != SPH2D_OK)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory");
    return sph2d_integrate_step(s, err);
}

double sph2d_sim_time(const sph2d_sim *s) { return s->time; }
int64_t sph2d_sim_steps(const sph2d_sim *s) { return s->step; }
double sph2d_sim_dt(const sph2d_sim *s) { return s->dt; }
size_t sph2d_sim_count(const sph2d_sim *s) { return s->pa.n; }

void sph2d_sim_get_state(const sph2d_sim *s, double *x, double *y, double *vx, double *vy,
                         double *rho, double *p, uint8_t *kind)
{
    const sph2d_particles *pa = &s->pa;
    for (size_t k = 0; k < pa->n; k++) {
        size_t i = (size_t)pa->id[k]; /* back to the case's order */
        if (x) x[i] = pa->x[k];
        if (y) y[i] = pa->y[k];
        if (vx) vx[i] = pa->vx[k];
        if (vy) vy[i] = pa->vy[k];
        if (rho) rho[i] = pa->rho[k];
        if (p) p[i] = pa->p[k];
        if (kind) kind[i] = pa->kind[k];
    }
}

/* e(rho) = integral_rho0^rho p/r^2 dr by 8-point Gauss-Legendre per particle, for EOS
 * plugins without the internal energy extension; batched through pressure(). */
static int internal_energy_numeric(sph2d_sim *s, double *e)
{
    const size_t n = s->pa.n, order = 8;
    gsl_error_handler_t *old = gsl_set_error_handler_off(); /* never abort inside GSL */
    gsl_integration_glfixed_table *tab = gsl_integration_glfixed_table_alloc(order);
    gsl_set_error_handler(old);
    double *r = malloc(n * order * sizeof *r), *p = malloc(n * order * sizeof *p);
    double *wt = malloc(n * order * sizeof *wt);
    int rc = SPH2D_ERR_NOMEM;
    if (tab && r && p && wt) {
        for (size_t k = 0; k < n; k++)
            for (size_t i = 0; i < order; i++)
                gsl_integration_glfixed_point(s->rho0, s->pa.rho[k], i, &r[k * order + i],
                                              &wt[k * order + i], tab);
        const sph2d_eos_block blk = sph2d_eos_block_of(n * order, r);
        rc = s->eos_d->pressure(sph2d_instance_state(s->eos), &blk, p, NULL);
        for (size_t k = 0; rc == SPH2D_OK && k < n; k++) {
            double acc = 0.0;
            for (size_t i = 0; i < order; i++)
                acc += wt[k * order + i] * p[k * order + i] / (r[k * order + i] * r[k * order + i]);
            e[k] = acc;
        }
    }
    if (tab)
        gsl_integration_glfixed_table_free(tab);
    free(r), free(p), free(wt);
    return rc;
}

int sph2d_sim_diagnostics_sized(sph2d_sim *s, sph2d_diagnostics *d, size_t size, sph2d_error *err)
{
    if (size != sizeof *d)
        return sph2d_layout_exact("sph2d_diagnostics", size, sizeof *d, err);
    const sph2d_particles *pa = &s->pa;
    double *e = s->scratch;
    const sph2d_eos_block blk = sph2d_eos_block_of(pa->n, pa->rho);
    int rc = s->eos_ie ? s->eos_ie->internal_energy(sph2d_instance_state(s->eos), &blk, e)
                       : internal_energy_numeric(s, e);
    if (rc == SPH2D_ERR_NOMEM)
        return sph2d_error_set(err, rc, "diagnostics: out of memory");
    if (rc != SPH2D_OK)
        return sph2d_instance_fail(s->eos, rc, "internal_energy", err);
    memset(d, 0, sizeof *d);
    d->time = s->time;
    d->step = s->step;
    d->dt = s->dt;
    d->edis = s->prm.energy_work ? s->e_visc : NAN;
    d->econtact = s->e_contact;
    /* serial sums in storage order: the same result whatever the thread count */
    for (size_t k = 0; k < pa->n; k++) {
        if (pa->kind[k] != SPH2D_FLUID)
            continue;
        double m = pa->mass[k], v2 = pa->vx[k] * pa->vx[k] + pa->vy[k] * pa->vy[k];
        d->ekin += 0.5 * m * v2;
        d->px += m * pa->vx[k];
        d->py += m * pa->vy[k];
        d->epot -= m * (s->prm.gravity_x * pa->x[k] + s->prm.gravity_y * pa->y[k]);
        d->eint += m * e[k];
        d->mass += m;
        d->vmax = sqrt(v2) > d->vmax ? sqrt(v2) : d->vmax;
    }
    return SPH2D_OK;
}

int sph2d_sample_needs_fields(const sph2d_sim *s)
{
    int need = s->probes.n_pressure + s->probes.n_height > 0;
    for (size_t k = 0; k < s->n_bodies && !need; k++)
        need = s->bodies[k].def.n_outline > 0;
    return need;
}

int sph2d_sim_bodies_sized(sph2d_sim *s, sph2d_body_sample *out, size_t size, sph2d_error *err)
{
    if (size != sizeof *out)
        return sph2d_layout_exact("sph2d_body_sample", size, sizeof *out, err);
    int rc = SPH2D_OK;
    for (size_t k = 0; k < s->n_bodies; k++)
        if (s->bodies[k].def.n_outline > 0) { /* an outline reads the pressure field */
            rc = sph2d_sample_fields(s, err);
            break;
        }
    if (rc == SPH2D_OK)
        sph2d_bodies_fill(s, out);
    return rc;
}

void sph2d_bodies_fill(const sph2d_sim *s, sph2d_body_sample *out)
{
    for (size_t k = 0; k < s->n_bodies; k++) {
        const sph2d_rbody *b = &s->bodies[k];
        sph2d_body_sample *o = &out[k];
        o->x = b->gx, o->y = b->gy, o->angle = b->theta;
        o->vx = b->vx, o->vy = b->vy, o->omega = b->omega;
        o->fx = b->fx, o->fy = b->fy, o->torque = b->torque;
        o->fx_c = b->cfx, o->fy_c = b->cfy, o->torque_c = b->ctorque;
        o->contacts = (double)b->n_contacts;
        sph2d_bodies_surface(s, k, &o->fx_p, &o->fy_p, &o->torque_p);
    }
}

int sph2d_sim_provenance_sized(const sph2d_sim *s, sph2d_provenance *prov, size_t size, sph2d_error *err)
{
    if (size != sizeof *prov)
        return sph2d_layout_exact("sph2d_provenance", size, sizeof *prov, err);
    prov->n_plugins = 0;
    const sph2d_instance *all[] = {s->kernel, s->eos, s->rheology, s->contact};
    for (size_t k = 0; k < 4; k++) {
        if (all[k] == NULL)
            continue;
        const sph2d_plugin_descriptor *info = sph2d_instance_descriptor(all[k]);
        sph2d_provenance_plugin *pp = &prov->plugins[prov->n_plugins++];
        pp->kind = sph2d_kind_name((int)info->kind);
        pp->id = info->id;
        pp->version = info->version;
        pp->file = sph2d_instance_file(all[k]);
        pp->params = sph2d_instance_params(all[k]);
    }
    return SPH2D_OK;
}
