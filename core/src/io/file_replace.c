/* Files that replace their target only once they are safe: file_replace.h says what and why. */
#define _GNU_SOURCE /* F_OFD_SETLK, renameat2 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "file_replace.h"
#include "log.h"

/* path with its folder's links resolved, and its own when it exists; NULL with err set. */
static char *resolve(const char *path, sph2d_error *err)
{
    struct stat st;
    if (lstat(path, &st) == 0) {
        char *full = realpath(path, NULL);
        if (full == NULL)
            sph2d_error_set(err, errno == ENOENT ? SPH2D_ERR_INPUT : SPH2D_ERR_IO,
                            "%s: %s", path, errno == ENOENT ? "a symbolic link to nothing"
                                                            : strerror(errno));
        return full;
    }
    if (errno != ENOENT) {
        sph2d_error_set(err, SPH2D_ERR_IO, "%s: %s", path, strerror(errno));
        return NULL;
    }
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    if (*base == '\0' || strcmp(base, ".") == 0 || strcmp(base, "..") == 0) {
        sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: not a file name", path);
        return NULL;
    }
    char *dir = slash ? strndup(path, (size_t)(slash - path) + (slash == path)) : strdup(".");
    if (dir == NULL) {
        sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
        return NULL;
    }
    char *rdir = realpath(dir, NULL);
    int e = errno;
    free(dir);
    if (rdir == NULL) {
        if (e == ENOMEM)
            sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
        else
            sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot create: %s", path, strerror(e));
        return NULL;
    }
    size_t len = strlen(rdir) + strlen(base) + 2;
    char *full = malloc(len);
    if (full != NULL)
        snprintf(full, len, "%s%s%s", rdir, strcmp(rdir, "/") == 0 ? "" : "/", base);
    else
        sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
    free(rdir);
    return full;
}

/* SPH2D_ERR_INPUT when st is the file of one of keep[]. */
static int not_kept(const char *path, const struct stat *st, const char *const *keep, size_t n_keep,
                    sph2d_error *err)
{
    for (size_t k = 0; k < n_keep; k++) {
        struct stat ks;
        if (keep[k] != NULL && stat(keep[k], &ks) == 0 && ks.st_dev == st->st_dev &&
            ks.st_ino == st->st_ino)
            return sph2d_error_set(err, SPH2D_ERR_INPUT,
                                   "%s is the input file %s itself: sph2d does not write over its input", path,
                                   keep[k]);
    }
    return SPH2D_OK;
}

int sph2d_replace_check(const char *path, const char *const *keep, size_t n_keep, sph2d_error *err)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return errno == ENOENT ? SPH2D_OK
                               : sph2d_error_set(err, SPH2D_ERR_IO, "%s: %s", path, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s is %s: sph2d replaces only regular files",
                               path, sph2d_file_kind(st.st_mode));
    return not_kept(path, &st, keep, n_keep, err);
}

/* A write lock over the whole file of fd (a read lock when fd is read-only): 0, or -1 with
 * errno EAGAIN when another open description holds a conflicting one.  A file system that
 * has no such locks (some network ones) counts as unlocked: the rename still protects the
 * target from a failed run, only two runs started on one output are then not told apart. */
static int lock_file(int fd, int write)
{
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = write ? F_WRLCK : F_RDLCK;
    fl.l_whence = SEEK_SET;
    if (fcntl(fd, F_OFD_SETLK, &fl) == 0)
        return 0;
    return errno == EINVAL || errno == ENOLCK || errno == EOPNOTSUPP || errno == ENOSYS ? 0 : -1;
}

/* Opens the existing regular file path (not a kept one) and locks it: *fd, SPH2D_OK; the
 * file absent: *fd = -1, SPH2D_OK.  A file another run writes holds that run's write lock;
 * one an HDF5 program writes holds HDF5's exclusive flock. */
static int open_locked(const char *path, const char *const *keep, size_t n_keep, int *fd,
                       sph2d_error *err)
{
    *fd = -1;
    int rc = sph2d_replace_check(path, keep, n_keep, err);
    struct stat st;
    if (rc != SPH2D_OK || stat(path, &st) != 0)
        return rc;
    /* O_NONBLOCK: should a FIFO take the file's place since the stat, opening it does not wait */
    int write = 1, f = open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (f < 0 && (errno == EACCES || errno == EROFS || errno == EPERM)) {
        write = 0;
        f = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    }
    if (f < 0)
        return errno == ENOENT ? SPH2D_OK
                               : sph2d_error_set(err, SPH2D_ERR_IO, "%s: %s", path, strerror(errno));
    struct stat fs;
    if (fstat(f, &fs) != 0 || !S_ISREG(fs.st_mode) || fs.st_ino != st.st_ino || fs.st_dev != st.st_dev) {
        close(f);
        return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s changed while sph2d checked it", path);
    }
    if (lock_file(f, write) != 0) {
        int e = errno;
        close(f);
        return e == EAGAIN || e == EACCES
                   ? sph2d_error_set(err, SPH2D_ERR_INPUT,
                                     "%s is being written by another sph2d run: not replaced", path)
                   : sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot lock: %s", path, strerror(e));
    }
    if (flock(f, LOCK_SH | LOCK_NB) != 0 && errno != ENOLCK && errno != EINVAL && errno != EOPNOTSUPP) {
        int e = errno;
        close(f);
        return e == EWOULDBLOCK
                   ? sph2d_error_set(err, SPH2D_ERR_INPUT,
                                     "%s is open for writing in another program: not replaced", path)
                   : sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot lock: %s", path, strerror(e));
    }
    flock(f, LOCK_UN);
    *fd = f;
    return SPH2D_OK;
}

