/* A plugin file checked before the dynamic loader maps it (plugin_file.c).  Internal. */
#ifndef SPH2D_PLUGIN_FILE_H
#define SPH2D_PLUGIN_FILE_H

#include <stddef.h>

#define SPH2D_HIDDEN_PF __attribute__((visibility("hidden")))

/* Opens `path` for loading: a regular file, opened without blocking, whose ELF headers
 * (this build's class, byte order and machine; a shared object) and every segment and the
 * section header table they describe lie inside the file.  Returns the descriptor
 * (close-on-exec), or -1 with the reason in `why`. */
SPH2D_HIDDEN_PF int sph2d_plugin_file_open(const char *path, char *why, size_t len);

/* dlopen(RTLD_NOW | RTLD_LOCAL) of the file *fd refers to (a descriptor of
 * sph2d_plugin_file_open, opened from `path`); NULL with the reason in `why`.  *fd may be
 * replaced by another descriptor of the same file: keep it open while the handle lives. */
SPH2D_HIDDEN_PF void *sph2d_plugin_file_dlopen(const char *path, int *fd, char *why, size_t len);

#endif
