/* Step matrices of s-stage Gauss-Legendre collocation on M q'' + D q' + K q = 0.
 *
 * The C twin of the numpy step in enginemount/gauss.py (same equations, same partial
 * pivoting as LAPACK's dgesv, fused so that each step's 48 x 60 working matrix stays in
 * L1 cache). Built and loaded by enginemount.gauss_native; see that module.
 *
 * The coefficients of node i = 0..s-1 of step b are row b*s + i of C (row length ld):
 * M, D, K row-major at offsets 0, n*n, 2*n*n. The step is taken for the DOFs idx[0..nb)
 * (all n, or a group whose equations do not involve the others: the stage system is
 * then the group's own). With M, D, K standing for their idx x idx parts, for each b:
 *   G[(i,p),(k,q)] = [i==k] M_i[p,q] + h A[i,k] D_i[p,q] + h^2 (A^2)[i,k] K_i[p,q]
 *   R[(i,p), 0:n]  = -K_i[p,:]
 *   R[(i,p), n:2n] = -(D_i[p,:] + h c[i] K_i[p,:])
 *   acc = G^-1 R                          (s*n x 2n)
 *   Phi = E + [h^2 sum_i (bA)[i] acc_i ; h sum_i b[i] acc_i],  E = [[I, h I], [0, I]]
 * The tableau T holds A (s*s), A^2 (s*s), c (s), bA (s), b (s), row-major.
 *
 * and X[I, :] <- Phi X[I, :] for the rows I = [idx, n + idx] of the m x m (m = 2n,
 * row-major) product X, so that after the call those rows are those of
 * Phi_{B-1} ... Phi_0 X. W is workspace of N x (N + 2nb) + (2nb)^2 + 2nb m doubles.
 * *peak is raised to the largest sum of squares of the rows I of X after any step (the
 * running product's size, for the round-off floor of the caller).
 *
 * Returns 0, or b + 1 for the first step whose stage matrix has an exactly zero pivot.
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

static inline __attribute__((always_inline)) int
steps_impl(const int B, const int s, const int n, const int nb, const int *restrict idx,
           const double *restrict C, const int ld, const double *restrict T, const double h,
           double *restrict X, double *restrict W, double *restrict peak)
{
    /* the DOFs idx[0..nb) of the n: their equations do not involve the other DOFs */
    const int N = s * nb, mb = 2 * nb, L = N + mb, nn = n * n, m = 2 * n;
    const double *A = T, *A2 = T + s * s, *cn = T + 2 * s * s, *bA = cn + s, *bw = bA + s;
    double *restrict P = W + (long)N * L, *restrict Y = P + mb * mb;
    for (int b = 0; b < B; ++b) {
        /* assemble W = [G | R] */
        for (int i = 0; i < s; ++i) {
            const double *Mi = C + ((long)b * s + i) * ld, *Di = Mi + nn, *Ki = Mi + 2 * nn;
            for (int p = 0; p < nb; ++p) {
                const int pr = idx[p] * n;
                double *row = W + (long)(i * nb + p) * L;
                for (int k = 0; k < s; ++k) {
                    const double a = h * A[i * s + k], a2 = h * h * A2[i * s + k];
                    double *dst = row + k * nb;
                    for (int q = 0; q < nb; ++q)
                        dst[q] = a * Di[pr + idx[q]] + a2 * Ki[pr + idx[q]];
                }
                for (int q = 0; q < nb; ++q) {
                    row[i * nb + q] += Mi[pr + idx[q]];
                    row[N + q] = -Ki[pr + idx[q]];
                    row[N + nb + q] = -(Di[pr + idx[q]] + h * cn[i] * Ki[pr + idx[q]]);
                }
            }
        }
        /* Gaussian elimination with partial pivoting on [G | R], then back
         * substitution: the solution overwrites the R block (constant sizes for the
         * common widths let the compiler unroll and keep rows in registers) */
        const int ok = solve_stage(W, N, L, mb);
        if (!ok) return b + 1;
        /* Phi = E + weighted sums of the stage accelerations (mb x mb) */
        memset(P, 0, sizeof(double) * mb * mb);
        for (int p = 0; p < nb; ++p) {
            P[p * mb + p] = 1.0;
            P[p * mb + nb + p] = h;
            P[(nb + p) * mb + nb + p] = 1.0;
        }
        for (int i = 0; i < s; ++i) {
            const double wq = h * h * bA[i], wv = h * bw[i];
            for (int p = 0; p < nb; ++p) {
                const double *restrict x = W + (long)(i * nb + p) * L + N;
                double *restrict top = P + p * mb, *restrict bot = P + (nb + p) * mb;
                for (int c = 0; c < mb; ++c) {
                    top[c] += wq * x[c];
                    bot[c] += wv * x[c];
                }
            }
        }
        /* rows I = [idx, n + idx] of X: X[I, :] <- Phi X[I, :] */
        for (int r = 0; r < mb; ++r) {
            double *restrict y = Y + r * m;
            for (int c = 0; c < m; ++c) y[c] = 0.0;
            for (int k = 0; k < mb; ++k) {
                const double a = P[r * mb + k];
                const int xr = k < nb ? idx[k] : n + idx[k - nb];
                const double *restrict x = X + xr * m;
                for (int c = 0; c < m; ++c) y[c] += a * x[c];
            }
        }
        double size = 0.0;
        for (int r = 0; r < mb; ++r) {
            const int xr = r < nb ? idx[r] : n + idx[r - nb];
            memcpy(X + xr * m, Y + r * m, sizeof(double) * m);
            for (int c = 0; c < m; ++c) size += Y[r * m + c] * Y[r * m + c];
        }
        if (size > *peak) *peak = size;
    }
    return 0;
}

