/* Exact DTW for quadshake: symmetric1 step pattern, local cost |x[i] - y[j]|, no window.
 *
 *     D[i][j] = |x[i] - y[j]| + min(D[i-1][j-1], D[i-1][j], D[i][j-1]),   D[-1][-1] = 0.
 *
 * Cells on one anti-diagonal i + j = d depend only on diagonals d-1 and d-2, so the inner loop
 * has no loop-carried dependency and the compiler vectorizes it. Every cell is computed with the
 * same floating-point operations as the textbook row scan, so the result is bit-for-bit equal
 * to it (and to the numpy fallback in dtw.py, which walks the same diagonals).
 *
 * With want_len != 0 the kernel also carries L[i][j], the number of cells on the optimal path to
 * (i, j), choosing among equal-cost predecessors in the fixed order diagonal, then (i-1, j),
 * then (i, j-1) (a predecessor replaces the current choice only if strictly cheaper).
 *
 * The rows are processed in strips of QS_BLOCK rows so the diagonal buffers stay in L1 cache;
 * slots next to the valid range hold +inf so the inner loop needs no boundary test. Buffer slot
 * k holds strip row k - 1 (slot 0 is the row above the strip).
 */
#include <math.h>
#include <stdlib.h>

#ifndef QS_BLOCK
#define QS_BLOCK 256
#endif

#if defined(__x86_64__) && defined(__GNUC__) && !defined(QS_NO_CLONES)
#define QS_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QS_CLONES
#endif

QS_CLONES static void diag_cost(const double *restrict x, const double *restrict yr, long lo,
                                long hi, const double *restrict d2, const double *restrict d1,
                                double *restrict d0)
{
    for (long i = lo; i <= hi; ++i) {
        double diag = d2[i];
        double up = d1[i];
        double left = d1[i + 1];
        double best = up < diag ? up : diag;
        best = left < best ? left : best;
        d0[i + 1] = fabs(x[i] - yr[i]) + best;
    }
}

QS_CLONES static void diag_cost_len(const double *restrict x, const double *restrict yr, long lo,
                                    long hi, const double *restrict d2, const double *restrict d1,
                                    double *restrict d0, const double *restrict l2,
                                    const double *restrict l1, double *restrict l0)
{
    for (long i = lo; i <= hi; ++i) {
        double diag = d2[i], ldiag = l2[i];
        double up = d1[i], lup = l1[i];
        double left = d1[i + 1], lleft = l1[i + 1];
        double best = up < diag ? up : diag;
        double blen = up < diag ? lup : ldiag;
        double best2 = left < best ? left : best;
        double blen2 = left < best ? lleft : blen;
        d0[i + 1] = fabs(x[i] - yr[i]) + best2;
        l0[i + 1] = blen2 + 1.0;
    }
}

/* Returns 0 on success, -1 if memory could not be allocated, -2 on empty input. */
int qs_dtw(const double *x, long n, const double *y, long m, int want_len, double *out_cost,
           double *out_len)
{
    if (n <= 0 || m <= 0)
        return -2;
    long w = QS_BLOCK + 2;
    double *buf = malloc(sizeof(double) * (size_t)(3 * m + 6 * w));
    if (!buf)
        return -1;
    double *yr = buf, *top = buf + m, *ltop = buf + 2 * m;
    double *dd[3], *ll[3];
    for (int k = 0; k < 3; ++k) {
        dd[k] = buf + 3 * m + k * w;
        ll[k] = buf + 3 * m + (3 + k) * w;
    }
    /* y reversed, so that y[j] along a diagonal is read with increasing addresses */
    for (long j = 0; j < m; ++j) {
        yr[j] = y[m - 1 - j];
        top[j] = INFINITY;
        ltop[j] = INFINITY;
    }
    for (long r0 = 0; r0 < n; r0 += QS_BLOCK) {
        long ns = n - r0 < QS_BLOCK ? n - r0 : QS_BLOCK;
        for (int k = 0; k < 3; ++k)
            for (long i = 0; i < w; ++i) {
                dd[k][i] = INFINITY;
                ll[k][i] = INFINITY;
            }
        /* local diagonal -2 holds cell (r0 - 1, -1): the virtual origin for the first strip */
        dd[0][0] = r0 == 0 ? 0.0 : INFINITY;
        ll[0][0] = r0 == 0 ? 0.0 : INFINITY;
        const double *xs = x + r0;
        long last = ns + m - 2;
        for (long d = 0; d <= last; ++d) {
            double *d2 = dd[d % 3], *d1 = dd[(d + 1) % 3], *d0 = dd[(d + 2) % 3];
            double *l2 = ll[d % 3], *l1 = ll[(d + 1) % 3], *l0 = ll[(d + 2) % 3];
            long lo = d - m + 1 > 0 ? d - m + 1 : 0;
            long hi = d < ns - 1 ? d : ns - 1;
            /* the cell above the strip on diagonal d - 1 is (r0 - 1, d) */
            d1[0] = d < m ? top[d] : INFINITY;
            l1[0] = d < m ? ltop[d] : INFINITY;
            const double *yro = yr + (m - 1 - d);
            if (want_len)
                diag_cost_len(xs, yro, lo, hi, d2, d1, d0, l2, l1, l0);
            else
                diag_cost(xs, yro, lo, hi, d2, d1, d0);
            d0[lo] = INFINITY;
            d0[hi + 2] = INFINITY;
            l0[lo] = INFINITY;
            l0[hi + 2] = INFINITY;
            if (hi == ns - 1) { /* the strip's last row becomes the next strip's top */
                top[d - hi] = d0[ns];
                ltop[d - hi] = l0[ns];
            }
        }
    }
    *out_cost = top[m - 1];
    *out_len = want_len ? ltop[m - 1] : NAN;
    free(buf);
    return 0;
}
