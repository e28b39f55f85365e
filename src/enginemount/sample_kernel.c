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

/* m samples at times t; sample i belongs to system which[i], whose parameter vector is
 * row which[i] of P (n_p wide) and whose constant coefficient row is row which[i] of
 * C (width wide). The n_packed values go to the columns pos of row i of out. arg, res,
 * iw, w: work arrays of the sizes packed_work reports (arg, res at least 2 and 1).
 * Returns 0, or i + 1 when the function failed at sample i. */
int sample_rows(void *fun, int64_t m, const double *t, const int64_t *which,
                const double *P, int64_t n_p, const double *C, int64_t width,
                const int64_t *pos, int64_t n_packed, double *out, const double **arg,
                double **res, casadi_int *iw, double *w, double *v)
{
    casadi_fun f = (casadi_fun)fun;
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
