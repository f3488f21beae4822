/* Applying a contact law to the bodies: its call on the contacts found, the checks of its
 * answer and the corrections (impulse laws after a step, force laws in every evaluation). */
#include <math.h>
#include <string.h>

#include "bodies.h"
#include "contact.h"
#include "sim.h"

/* The law on the pairs found: the responses prefilled (velocities of the pairs, the rest
 * zero), then checked.  A failed call or a non-finite answer stops the run (exit 3). */
static int call_law(sph2d_sim *s, uint32_t stage, sph2d_error *err)
{
    sph2d_contacts *ct = &s->ct;
    for (size_t i = 0; i < ct->n; i++) {
        const sph2d_contact_pair *c = &ct->pairs[i];
        ct->out[i] = (sph2d_contact_response){SPH2D_HEADER(sph2d_contact_response), 0, 0,
                                              c->a->vx, c->a->vy, c->a->omega, c->b->vx,
                                              c->b->vy, c->b->omega, 0, 0, 0, 0, 0, 0, 0};
    }
    sph2d_contact_batch batch = {SPH2D_HEADER(sph2d_contact_batch), ct->n,
                                 sizeof(sph2d_contact_pair), sizeof(sph2d_contact_response),
                                 ct->pairs, s->time, s->dt, s->prm.dx, s->prm.gravity_x,
                                 s->prm.gravity_y, stage, 0};
    int rc = ct->law->respond(ct->state, &batch, ct->out);
    const sph2d_contact_pair *c = ct->n ? &ct->pairs[0] : NULL;
    if (rc != SPH2D_OK) {
        sph2d_error pe = {0};
        sph2d_instance_fail(s->contact, rc, "respond", &pe);
        return sph2d_error_set(err, SPH2D_ERR_UNSTABLE,
                               "contact law failed at step %lld, t = %.9g s, body %d (%s): %s",
                               (long long)s->step, s->time, (int)c->a->body,
                               s->bodies[c->a->body].def.name ? s->bodies[c->a->body].def.name
                                                             : "unnamed",
                               pe.message);
    }
    for (size_t i = 0; i < ct->n; i++) {
        const sph2d_contact_response *o = &ct->out[i];
        const double v[] = {o->vx_a, o->vy_a, o->omega_a, o->vx_b, o->vy_b, o->omega_b,
                            o->sx_a, o->sy_a, o->sx_b, o->sy_b, o->fx, o->fy, o->torque};
        for (size_t q = 0; q < sizeof v / sizeof v[0]; q++)
            if (!isfinite(v[q])) {
                int32_t a = ct->pairs[i].a->body;
                return sph2d_error_set(err, SPH2D_ERR_UNSTABLE,
                                       "contact law '%s' returned a non-finite response at step "
                                       "%lld, t = %.9g s, for body %d (%s) against %s %d",
                                       ct->id, (long long)s->step, s->time, (int)a,
                                       s->bodies[a].def.name ? s->bodies[a].def.name : "unnamed",
                                       ct->pairs[i].b->body < 0 ? "the wall" : "body",
                                       (int)ct->pairs[i].b->body);
            }
    }
    return SPH2D_OK;
}

/* A body's change, its fixed degrees of freedom left as they are. */
static void change(sph2d_rbody *b, double dvx, double dvy, double dom, double sx, double sy)
{
    int fixed = b->def.fixed;
    if (fixed & SPH2D_DOF_X)
        dvx = sx = 0.0;
    if (fixed & SPH2D_DOF_Y)
        dvy = sy = 0.0;
    if (fixed & SPH2D_DOF_ROTATION)
        dom = 0.0;
    /* the saved velocity too: Verlet's leapfrog from n-1 must not undo the impulse */
    b->vx += dvx, b->svx += dvx, b->cjx += dvx * b->def.mass;
    b->vy += dvy, b->svy += dvy, b->cjy += dvy * b->def.mass;
    b->omega += dom, b->somega += dom, b->cjt += dom * b->def.inertia;
    b->gx += sx, b->gy += sy;
}

static void clear_contact_loads(sph2d_sim *s)
{
    for (size_t k = 0; k < s->n_bodies; k++) {
        sph2d_rbody *b = &s->bodies[k];
        b->cfx = b->cfy = b->ctorque = 0.0;
        b->cjx = b->cjy = b->cjt = 0.0;
        b->n_contacts = 0;
    }
}

/* When the case's law has this mode: the contacts found and the law's answers to them
 * (*any = 0 when there is none to apply). */
