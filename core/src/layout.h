/* The size checks of the structs a caller allocates (sph2d.h, "Layouts"). */
#ifndef SPH2D_LAYOUT_H
#define SPH2D_LAYOUT_H

#include <stddef.h>

#include "sph2d/sph2d.h"

/* SPH2D_OK when a caller's struct `type` of `given` bytes has this library's layout
 * (`ours` bytes); SPH2D_ERR_ABI naming both sizes otherwise.  Nothing is written to the
 * struct before this check. */
int sph2d_layout_exact(const char *type, size_t given, size_t ours, sph2d_error *err);
/* SPH2D_OK when c was made by this library's sph2d_case_init or sph2d_case_read (its
 * struct_size is this library's); SPH2D_ERR_ABI naming `where` otherwise. */
int sph2d_case_layout(const sph2d_case *c, const char *where, sph2d_error *err);

#endif /* SPH2D_LAYOUT_H */
