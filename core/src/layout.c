/* The size checks of the structs a caller allocates (sph2d.h, "Layouts"). */
#include "layout.h"

int sph2d_layout_exact(const char *type, size_t given, size_t ours, sph2d_error *err)
{
    if (given == ours)
        return SPH2D_OK;
    return sph2d_error_set(err, SPH2D_ERR_ABI,
                           "%s of %zu bytes, where this library's has %zu: the caller was built "
                           "against another sph2d.h (rebuild it against the installed one)",
                           type, given, ours);
}
