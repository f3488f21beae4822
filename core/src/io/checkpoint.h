/* Checkpoints of a run, for `sph2d run --resume` (checkpoint.c).  Internal. */
#ifndef SPH2D_CHECKPOINT_H
#define SPH2D_CHECKPOINT_H

#include <stdint.h>

#include "sph2d/sph2d.h"

/* Where the run stood at the checkpoint, besides the simulation's state. */
typedef struct sph2d_checkpoint {
    char *case_path;         /* the case file (absolute), owned */
    uint64_t case_hash;      /* sph2d_file_hash of it when the run started */
    int64_t frame;           /* index of the frame written with the checkpoint */
    uint64_t rows;           /* series rows written by then */
    double next_frame, next_sample; /* the run loop's next output times */
} sph2d_checkpoint;

/* OUT.restart.h5 for OUT.h5 (OUT.restart for another name), malloc'ed; NULL: no memory. */
char *sph2d_restart_path(const char *out_path);
/* FNV-1a (64 bits) of a file's bytes; -1 when it cannot be read. */
int sph2d_file_hash(const char *path, uint64_t *hash);
/* Writes the state of s and ck to path, replacing it only once the new file is whole. */
int sph2d_checkpoint_save(const struct sph2d_sim *s, const char *path, const sph2d_checkpoint *ck,
                          sph2d_error *err);
/* Reads ck (release with sph2d_checkpoint_clear); SPH2D_ERR_INPUT for a missing, damaged or
 * foreign file, with the reason. */
int sph2d_checkpoint_header(const char *path, sph2d_checkpoint *ck, sph2d_error *err);
void sph2d_checkpoint_clear(sph2d_checkpoint *ck);
/* Overwrites the state of s (made from the same case) with the checkpoint's. */
int sph2d_checkpoint_restore(struct sph2d_sim *s, const char *path, sph2d_error *err);

#endif
