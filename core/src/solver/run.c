/* The run loop: steps a simulation to its end time, writing frames and samples as it goes. */
#include <math.h>
#include <stddef.h>
#include <omp.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "checkpoint.h"
#include "layout.h"
#include "sim.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

SPH2D_STATIC_ASSERT(offsetof(sph2d_run_options, checkpoint) + sizeof(int) == SPH2D_RUN_OPTIONS_SIZE_V0,
                    "the first layout of sph2d_run_options");

void sph2d_run_options_init(sph2d_run_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->write_output = 1;
    opt->checkpoint = 1;
}

/* The caller's options of `size` bytes as this library's struct (sph2d.h, "Layouts"): a
 * smaller (older) struct's missing fields take their defaults; a larger (newer) one is
 * accepted when nothing is set beyond the fields this library knows. */
static int run_options_read(const sph2d_run_options *opt, size_t size, sph2d_run_options *out,
                            sph2d_error *err)
{
    if (opt == NULL)
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "no run options");
    if (size < SPH2D_RUN_OPTIONS_SIZE_V0)
        return sph2d_error_set(err, SPH2D_ERR_ABI, "sph2d_run_options of %zu bytes: smaller than "
                               "its first layout (%u bytes)", size, SPH2D_RUN_OPTIONS_SIZE_V0);
    const unsigned char *tail = (const unsigned char *)opt;
    for (size_t k = sizeof *out; k < size; k++)
        if (tail[k] != 0)
            return sph2d_error_set(err, SPH2D_ERR_ABI, "sph2d_run_options of %zu bytes sets byte "
                                   "%zu, beyond the %zu this library knows: the caller needs a "
                                   "newer sph2d", size, k, sizeof *out);
    sph2d_run_options_init(out);
    memcpy(out, opt, size < sizeof *out ? size : sizeof *out);
    return SPH2D_OK;
}

typedef struct writer {
    sph2d_output *out;
    size_t n;
    double *x, *y, *vx, *vy, *rho, *p, *pres, *hgt;
    sph2d_body_sample *bodies;
    uint8_t *kind;
    int64_t last_frame_step;
} writer;

static void writer_free(writer *w)
{
    free(w->x), free(w->y), free(w->vx), free(w->vy), free(w->rho), free(w->p);
    free(w->pres), free(w->hgt), free(w->kind), free(w->bodies);
}

static int write_frame(writer *w, sph2d_sim *s, sph2d_error *err)
{
    int rc = sph2d_eos_update(s, err); /* p of the current densities */
    if (rc != SPH2D_OK)
        return rc;
    sph2d_sim_get_state(s, w->x, w->y, w->vx, w->vy, w->rho, w->p, w->kind);
    w->last_frame_step = s->step;
    return sph2d_output_frame(w->out, s->time, s->step, w->n, w->x, w->y, w->vx, w->vy, w->rho,
                              w->p, w->kind, err);
}

static int write_sample(writer *w, sph2d_sim *s, sph2d_error *err)
{
    sph2d_diagnostics d;
    int rc = sph2d_sim_diagnostics(s, &d, err);
    /* the probes and the outlines read one pressure field and grid, made once a sample */
    if (rc == SPH2D_OK && sph2d_sample_needs_fields(s))
        rc = sph2d_sample_fields(s, err);
    if (rc == SPH2D_OK) {
        sph2d_probes_fill(s, w->pres, w->hgt);
        sph2d_bodies_fill(s, w->bodies);
    }
    if (rc == SPH2D_OK)
        rc = sph2d_output_sample(w->out, &d, w->pres, w->hgt, w->bodies, err);
    return rc;
}

/* After a frame: the restart file, which a resumed run starts from (checkpoint.c). */
static int write_checkpoint(writer *w, const sph2d_sim *s, sph2d_checkpoint *ck, const char *path,
                            double next_frame, double next_sample, sph2d_error *err)
{
    if (path == NULL)
        return SPH2D_OK;
    /* the rows the checkpoint counts must be on disk before it says so */
    int rc = sph2d_output_flush(w->out, err);
    if (rc != SPH2D_OK)
        return rc;
    ck->frame = (int64_t)sph2d_output_frames(w->out) - 1;
    ck->rows = sph2d_output_rows(w->out);
    ck->next_frame = next_frame;
    ck->next_sample = next_sample;
    return sph2d_checkpoint_save(s, path, ck, err);
}

/* The next multiple of `interval` strictly after t. */
static double next_after(double t, double interval)
{
    return (floor(t / interval + 1e-9) + 1.0) * interval;
}

