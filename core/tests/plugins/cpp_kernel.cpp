// ABI fixture: a kernel plugin written in C++17 against plugin.h alone (Wendland's C2
// kernel in 2D, w(q) = 7/(4 pi) (1 - q/2)^4 (2q + 1) for q < 2), built with g++: the header
// compiles as C++, and the entry symbol keeps its C name.
#include <cmath>
#include <new>

#include "sph2d/plugin.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

struct State {
    double q_max = 2.0;
};

int create(const sph2d_host *, void **state)
{
    auto *s = new (std::nothrow) State;
    if (s == nullptr)
        return SPH2D_ERR_NOMEM;
    *state = s;
    return SPH2D_OK;
}

void destroy(void *state) { delete static_cast<State *>(state); }

int support(void *, double *q_max)
{
    *q_max = 2.0;
    return SPH2D_OK;
}

int evaluate(void *, size_t n, const double *q, double *w, double *dwdq)
{
    const double a = 7.0 / (4.0 * kPi);
    for (size_t k = 0; k < n; ++k) {
        const double x = q[k], u = x < 2.0 ? 1.0 - 0.5 * x : 0.0;
        if (w != nullptr)
            w[k] = a * std::pow(u, 4) * (2.0 * x + 1.0);
        if (dwdq != nullptr)
            dwdq[k] = -5.0 * a * x * std::pow(u, 3);
    }
    return SPH2D_OK;
}

const sph2d_kernel_functions functions = {sizeof(sph2d_kernel_functions), SPH2D_ABI_VERSION,
                                          support, evaluate};

const sph2d_plugin_descriptor kernel = {
    sizeof(sph2d_plugin_descriptor), SPH2D_ABI_VERSION, SPH2D_KIND_KERNEL, SPH2D_ABI_VERSION,
    "cpp_wendland", "1.0.0", "Wendland C2, written in C++", "Wendland (1995)", nullptr,
    &functions, create, destroy, nullptr};

}  // namespace

SPH2D_DEFINE_SINGLE_ENTRY(kernel)
