/* Solid-solid contact inside a simulation: finding the contacts and applying a contact law.
 * Internal; the law's side of it is the contact part of plugin.h. */
#ifndef SPH2D_CONTACT_H
#define SPH2D_CONTACT_H

#include <stddef.h>
#include <stdint.h>

#include "sph2d/plugin.h"
#include "sph2d/sph2d.h"

struct sph2d_sim;

/* The fixed walls' particles (boundary particles of no body: they never move), binned once
 * into square cells, and each body's particles in its own frame. */
typedef struct sph2d_contact_index {
    size_t n_wall;
    double *wx, *wy;       /* the wall particles, in the case's order */
    double x0, y0, cell;   /* the lower-left corner of the cells and their size [m] */
    int32_t nx, ny;        /* cells in x and y */
    int32_t *start, *idx;  /* cell c holds idx[start[c] .. start[c+1]) */
    size_t *n_shell;       /* per body: its particles... */
    double **su, **sv;     /* ...in the body frame (x0, y0 of those particles) */
    double *outline_reach; /* per body: the largest distance of an outline vertex from G */
} sph2d_contact_index;

typedef struct sph2d_contacts {
    const sph2d_contact_functions *law; /* NULL: no contact law in the case */
    void *state;                     /* the law's instance state */
    const char *id;                  /* the law's id, for messages */
    sph2d_contact_index ix;
    size_t n, cap;                   /* pairs found by the last detection */
    sph2d_contact_pair *pairs;       /* pair i's a and b point at sides[2 i], sides[2 i + 1] */
    sph2d_contact_side *sides;       /* 2 cap */
    sph2d_contact_response *out;
    double *ox, *oy;                 /* scratch: one outline in world coordinates */
    size_t ocap;
    struct candidate *cand;          /* scratch: the other side's particles near the body */
    size_t nc, ccap;
} sph2d_contacts;

/* contact_detect.c.  Sets up the index when the case names a contact law; refuses a free
 * body without an outline (SPH2D_ERR_INPUT: the law needs its surface).  NOMEM otherwise. */
int sph2d_contacts_init(struct sph2d_sim *s, sph2d_error *err);
void sph2d_contacts_free(struct sph2d_sim *s);
/* Every contact at the current state: for each free body, the walls and each other body
 * near its outline (contact_detect.c says how the gap and normal are found); the pairs with
 * gap < spacing (plugin.h) go to s->ct.pairs, their count to s->ct.n.  Serial and in a fixed order: the same on any thread count.
 * SPH2D_ERR_NOMEM. */
int sph2d_contacts_detect(struct sph2d_sim *s, sph2d_error *err);

/* body_contact.c.  A FORCE law at a force evaluation (`stage` 0 or 1 of the step), after
 * the fluid's loads are summed and before the accelerations: adds the contact loads. */
int sph2d_contacts_force(struct sph2d_sim *s, uint32_t stage, sph2d_error *err);
/* An IMPULSE law after a step: corrects the free bodies' velocities (and positions) and
 * places their particles again. */
int sph2d_contacts_impulse(struct sph2d_sim *s, sph2d_error *err);

#endif