/* A run from t = 0 (from == NULL) or from the checkpoint `from` of the restart file of
 * out_path (then the output file is that run's, reopened). */
static int run_case(const sph2d_case *c, sph2d_registry *r, const char *out_path,
                    const sph2d_run_options *opt, const sph2d_checkpoint *from, sph2d_error *err)
{
    sph2d_error local = {0};
    if (err == NULL)
        err = &local;
    if (opt->threads > 0)
        omp_set_num_threads(opt->threads);
    double t0 = now_s();
    sph2d_sim *s = NULL;
    int rc = sph2d_sim_create(c, r, &s, err);
    if (rc != SPH2D_OK)
        return rc;

    writer w = {0};
    w.n = c->n;
    w.last_frame_step = -1;
    char *restart = NULL;
    sph2d_checkpoint ck = {0};
    if (opt->write_output) {
        size_t n = c->n, np = c->probes.n_pressure, nh = c->probes.n_height;
        w.x = malloc(n * sizeof *w.x), w.y = malloc(n * sizeof *w.y);
        w.vx = malloc(n * sizeof *w.vx), w.vy = malloc(n * sizeof *w.vy);
        w.rho = malloc(n * sizeof *w.rho), w.p = malloc(n * sizeof *w.p);
        w.kind = malloc(n);
        w.pres = malloc((np ? np : 1) * sizeof *w.pres);
        w.hgt = malloc((nh ? nh : 1) * sizeof *w.hgt);
        w.bodies = calloc(c->n_bodies ? c->n_bodies : 1, sizeof *w.bodies);
        if (opt->checkpoint || from)
            restart = sph2d_restart_path(out_path);
        if (!w.x || !w.y || !w.vx || !w.vy || !w.rho || !w.p || !w.kind || !w.pres || !w.hgt ||
            !w.bodies || ((opt->checkpoint || from) && !restart)) {
            writer_free(&w);
            free(restart);
            sph2d_sim_free(s);
            return sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory for output buffers");
        }
        if (from) {
            ck.case_path = from->case_path;
            ck.case_hash = from->case_hash;
            rc = sph2d_checkpoint_restore(s, restart, err);
            if (rc == SPH2D_OK)
                rc = sph2d_output_resume(out_path, c, (size_t)from->frame + 1, from->rows, &w.out, err);
        } else {
            sph2d_provenance prov = {opt->case_path ? opt->case_path : "", omp_get_max_threads(), 0, {{0}}};
            rc = sph2d_sim_provenance(s, &prov, err);
            if (rc == SPH2D_OK)
                rc = sph2d_output_open(out_path, opt->overwrite, c, &prov, &w.out, err);
            if (rc == SPH2D_OK && restart) {
                /* the case as it is now: a resumed run refuses one changed since */
                ck.case_path = opt->case_path ? realpath(opt->case_path, NULL) : NULL;
                if (ck.case_path == NULL || sph2d_file_hash(ck.case_path, &ck.case_hash) != 0)
                    rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot read the case file back "
                                         "for the restart file: %s",
                                         opt->case_path ? opt->case_path : "(no case path)",
                                         strerror(errno));
            }
        }
        if (rc != SPH2D_OK) {
            if (w.out)
                sph2d_output_close(w.out, rc, err->message, s->step, now_s() - t0, &local);
            if (!from)
                free(ck.case_path);
            writer_free(&w);
            free(restart);
            sph2d_sim_free(s);
            return rc;
        }
    }

    const sph2d_params *p = &c->params;
    const double t_end = p->t_end, fi = p->output_interval;
    const double si = p->probe_interval > 0.0 ? p->probe_interval : fi;
    double next_frame = fi, next_sample = si;
    if (from) {
        next_frame = from->next_frame;
        next_sample = from->next_sample;
        w.last_frame_step = s->step;
    } else if (w.out) {
        rc = write_frame(&w, s, err);
        if (rc == SPH2D_OK)
            rc = write_sample(&w, s, err);
        if (rc == SPH2D_OK)
            rc = write_checkpoint(&w, s, &ck, restart, next_frame, next_sample, err);
    }
    while (rc == SPH2D_OK && s->time < t_end * (1.0 - 1e-12)) {
        if (opt->stop && *opt->stop) {
            rc = sph2d_error_set(err, SPH2D_ERR_INTERRUPTED,
                                 "interrupted at step %lld, t = %.9g s", (long long)s->step, s->time);
            break;
        }
        if (opt->max_steps > 0 && s->step >= opt->max_steps)
            break;
        rc = sph2d_sim_step(s, err);
        if (rc != SPH2D_OK)
            break;
        if (w.out && s->time >= next_sample) {
            rc = write_sample(&w, s, err);
            next_sample = next_after(s->time, si);
        }
        if (rc == SPH2D_OK && w.out && s->time >= next_frame) {
            rc = write_frame(&w, s, err);
            next_frame = next_after(s->time, fi);
            if (rc == SPH2D_OK)
                rc = write_checkpoint(&w, s, &ck, restart, next_frame, next_sample, err);
        }
        if (opt->progress)
            opt->progress(opt->progress_user, s->time, t_end, s->step);
    }
    /* The last state is always kept.  An interrupted run that can be resumed keeps it in
     * the restart file alone, without a frame, so that the resumed run writes the frames
     * and samples an uninterrupted one writes, bit for bit (a frame at the interrupt time
     * would be one more, and renumber the later ones).  Otherwise it is a last frame (for an
     * instability: the state that failed), and a failed run's checkpoint stays the last
     * good frame's. */
    if (w.out && w.last_frame_step != s->step) {
        sph2d_error ignored = {0};
        if (rc == SPH2D_ERR_INTERRUPTED && restart) {
            write_checkpoint(&w, s, &ck, restart, next_frame, next_sample, &ignored);
        } else {
            int frc = write_frame(&w, s, rc == SPH2D_OK ? err : &ignored);
            if (frc == SPH2D_OK && rc == SPH2D_OK)
                frc = write_checkpoint(&w, s, &ck, restart, next_frame, next_sample, err);
            if (rc == SPH2D_OK)
                rc = frc;
        }
    }
    if (w.out) {
        sph2d_error cerr = {0};
        int crc = sph2d_output_close(w.out, rc, rc == SPH2D_OK ? "" : err->message, s->step,
                                     now_s() - t0, &cerr);
        if (rc == SPH2D_OK && crc != SPH2D_OK) {
            rc = crc;
            sph2d_error_set(err, crc, "%s", cerr.message);
        }
    }
    if (rc == SPH2D_OK && restart) /* a completed run needs no restart */
        remove(restart);
    if (!from)
        free(ck.case_path);
    free(restart);
    writer_free(&w);
    sph2d_sim_free(s);
    return rc;
}