static int find_and_respond(sph2d_sim *s, uint32_t mode, uint32_t stage, int *any,
                            sph2d_error *err)
{
    sph2d_contacts *ct = &s->ct;
    *any = 0;
    if (ct->law == NULL || ct->law->mode != mode)
        return SPH2D_OK;
    clear_contact_loads(s);
    int rc = sph2d_contacts_detect(s, err);
    if (rc != SPH2D_OK || ct->n == 0)
        return rc;
    *any = 1;
    return call_law(s, stage, err);
}

/* The free bodies' mechanical energy, sum M V^2/2 + I omega^2/2 - M g.G [J m^-1]. */
static double bodies_energy(const sph2d_sim *s)
{
    double e = 0.0;
    for (size_t k = 0; k < s->n_bodies; k++) {
        const sph2d_rbody *b = &s->bodies[k];
        const sph2d_body *d = &b->def;
        if (d->motion != SPH2D_BODY_FREE)
            continue;
        e += 0.5 * d->mass * (b->vx * b->vx + b->vy * b->vy) + 0.5 * d->inertia * b->omega * b->omega -
             d->mass * (s->prm.gravity_x * b->gx + s->prm.gravity_y * b->gy);
    }
    return e;
}

int sph2d_contacts_impulse(sph2d_sim *s, sph2d_error *err)
{
    sph2d_contacts *ct = &s->ct;
    int any, rc = find_and_respond(s, SPH2D_CONTACT_IMPULSE, 0, &any, err);
    if (rc != SPH2D_OK || !any)
        return rc;
    const double e0 = bodies_energy(s); /* what the corrections take, for the bookkeeping */
    const int shifts = (ct->law->flags & SPH2D_CONTACT_SHIFTS) != 0;
    int moved = 0;
    for (size_t i = 0; i < ct->n; i++) {
        const sph2d_contact_pair *c = &ct->pairs[i];
        const sph2d_contact_response *o = &ct->out[i];
        if (!o->active)
            continue;
        const sph2d_contact_side *sd[2] = {c->a, c->b};
        const double v[2][5] = {{o->vx_a, o->vy_a, o->omega_a, o->sx_a, o->sy_a},
                                {o->vx_b, o->vy_b, o->omega_b, o->sx_b, o->sy_b}};
        for (int q = 0; q < 2; q++) {
            if (!sd[q]->movable)
                continue;
            sph2d_rbody *b = &s->bodies[sd[q]->body];
            change(b, v[q][0] - sd[q]->vx, v[q][1] - sd[q]->vy, v[q][2] - sd[q]->omega,
                   shifts ? v[q][3] : 0.0, shifts ? v[q][4] : 0.0);
            b->n_contacts++;
            moved = 1;
        }
    }
    /* the impulses as the mean contact force over the step, for the output */
    for (size_t k = 0; k < s->n_bodies; k++) {
        sph2d_rbody *b = &s->bodies[k];
        b->cfx = b->cjx / s->dt, b->cfy = b->cjy / s->dt, b->ctorque = b->cjt / s->dt;
    }
    s->e_contact += e0 - bodies_energy(s);
    if (moved)
        sph2d_bodies_place(s);
    return SPH2D_OK;
}

int sph2d_contacts_force(sph2d_sim *s, uint32_t stage, sph2d_error *err)
{
    sph2d_contacts *ct = &s->ct;
    s->contact_power = 0.0;
    int any, rc = find_and_respond(s, SPH2D_CONTACT_FORCE, stage, &any, err);
    if (rc != SPH2D_OK || !any)
        return rc;
    for (size_t i = 0; i < ct->n; i++) {
        const sph2d_contact_pair *c = &ct->pairs[i];
        const sph2d_contact_response *o = &ct->out[i];
        if (!o->active)
            continue;
        const sph2d_contact_side *sd[2] = {c->a, c->b};
        for (int q = 0; q < 2; q++) {
            if (!sd[q]->movable)
                continue;
            sph2d_rbody *b = &s->bodies[sd[q]->body];
            double sg = q == 0 ? 1.0 : -1.0, fx = sg * o->fx, fy = sg * o->fy;
            b->cfx += fx;
            b->cfy += fy;
            /* M = (p - G) x F + the law's couple */
            b->ctorque += (c->px - b->gx) * fy - (c->py - b->gy) * fx + sg * o->torque;
            b->n_contacts++;
        }
        /* its power on the two sides: F . (u_a(p) - u_b(p)) + C (omega_a - omega_b) */
        double uax, uay, ubx, uby;
        sph2d_contact_point_velocity(c->a, c->px, c->py, &uax, &uay);
        sph2d_contact_point_velocity(c->b, c->px, c->py, &ubx, &uby);
        s->contact_power += o->fx * (uax - ubx) + o->fy * (uay - uby) +
                            o->torque * (c->a->omega - c->b->omega);
    }
    return SPH2D_OK;
}
