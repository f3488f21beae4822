/* The library's messages, through the handler of sph2d_set_log_handler (error.c).  Internal. */
#ifndef SPH2D_LOG_H
#define SPH2D_LOG_H

/* Passes one message to the handler, or drops it when none is set. */
__attribute__((visibility("hidden"))) void sph2d_log_message(int level, const char *source,
                                                              const char *message);

#endif