int sph2d_run_sized(const sph2d_case *c, sph2d_registry *r, const char *out_path,
                    const sph2d_run_options *opt, size_t opt_size, sph2d_error *err)
{
    sph2d_run_options o;
    int rc = run_options_read(opt, opt_size, &o, err);
    return rc != SPH2D_OK ? rc : run_case(c, r, out_path, &o, NULL, err);
}

int sph2d_resume_sized(const char *out_path, sph2d_registry *r, const sph2d_run_options *opt,
                       size_t opt_size, sph2d_error *err)
{
    sph2d_error local = {0};
    if (err == NULL)
        err = &local;
    sph2d_run_options o;
    int rc = run_options_read(opt, opt_size, &o, err);
    if (rc != SPH2D_OK)
        return rc;
    char *restart = sph2d_restart_path(out_path);
    if (restart == NULL)
        return sph2d_error_set(err, SPH2D_ERR_NOMEM, "out of memory");
    if (access(out_path, F_OK) != 0 || sph2d_output_completed(out_path)) {
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: %s", out_path,
                             access(out_path, F_OK) != 0 ? "no such output file to resume"
                                                         : "the run is completed: nothing to resume");
        free(restart);
        return rc;
    }
    sph2d_checkpoint ck;
    rc = sph2d_checkpoint_header(restart, &ck, err);
    free(restart);
    if (rc != SPH2D_OK)
        return rc;
    uint64_t now = 0;
    if (sph2d_file_hash(ck.case_path, &now) != 0)
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: the case file %s the run started from "
                             "cannot be read: %s", out_path, ck.case_path, strerror(errno));
    else if (now != ck.case_hash)
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: the case file %s changed since the run "
                             "started: a resumed run would not continue the same run", out_path,
                             ck.case_path);
    sph2d_case c;
    if (rc == SPH2D_OK && (rc = sph2d_case_read(ck.case_path, &c, err)) == SPH2D_OK) {
        o.case_path = ck.case_path;
        rc = run_case(&c, r, out_path, &o, &ck, err);
        sph2d_case_free(&c);
    }
    sph2d_checkpoint_clear(&ck);
    return rc;
}