int sph2d_lock_in_place(const char *path, const char *const *keep, size_t n_keep, int *fd,
                        sph2d_error *err)
{
    int rc = open_locked(path, keep, n_keep, fd, err);
    if (rc == SPH2D_OK && *fd < 0)
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s: no such file", path);
    return rc;
}

int sph2d_replace_begin(sph2d_replace *r, const char *path, int overwrite, const char *const *keep,
                        size_t n_keep, sph2d_error *err)
{
    memset(r, 0, sizeof *r);
    r->fd = r->old_fd = -1;
    if ((r->target = resolve(path, err)) == NULL)
        return err && err->code ? err->code : SPH2D_ERR_IO;
    int rc = open_locked(r->target, keep, n_keep, &r->old_fd, err);
    r->replaces = r->old_fd >= 0;
    if (rc == SPH2D_OK && r->old_fd >= 0 && !overwrite)
        rc = sph2d_error_set(err, SPH2D_ERR_INPUT, "%s exists (use --overwrite to replace it)", path);
    size_t len = strlen(r->target) + 48;
    if (rc == SPH2D_OK && (r->tmp = malloc(len)) == NULL)
        rc = sph2d_error_set(err, SPH2D_ERR_NOMEM, "%s: out of memory", path);
    /* a name of this process's own beside the target: the rename stays in one file system */
    static unsigned counter;
    for (int tries = 0; rc == SPH2D_OK && r->fd < 0; tries++) {
        snprintf(r->tmp, len, "%s.partial-%ld-%u", r->target, (long)getpid(), counter++);
        r->fd = open(r->tmp, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
        if (r->fd < 0 && !(errno == EEXIST && tries < 100))
            rc = sph2d_error_set(err, errno == ENOMEM ? SPH2D_ERR_NOMEM : SPH2D_ERR_IO,
                                 "%s: cannot create: %s", path, strerror(errno));
    }
    if (rc == SPH2D_OK && lock_file(r->fd, 1) != 0)
        rc = sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot lock: %s", r->tmp, strerror(errno));
    if (rc != SPH2D_OK)
        sph2d_replace_end(r);
    return rc;
}

/* rename(from, to) that fails with EEXIST instead of replacing an existing `to`. */
static int rename_new(const char *from, const char *to)
{
    if (renameat2(AT_FDCWD, from, AT_FDCWD, to, RENAME_NOREPLACE) == 0)
        return 0;
    if (errno != EINVAL && errno != ENOSYS)
        return -1;
    /* a file system without RENAME_NOREPLACE: link() refuses an existing name too */
    if (link(from, to) != 0)
        return -1;
    unlink(from);
    return 0;
}

int sph2d_replace_commit(sph2d_replace *r, int overwrite, sph2d_error *err)
{
    if (r->committed)
        return SPH2D_OK;
    for (int tries = 0; tries < 8; tries++) {
        struct stat now, held;
        int present = stat(r->target, &now) == 0;
        if (r->old_fd >= 0 && (!present || fstat(r->old_fd, &held) != 0 ||
                               held.st_ino != now.st_ino || held.st_dev != now.st_dev)) {
            close(r->old_fd); /* the target changed since begin: check it again */
            r->old_fd = -1;
        }
        if (r->old_fd < 0 && present) {
            int rc = open_locked(r->target, NULL, 0, &r->old_fd, err);
            if (rc != SPH2D_OK)
                return rc;
            if (r->old_fd < 0)
                continue;
            if (!overwrite)
                return sph2d_error_set(err, SPH2D_ERR_INPUT, "%s was created by another program "
                                       "while this run started: not replaced", r->target);
        }
        int ok = r->old_fd >= 0 ? rename(r->tmp, r->target) == 0 : rename_new(r->tmp, r->target) == 0;
        if (ok) {
            r->committed = 1;
            if (r->old_fd >= 0)
                close(r->old_fd);
            r->old_fd = -1;
            return SPH2D_OK;
        }
        if (errno != EEXIST)
            return sph2d_error_set(err, SPH2D_ERR_IO, "%s: cannot rename %s onto it: %s", r->target,
                                   r->tmp, strerror(errno));
    }
    return sph2d_error_set(err, SPH2D_ERR_IO, "%s keeps changing: not replaced", r->target);
}

void sph2d_replace_end(sph2d_replace *r)
{
    if (!r->committed && r->tmp != NULL && r->fd >= 0) {
        struct stat a, b;
        if (fstat(r->fd, &a) == 0 && lstat(r->tmp, &b) == 0 && a.st_ino == b.st_ino &&
            a.st_dev == b.st_dev && S_ISREG(b.st_mode))
            unlink(r->tmp);
    }
    if (r->fd >= 0)
        close(r->fd);
    if (r->old_fd >= 0)
        close(r->old_fd);
    free(r->tmp);
    free(r->target);
    memset(r, 0, sizeof *r);
    r->fd = r->old_fd = -1;
}
