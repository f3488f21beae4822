/* Files that replace their target only once they are safe (file_replace.c).  Internal.
 *
 * A file sph2d writes (an output, a restart file, a converted case, the XDMF sidecar) is
 * made beside its target under a name of its own and renamed onto the target when its
 * writer says it is ready: no failure of the writer, and no other process writing the same
 * target, can leave the target half-written, truncated or gone.  While it is written, the
 * new file carries a lock (an open-file-description write lock, fcntl F_OFD_SETLK) that
 * every other replacement of the same path checks first, so that a run never replaces a
 * file another run is writing. */
#ifndef SPH2D_FILE_REPLACE_H
#define SPH2D_FILE_REPLACE_H

#include "sph2d/sph2d.h"

#ifndef SPH2D_HIDDEN
#define SPH2D_HIDDEN __attribute__((visibility("hidden")))
#endif

typedef struct sph2d_replace {
    char *target;   /* the path the file will have (symbolic links resolved), owned */
    char *tmp;      /* the file being written, beside target, created by this process */
    int fd;         /* open on tmp (then target): it holds the lock; -1 none */
    int old_fd;     /* the target this replaces, locked until the rename; -1 none */
    int replaces;   /* the target existed when the replacement began */
    int committed;  /* tmp has become target */
} sph2d_replace;

/* Prepares the replacement of `path`: refused with SPH2D_ERR_INPUT (nothing touched) when
 * path exists and !overwrite, when it is not a regular file (a device, a FIFO, a folder),
 * when it is one of the files `keep` names (n_keep paths, NULL entries skipped: the same
 * file, whatever the path or link that names it) or when another run is writing it; then
 * creates the new file beside it, empty, locked.  SPH2D_ERR_IO when that cannot be made. */
SPH2D_HIDDEN int sph2d_replace_begin(sph2d_replace *r, const char *path, int overwrite, const char *const *keep,
                        size_t n_keep, sph2d_error *err);

/* Renames the new file onto the target (checked again as in begin if the target changed
 * since); the lock stays with the file until sph2d_replace_end. */
SPH2D_HIDDEN int sph2d_replace_commit(sph2d_replace *r, int overwrite, sph2d_error *err);

/* Releases r.  A new file not committed is removed (it is the file this process created,
 * checked by its inode); the target is then as it was. */
SPH2D_HIDDEN void sph2d_replace_end(sph2d_replace *r);

/* Checks `path`, which is written in place: a regular file, not one of `keep`, not being
 * written by another run; on success *fd holds the lock on it (close it when done). */
SPH2D_HIDDEN int sph2d_lock_in_place(const char *path, const char *const *keep, size_t n_keep, int *fd,
                        sph2d_error *err);

/* Refuses (SPH2D_ERR_INPUT) an existing `path` that is not a regular file or is one of
 * `keep`; an absent one is fine. */
SPH2D_HIDDEN int sph2d_replace_check(const char *path, const char *const *keep, size_t n_keep, sph2d_error *err);

#endif
