/* An LD_PRELOAD object for the reliability tests: makes the file system fail under sph2d.
 *
 *   SPH2D_FAULT_WRITE_BUDGET=N   writes to regular files fail with ENOSPC ("No space left on
 *                                device") once N bytes went to them in all: a disk that fills
 *                                up mid-run (HDF5 writes through write/pwrite);
 *   SPH2D_FAULT_READONLY=DIR     opening a file under DIR for writing or creating one, or renaming
 *                                there, fails with EROFS: a read-only folder, also
 *                                for root, whom permissions do not stop. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

static long long g_budget = -1; /* bytes left; -1: no budget */
static const char *g_ro = NULL;
static size_t g_ro_len = 0;

__attribute__((constructor)) static void fault_init(void)
{
    const char *b = getenv("SPH2D_FAULT_WRITE_BUDGET");
    if (b && *b)
        g_budget = atoll(b);
    g_ro = getenv("SPH2D_FAULT_READONLY");
    g_ro_len = g_ro ? strlen(g_ro) : 0;
    if (g_ro_len == 0)
        g_ro = NULL;
}

static int regular(int fd)
{
    struct stat st;
    return fd > 2 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
}

/* 1 when this write must fail; takes n from the budget otherwise. */
static int no_space(int fd, size_t n)
{
    if (g_budget < 0 || !regular(fd))
        return 0;
    if ((long long)n > g_budget) {
        g_budget = 0;
        errno = ENOSPC;
        return 1;
    }
    g_budget -= (long long)n;
    return 0;
}

static int read_only(const char *path)
{
    if (g_ro == NULL || path == NULL)
        return 0;
    char buf[4096];
    const char *p = path;
    if (path[0] != '/' && getcwd(buf, sizeof buf - strlen(path) - 2)) {
        strcat(buf, "/");
        strcat(buf, path);
        p = buf;
    }
    return strncmp(p, g_ro, g_ro_len) == 0 && (p[g_ro_len] == '/' || p[g_ro_len] == '\0');
}

#define REAL(ret, name, ...)                                                                    \
    static ret (*real_##name)(__VA_ARGS__);                                                     \
    if (!real_##name)                                                                           \
        real_##name = (ret(*)(__VA_ARGS__))dlsym(RTLD_NEXT, #name);

ssize_t write(int fd, const void *buf, size_t n)
{
    REAL(ssize_t, write, int, const void *, size_t)
    return no_space(fd, n) ? -1 : real_write(fd, buf, n);
}

ssize_t pwrite(int fd, const void *buf, size_t n, off_t off)
{
    REAL(ssize_t, pwrite, int, const void *, size_t, off_t)
    return no_space(fd, n) ? -1 : real_pwrite(fd, buf, n, off);
}

ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off)
{
    REAL(ssize_t, pwrite64, int, const void *, size_t, off_t)
    return no_space(fd, n) ? -1 : real_pwrite64(fd, buf, n, off);
}

/* 1, with errno EROFS, when a call that writes (`writes`) reaches into the read-only folder. */
static int refused(int writes, const char *path)
{
    if (!writes || !read_only(path))
        return 0;
    errno = EROFS;
    return 1;
}

static int open_writes(int flags) { return (flags & (O_WRONLY | O_RDWR | O_CREAT | O_TRUNC)) != 0; }
static int fopen_writes(const char *mode) { return strpbrk(mode, "wa+") != NULL; }

int open(const char *path, int flags, ...)
{
    REAL(int, open, const char *, int, ...)
    va_list ap;
    va_start(ap, flags);
    mode_t mode = (flags & O_CREAT) ? va_arg(ap, mode_t) : 0;
    va_end(ap);
    return refused(open_writes(flags), path) ? -1 : real_open(path, flags, mode);
}

int open64(const char *path, int flags, ...)
{
    REAL(int, open64, const char *, int, ...)
    va_list ap;
    va_start(ap, flags);
    mode_t mode = (flags & O_CREAT) ? va_arg(ap, mode_t) : 0;
    va_end(ap);
    return refused(open_writes(flags), path) ? -1 : real_open64(path, flags, mode);
}

FILE *fopen(const char *path, const char *mode)
{
    REAL(FILE *, fopen, const char *, const char *)
    return refused(fopen_writes(mode), path) ? NULL : real_fopen(path, mode);
}

FILE *fopen64(const char *path, const char *mode)
{
    REAL(FILE *, fopen64, const char *, const char *)
    return refused(fopen_writes(mode), path) ? NULL : real_fopen64(path, mode);
}

int rename(const char *from, const char *to)
{
    REAL(int, rename, const char *, const char *)
    return refused(1, from) || refused(1, to) ? -1 : real_rename(from, to);
}
