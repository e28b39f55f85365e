/* Coefficient rows from a compiled CasADi Function, sample by sample, written in place.
 *
 * The CasADi-generated function `packed(t, p) -> v` (the t-dependent nonzeros of
 * M, D, K, F) is called through its C entry point for every sample; each output row is
 * the constant row of the sample's system with the packed values scattered into it.
 * This is the arithmetic of CasADi's mapped call of the same compiled function (the
 * same function on the same inputs), without its padding to bucket sizes, the numpy
 * scatter and the per-sample copies of the parameter vector.
 */
#include <stdint.h>
#include <string.h>

typedef long long int casadi_int;
typedef int (*casadi_fun)(const double **arg, double **res, casadi_int *iw, double *w,
                          int mem);

/* The fixed context of one compiled function, as 64-bit words: ctx[0] the function's
 * address, ctx[1] n_p (parameters), ctx[2] n_packed (outputs), then the addresses of
 * pos (int64, n_packed columns of the row), and of the work arrays arg, res, iw, w and
 * v (the sizes packed_work reports; arg, res at least 2 and 1; v n_packed doubles). */
enum { FUN, NP, NPACKED, POS, ARG, RES, IW, WORK, V };

/* m samples at times t; sample i belongs to system which[i], whose parameter vector is
 * row which[i] of P (n_p wide) and whose constant coefficient row is row which[i] of
 * C (width wide). The packed values go to the columns pos of row i of out.
 * Returns 0, or i + 1 when the function failed at sample i. */
int sample_rows(const uint64_t *ctx, int64_t m, const double *t, const int64_t *which,
                const double *P, const double *C, int64_t width, double *out)
{
    casadi_fun f = (casadi_fun)(uintptr_t)ctx[FUN];
    const int64_t n_p = (int64_t)ctx[NP], n_packed = (int64_t)ctx[NPACKED];
    const int64_t *pos = (const int64_t *)(uintptr_t)ctx[POS];
    const double **arg = (const double **)(uintptr_t)ctx[ARG];
    double **res = (double **)(uintptr_t)ctx[RES];
    casadi_int *iw = (casadi_int *)(uintptr_t)ctx[IW];
    double *w = (double *)(uintptr_t)ctx[WORK], *v = (double *)(uintptr_t)ctx[V];
    for (int64_t i = 0; i < m; ++i) {
        const int64_t g = which[i];
        double *row = out + i * width;
        memcpy(row, C + g * width, (size_t)width * sizeof(double));
        arg[0] = t + i;
        arg[1] = P + g * n_p;
        res[0] = v;
        if (f(arg, res, iw, w, 0))
            return (int)(i + 1);
        for (int64_t k = 0; k < n_packed; ++k)
            row[pos[k]] = v[k];
    }
    return 0;
}