int gauss_steps(int B, int s, int n, int nb, const int *restrict idx,
                const double *restrict C, int ld, const double *restrict T, double h,
                double *restrict X, double *restrict W, double *restrict peak)
{
    /* constant sizes for the common cases (8 stages, the 6-DOF engine and its groups of
     * 6, 3, 2 and 1 DOFs) let the compiler unroll the small loops and keep rows in
     * registers: 35-40 % less time per step than the same code with run-time sizes,
     * bit-identical results (measured A/B in one process) */
    if (s == 8 && n == 6) {
        switch (nb) {
        case 6: return steps_impl(B, 8, 6, 6, idx, C, ld, T, h, X, W, peak);
        case 3: return steps_impl(B, 8, 6, 3, idx, C, ld, T, h, X, W, peak);
        case 2: return steps_impl(B, 8, 6, 2, idx, C, ld, T, h, X, W, peak);
        case 1: return steps_impl(B, 8, 6, 1, idx, C, ld, T, h, X, W, peak);
        }
    }
    if (s == 8) {
        switch (nb) {
        case 6: return steps_impl(B, 8, n, 6, idx, C, ld, T, h, X, W, peak);
        case 3: return steps_impl(B, 8, n, 3, idx, C, ld, T, h, X, W, peak);
        case 2: return steps_impl(B, 8, n, 2, idx, C, ld, T, h, X, W, peak);
        case 1: return steps_impl(B, 8, n, 1, idx, C, ld, T, h, X, W, peak);
        }
    }
    return steps_impl(B, s, n, nb, idx, C, ld, T, h, X, W, peak);
}

/* out[r] = tr(M_r^-1 D_r) for each row r of C, by Gaussian elimination with partial
 * pivoting on [M_r | D_r] (n x 2n, workspace W of 2 n^2 doubles).
 * Returns 0, or r + 1 for the first row whose M has an exactly zero pivot. */
int trace_md(int rows, int n, const double *restrict C, int ld, double *restrict out,
             double *restrict W)
{
    const int L = 2 * n, nn = n * n;
    for (int r = 0; r < rows; ++r) {
        const double *Mr = C + (long)r * ld, *Dr = Mr + nn;
        for (int i = 0; i < n; ++i) {
            memcpy(W + i * L, Mr + i * n, sizeof(double) * n);
            memcpy(W + i * L + n, Dr + i * n, sizeof(double) * n);
        }
        for (int k = 0; k < n; ++k) {
            int piv = k;
            double best = fabs(W[k * L + k]);
            for (int i = k + 1; i < n; ++i) {
                const double v = fabs(W[i * L + k]);
                if (v > best) { best = v; piv = i; }
            }
            if (best == 0.0) return r + 1;
            double *restrict rk = W + k * L;
            if (piv != k) {
                double *restrict rp = W + piv * L;
                for (int j = k; j < L; ++j) { const double t = rk[j]; rk[j] = rp[j]; rp[j] = t; }
            }
            const double inv = 1.0 / rk[k];
            for (int i = k + 1; i < n; ++i) {
                double *restrict ri = W + i * L;
                const double l = ri[k] * inv;
                for (int j = k + 1; j < L; ++j) ri[j] -= l * rk[j];
            }
        }
        /* back substitution; only the diagonal of M^-1 D is needed: column i, row i */
        for (int i = n - 1; i >= 0; --i) {
            double *restrict ri = W + i * L;
            for (int c = 0; c < n; ++c) {
                double v = ri[n + c];
                for (int j = i + 1; j < n; ++j) v -= ri[j] * W[j * L + n + c];
                ri[n + c] = v / ri[i];
            }
        }
        double tr = 0.0;
        for (int i = 0; i < n; ++i) tr += W[i * L + n + i];
        out[r] = tr;
    }
    return 0;
}

