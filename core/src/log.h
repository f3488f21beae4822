/* The library's messages, through the handler of sph2d_set_log_handler (error.c).  Internal. */
#ifndef SPH2D_LOG_H
#define SPH2D_LOG_H

#include <stddef.h>

/* Passes one message to the handler, or drops it when none is set. */
__attribute__((visibility("hidden"))) void sph2d_log_message(int level, const char *source,
                                                              const char *message);

/* A value of a file (len bytes, NULs included) quoted for a message, into buf: "text" with
 * NUL, control characters, '"' and '\\' escaped (\0, \n, \x01, ...); when that does not fit in
 * size bytes (at least 64), its beginning and end around " ... ", then its length:
 * "abc ... xyz" (5000 bytes).  Returns buf. */
__attribute__((visibility("hidden"))) const char *sph2d_quote(char *buf, size_t size, const char *s,
                                                              size_t len);

/* How a message names field `name` of `where`: by its path when `where` ends in an HDF5 group
 * path ("case.h5: /parameters" gives "case.h5: /parameters/cfl"), else by its name
 * ("lib.so: parameter 'cfl'", with `what` = "parameter").  Returns buf (paramset.c). */
__attribute__((visibility("hidden"))) const char *sph2d_field_name(const char *where, const char *what,
                                                                   const char *name, char *buf,
                                                                   size_t len);

/* What a file that is not a regular one is, for messages: "a directory", "a FIFO", "a
 * character device", ... from its st_mode (error.c). */
__attribute__((visibility("hidden"))) const char *sph2d_file_kind(unsigned int st_mode);

#endif
