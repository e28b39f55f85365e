/* Step matrices of s-stage Gauss-Legendre collocation on a first-order system
 * M x' + D x = 0 (PeriodicSystem.first_order: M = I, D = -A), state x.
 *
 * The coefficients of node i = 0..s-1 of step b are row b*s + i of C (row length ld):
 * M, D row-major at offsets 0, n*n (the K block is not read). The step is taken for the
 * states idx[0..nb) (all n, or a group whose equations do not involve the others):
 *   G[(i,p),(k,q)] = [i==k] M_i[p,q] + h A[i,k] D_i[p,q],   R[(i,p), :] = -D_i[p,:]
 *   acc = G^-1 R (s*nb x nb),   Phi = I + h sum_i b[i] acc_i,
 * and X[idx, :] <- Phi X[idx, :] for the n x n product X (the velocity block of the
 * second-order step of floquet_kernels.c with K = 0). The tableau T holds A (s*s), A^2
 * (s*s), c (s), bA (s), b (s), row-major. W is workspace of N x (N + nb) + nb^2 + nb n
 * doubles (N = s nb). *peak is raised to the largest sum of squares of the rows idx of X
 * after any step.
 *
 * A file of its own: added to floquet_kernels.c, it made the engine's second-order steps
 * 8-10 % slower (the same code, laid out differently; measured A/B), so that file stays
 * as it was. The elimination is the same as there (partial pivoting, as dgesv).
 */
#include <math.h>
#include <string.h>

static inline __attribute__((always_inline)) void
back_substitute(double *restrict W, const int N, const int L, const int m)
{
    for (int i = N - 1; i >= 0; --i) {
        double *restrict ri = W + (long)i * L;
        double *restrict xi = ri + N;
        for (int j = i + 1; j < N; ++j) {
            const double a = ri[j];
            const double *restrict xj = W + (long)j * L + N;
            for (int c = 0; c < m; ++c) xi[c] -= a * xj[c];
        }
        const double inv = 1.0 / ri[i];
        for (int c = 0; c < m; ++c) xi[c] *= inv;
    }
}

static inline __attribute__((always_inline)) int
solve_stage(double *restrict W, const int N, const int L, const int mb)
{
    for (int k = 0; k < N; ++k) {
        int piv = k;
        double best = fabs(W[(long)k * L + k]);
        for (int i = k + 1; i < N; ++i) {
            const double v = fabs(W[(long)i * L + k]);
            if (v > best) { best = v; piv = i; }
        }
        if (best == 0.0) return 0;
        double *restrict rk = W + (long)k * L;
        if (piv != k) {
            double *restrict rp = W + (long)piv * L;
            for (int j = k; j < L; ++j) { const double t = rk[j]; rk[j] = rp[j]; rp[j] = t; }
        }
        const double inv = 1.0 / rk[k];
        /* from a multiple of 4: the columns <= k of these rows are not read again */
        const int j0 = (k + 1) & ~3;
        for (int i = k + 1; i < N; ++i) {
            double *restrict ri = W + (long)i * L;
            const double l = ri[k] * inv;
            if (l == 0.0) continue;
            for (int j = j0; j < L; ++j) ri[j] -= l * rk[j];
        }
    }
    back_substitute(W, N, L, mb);
    return 1;
}

static int
first_steps(const int B, const int s, const int n, const int nb, const int *restrict idx,
            const double *restrict C, const int ld, const double *restrict T, const double h,
            double *restrict X, double *restrict W, double *restrict peak)
{
    const int N = s * nb, mb = nb, L = N + mb, nn = n * n, m = n;
    const double *A = T, *bw = T + 2 * s * s + 2 * s;
    double *restrict P = W + (long)N * L, *restrict Y = P + mb * mb;
    for (int b = 0; b < B; ++b) {
        for (int i = 0; i < s; ++i) {
            const double *Mi = C + ((long)b * s + i) * ld, *Di = Mi + nn;
            for (int p = 0; p < nb; ++p) {
                const int pr = idx[p] * n;
                double *row = W + (long)(i * nb + p) * L;
                for (int k = 0; k < s; ++k) {
                    const double a = h * A[i * s + k];
                    double *dst = row + k * nb;
                    for (int q = 0; q < nb; ++q) dst[q] = a * Di[pr + idx[q]];
                }
                for (int q = 0; q < nb; ++q) {
                    row[i * nb + q] += Mi[pr + idx[q]];
                    row[N + q] = -Di[pr + idx[q]];
                }
            }
        }
        if (!solve_stage(W, N, L, mb)) return b + 1;
        memset(P, 0, sizeof(double) * mb * mb);
        for (int p = 0; p < nb; ++p) P[p * mb + p] = 1.0;
        for (int i = 0; i < s; ++i) {
            const double wv = h * bw[i];
            for (int p = 0; p < nb; ++p) {
                const double *restrict x = W + (long)(i * nb + p) * L + N;
                double *restrict row = P + p * mb;
                for (int c = 0; c < mb; ++c) row[c] += wv * x[c];
            }
        }
        for (int r = 0; r < mb; ++r) {
            double *restrict y = Y + r * m;
            for (int c = 0; c < m; ++c) y[c] = 0.0;
            for (int k = 0; k < mb; ++k) {
                const double a = P[r * mb + k];
                const double *restrict x = X + idx[k] * m;
                for (int c = 0; c < m; ++c) y[c] += a * x[c];
            }
        }
        double size = 0.0;
        for (int r = 0; r < mb; ++r) {
            memcpy(X + idx[r] * m, Y + r * m, sizeof(double) * m);
            for (int c = 0; c < m; ++c) size += Y[r * m + c] * Y[r * m + c];
        }
        if (size > *peak) *peak = size;
    }
    return 0;
}

/* gauss_segments for first-order systems: X + g * n * n the running products (n x n). */
int gauss_first_segments(int nseg, const int *restrict steps, const double *restrict h, int s,
                         int n, int nb, const int *restrict idx, const double *restrict C,
                         int ld, const double *restrict T, double *restrict X,
                         double *restrict W, double *restrict peak)
{
    long row = 0, done = 0;
    for (int g = 0; g < nseg; ++g) {
        const int bad = first_steps(steps[g], s, n, nb, idx, C + row * ld, ld, T, h[g],
                                    X + (long)g * n * n, W, peak + g);
        if (bad) return (int)(done + bad);
        row += (long)steps[g] * s;
        done += steps[g];
    }
    return 0;
}
