/* The second estimate of the fluid's load on a body: the linear MLS pressure (Colagrossi &
 * Landrini 2003, probes.c) integrated along the body's outline, F = -integral p n dl, the
 * pressure of each element read outline_inset outside it (the wall probes' convention: with
 * a gap between fluid and wall the fit needs fluid around the point).
 *
 * Only the wetted part of the outline carries the fluid's pressure; beyond a contact line
 * (a free surface meeting the body: a spray root, a waterline) the outline is in air, at
 * the gauge pressure 0.  The fit itself does not see where the fluid ends: it gives a
 * sample the pressure of whatever fluid lies within its reach, so an element up to one
 * reach beyond the contact line would count as wetted with the pressure at the root, the
 * highest of a slamming.  With outline_inset > 0 an element therefore counts with its
 * wetted share
 *
 *   w = min(1, phi / phi_wet),   phi = sum_f V_f W(x_s - x_f)  at its sample x_s,
 *
 * phi the fluid's kernel sum (the height gauges' fluid indicator) and phi_wet = 1 - G(inset)
 * the share of the support a sample beside a wetted flat element has in the fluid (G: the
 * kernel's integral beyond the surface, sph2d_kt_mass_beyond).  Across a straight contact
 * line phi is the convolution of the kernel with the fluid's indicator, so the integral of
 * w along the outline is the wetted length exactly, and a uniform pressure on a partly
 * wetted face gives p times its wetted length (tested); the cap keeps w = 1 wherever the
 * support is wholly wet.  On the outline itself (inset 0) half the support is the body and
 * the wall model's gap between fluid and wall, which phi cannot tell from air, so there an
 * element is dry only when no fluid is within reach. */
#include <math.h>

#include "bodies.h"
#include "sim.h"

void sph2d_bodies_surface(const sph2d_sim *s, size_t k, double *fx, double *fy, double *torque)
{
    const sph2d_rbody *b = &s->bodies[k];
    const sph2d_body *d = &b->def;
    if (d->n_outline < 3 || b->area2 == 0.0) {
        *fx = *fy = *torque = NAN;
        return;
    }
    /* midpoint rule on segments of at most dx/2: the MLS field varies over a kernel support
     * (about 3 dx), so the rule's error is far below the probe's own */
    const double ds_max = SPH2D_OUTLINE_DS_DX * s->prm.dx, orient = b->area2 > 0.0 ? 1.0 : -1.0;
    double sfx = 0.0, sfy = 0.0, st = 0.0;
    for (size_t i = 0; i < d->n_outline; i++) {
        size_t j = (i + 1) % d->n_outline;
        double x0, y0, x1, y1;
        sph2d_body_to_world(b, d->ox[i], d->oy[i], &x0, &y0);
        sph2d_body_to_world(b, d->ox[j], d->oy[j], &x1, &y1);
        double ex = x1 - x0, ey = y1 - y0, len = sqrt(ex * ex + ey * ey);
        if (!(len > 0.0))
            continue;
        /* outward normal: the edge direction turned clockwise for a counter-clockwise outline */
        double nx = orient * ey / len, ny = -orient * ex / len;
        int m = (int)ceil(len / ds_max);
        double ds = len / m;
        for (int q = 0; q < m; q++) {
            double a = (q + 0.5) / m, x = x0 + a * ex, y = y0 + a * ey;
            /* on the outline the fluid lies on one side: the fit extrapolates (widen 1); set
             * in the fluid, it interpolates and keeps the point probes' strict bound */
            double phi = 0.0;
            double p = sph2d_probe_pressure(s, x + d->outline_inset * nx, y + d->outline_inset * ny,
                                            d->outline_support, d->outline_inset > 0.0 ? 0.0 : 1.0, &phi);
            if (!isfinite(p)) /* dry: the atmosphere's gauge pressure, 0 */
                continue;
            if (b->wet_share > 0.0 && phi < b->wet_share) /* partly wetted (see above) */
                p *= phi / b->wet_share;
            double dfx = -p * nx * ds, dfy = -p * ny * ds;
            sfx += dfx;
            sfy += dfy;
            st += (x - b->gx) * dfy - (y - b->gy) * dfx;
        }
    }
    *fx = sfx, *fy = sfy, *torque = st;
}