/* Several monodromies at once: segment g has steps[g] steps of length h[g], its nodes the
 * next steps[g] * s rows of C, and its running product X + g * m * m (in/out); peak[g]
 * (in/out) is raised as in steps_impl. Returns 0, or the 1-based global step index of the
 * first zero pivot. */
int gauss_segments(int nseg, const int *restrict steps, const double *restrict h, int s,
                   int n, int nb, const int *restrict idx, const double *restrict C, int ld,
                   const double *restrict T, double *restrict X, double *restrict W,
                   double *restrict peak)
{
    const int m = 2 * n;
    long row = 0, done = 0;
    for (int g = 0; g < nseg; ++g) {
        const int bad = gauss_steps(steps[g], s, n, nb, idx, C + row * ld, ld, T, h[g],
                                    X + (long)g * m * m, W, peak + g);
        if (bad) return (int)(done + bad);
        row += (long)steps[g] * s;
        done += steps[g];
    }
    return 0;
}

/* The screening half of enginemount.system.check_mass, per row r of C: dmin[r], dmax[r]
 * the smallest and largest diagonal entry of the Cholesky factor of M_r, or dmin[r] = -1
 * when an entry of [M, D, K, F] (the first 3 n^2 + n of the row) is not finite, M_r is
 * not symmetric to 1e-12 (relative to both entries) or not positive definite. The
 * caller compares dmin^2 with rtol * max(dmax)^2 and leaves anything else to the full
 * check (which names the problem). W: workspace of n^2 doubles. */
void mass_screen(int rows, int n, const double *restrict C, int ld, double *restrict dmin,
                 double *restrict dmax, double *restrict W)
{
    const int nn = n * n, width = 3 * nn + n;
    for (int r = 0; r < rows; ++r) {
        const double *row = C + (long)r * ld;
        int ok = 1;
        for (int j = 0; j < width; ++j) ok &= isfinite(row[j]) != 0;
        for (int p = 0; p < n && ok; ++p)
            for (int q = p + 1; q < n; ++q)
                if (fabs(row[p * n + q] - row[q * n + p]) >
                    1e-12 * fmin(fabs(row[p * n + q]), fabs(row[q * n + p]))) {
                    ok = 0;
                    break;
                }
        double lo = INFINITY, hi = 0.0;
        if (ok) {
            memcpy(W, row, sizeof(double) * nn);
            for (int j = 0; j < n && ok; ++j) {
                double d = W[j * n + j];
                for (int k = 0; k < j; ++k) d -= W[j * n + k] * W[j * n + k];
                if (!(d > 0.0)) { ok = 0; break; }
                d = sqrt(d);
                W[j * n + j] = d;
                if (d < lo) lo = d;
                if (d > hi) hi = d;
                for (int i = j + 1; i < n; ++i) {
                    double v = W[i * n + j];
                    for (int k = 0; k < j; ++k) v -= W[i * n + k] * W[j * n + k];
                    W[i * n + j] = v / d;
                }
            }
        }
        dmin[r] = ok ? lo : -1.0;
        dmax[r] = ok ? hi : 0.0;
    }
}

/* out[g * width + j] = max |C[r, j]| over the rows r of segment g (segment g has
 * rows[g] consecutive rows), j < width; NaN where an entry is not finite. W: workspace
 * of width doubles. */
void segment_peaks(int nseg, const int *restrict rows, int width, const double *restrict C,
                   int ld, double *restrict out, double *restrict W)
{
    long r = 0;
    for (int g = 0; g < nseg; ++g) {
        double *restrict o = out + (long)g * width, *restrict nf = W;
        for (int j = 0; j < width; ++j) { o[j] = 0.0; nf[j] = 0.0; }
        for (int k = 0; k < rows[g]; ++k, ++r) {
            const double *restrict x = C + r * ld;
            for (int j = 0; j < width; ++j) {
                const double v = fabs(x[j]);
                o[j] = v > o[j] ? v : o[j];
                nf[j] += 0.0 * x[j];          /* NaN once an entry is NaN or infinite */
            }
        }
        for (int j = 0; j < width; ++j)
            if (nf[j] != 0.0) o[j] = NAN;
    }
}
