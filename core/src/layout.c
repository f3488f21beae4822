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

int sph2d_case_layout(const sph2d_case *c, const char *where, sph2d_error *err)
{
    if (c->struct_size == sizeof *c)
        return SPH2D_OK;
    return sph2d_error_set(err, SPH2D_ERR_ABI, "%s: a sph2d_case of struct_size %zu, not made by "
                           "this library's sph2d_case_init or sph2d_case_read (its cases have %zu)",
                           where, c->struct_size, sizeof *c);
}
