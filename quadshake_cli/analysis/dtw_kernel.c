/* Exact DTW for quadshake: symmetric1 step pattern, local cost |x[i] - y[j]|, no window.
 *
 *     D[i][j] = |x[i] - y[j]| + min(D[i-1][j-1], D[i-1][j], D[i][j-1]),   D[-1][-1] = 0.
 *
 * Cells on one anti-diagonal i + j = d depend only on diagonals d-1 and d-2, so the inner loop
 * has no loop-carried dependency and runs 4 cells per AVX2 vector. Every cell is computed with
 * the same floating-point operations as the textbook row scan (two min, one subtraction, fabs,
 * one addition), so D is bit-for-bit equal to it and to the numpy fallback in dtw.py, which walks
 * the same diagonals. (min(a, b) below is always "a < b ? a : b"; with equal costs it keeps b.)
 *
 * Path length |P| (want_len != 0): every cell records its two comparisons, 2 bits per cell:
 * "(i-1, j) < (i-1, j-1)" and "(i, j-1) < the cheaper of those two". The optimal predecessor is
 * therefore the diagonal, unless (i-1, j) is strictly cheaper; then (i, j-1) if it is strictly
 * cheaper than that choice (ties go diagonal, then (i-1, j), then (i, j-1)). After the sweep the
 * path is walked back from (n-1, m-1) to (0, 0) and its cells counted. Storing one byte per 4 cells
 * costs far less than carrying a length per cell (three more loads, two blends and a store per
 * vector): |P| comes at ~1.2x the cost of D alone instead of ~1.9x.
 * Code layout: per diagonal, byte k/4 holds cell k (k = row - first valid row) in bit k%4 (first
 * comparison) and bit 4 + k%4 (second comparison).
 *
 * The rows are processed in strips of QS_BLOCK rows so the diagonal buffers stay in L1 cache;
 * slots next to the valid range hold +inf so the inner loop needs no boundary test. Buffer slot
 * k holds strip row k - 1 (slot 0 is the row above the strip). The vector loop may compute up to
 * 3 cells past the end of a diagonal (reading padding after x and y); those land in slots beyond
 * hi + 2, which no valid cell reads before they are rewritten (slot hi + 2 is reset to +inf).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifndef QS_BLOCK
#define QS_BLOCK 512
#endif
#define QS_PAD 8 /* slack after every buffer for the vector loop's overrun */

typedef void (*diag_fn)(const double *x, const double *yr, long lo, long hi, const double *d2,
                        const double *d1, double *d0, uint8_t *codes);

/* Portable loops (any compiler, any CPU). */
static void diag_cost(const double *restrict x, const double *restrict yr, long lo, long hi,
                      const double *restrict d2, const double *restrict d1, double *restrict d0,
                      uint8_t *codes)
{
    (void)codes;
    for (long i = lo; i <= hi; ++i) {
        double diag = d2[i], up = d1[i], left = d1[i + 1];
        double best = up < diag ? up : diag;
        best = left < best ? left : best;
        d0[i + 1] = fabs(x[i] - yr[i]) + best;
    }
}

static void diag_codes(const double *restrict x, const double *restrict yr, long lo, long hi,
                       const double *restrict d2, const double *restrict d1, double *restrict d0,
                       uint8_t *restrict codes)
{
    memset(codes, 0, (size_t)((hi - lo + 4) / 4));
    for (long i = lo; i <= hi; ++i) {
        double diag = d2[i], up = d1[i], left = d1[i + 1];
        int c1 = up < diag;
        double best = c1 ? up : diag;
        int c2 = left < best;
        best = c2 ? left : best;
        d0[i + 1] = fabs(x[i] - yr[i]) + best;
        long k = i - lo;
        codes[k >> 2] |= (uint8_t)((c1 << (k & 3)) | (c2 << (4 + (k & 3))));
    }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(QS_NO_SIMD)
#define QS_AVX2 1
#include <immintrin.h>

/* _mm256_min_pd(a, b) is a < b ? a : b per lane, exactly the portable loop's choice. */
__attribute__((target("avx2"))) static void diag_cost_avx2(const double *x, const double *yr,
                                                           long lo, long hi, const double *d2,
                                                           const double *d1, double *d0,
                                                           uint8_t *codes)
{
    (void)codes;
    const __m256d sign = _mm256_set1_pd(-0.0);
    for (long i = lo; i <= hi; i += 4) {
        __m256d b = _mm256_min_pd(_mm256_loadu_pd(d1 + i), _mm256_loadu_pd(d2 + i));
        __m256d c = _mm256_min_pd(_mm256_loadu_pd(d1 + i + 1), b);
        __m256d e = _mm256_sub_pd(_mm256_loadu_pd(x + i), _mm256_loadu_pd(yr + i));
        _mm256_storeu_pd(d0 + i + 1, _mm256_add_pd(_mm256_andnot_pd(sign, e), c));
    }
}

/* The same, plus the two comparison masks of 4 cells as one byte (movemask: bit k = lane k). */
__attribute__((target("avx2"))) static void diag_codes_avx2(const double *x, const double *yr,
                                                            long lo, long hi, const double *d2,
                                                            const double *d1, double *d0,
                                                            uint8_t *codes)
{
    const __m256d sign = _mm256_set1_pd(-0.0);
    for (long i = lo; i <= hi; i += 4) {
        __m256d up = _mm256_loadu_pd(d1 + i);
        __m256d left = _mm256_loadu_pd(d1 + i + 1);
        __m256d dg = _mm256_loadu_pd(d2 + i);
        __m256d b = _mm256_min_pd(up, dg);
        __m256d c = _mm256_min_pd(left, b);
        __m256d e = _mm256_sub_pd(_mm256_loadu_pd(x + i), _mm256_loadu_pd(yr + i));
        _mm256_storeu_pd(d0 + i + 1, _mm256_add_pd(_mm256_andnot_pd(sign, e), c));
        int u = _mm256_movemask_pd(_mm256_cmp_pd(up, dg, _CMP_LT_OQ));
        int l = _mm256_movemask_pd(_mm256_cmp_pd(left, b, _CMP_LT_OQ));
        codes[(i - lo) >> 2] = (uint8_t)(u | (l << 4));
    }
}
#endif

/* 1 when this build uses the AVX2 loops on this CPU, else 0 (the portable loops). */
int qs_dtw_simd(void)
{
#ifdef QS_AVX2
    return __builtin_cpu_supports("avx2") ? 1 : 0;
#else
    return 0;
#endif
}

/* Cells of the optimal path, walked back from (n-1, m-1) through the recorded comparisons. */
static long path_length(long n, long m, const uint8_t *codes, const size_t *base)
{
    long stride = QS_BLOCK + m - 1, i = n - 1, j = m - 1, count = 1;
    while (i > 0 || j > 0) {
        long s = i / QS_BLOCK, r = i % QS_BLOCK, d = r + j;
        long lo = d - m + 1 > 0 ? d - m + 1 : 0, k = r - lo;
        unsigned byte = codes[base[s * stride + d] + (size_t)(k >> 2)];
        if ((byte >> (4 + (k & 3))) & 1u) {
            --j; /* (i, j-1) */
        } else if ((byte >> (k & 3)) & 1u) {
            --i; /* (i-1, j) */
        } else {
            --i; /* the diagonal */
            --j;
        }
        ++count;
    }
    return count;
}

/* Returns 0 on success, -1 if memory could not be allocated, -2 on empty input. */
int qs_dtw(const double *x, long n, const double *y, long m, int want_len, double *out_cost,
           double *out_len)
{
    if (n <= 0 || m <= 0)
        return -2;
    long w = QS_BLOCK + 2 + QS_PAD;
    long n_strips = (n + QS_BLOCK - 1) / QS_BLOCK, stride = QS_BLOCK + m - 1;
    double *buf = malloc(sizeof(double) * (size_t)(n + 2 * (m + QS_PAD) + 3 * w));
    uint8_t *codes = NULL;
    size_t *base = NULL;
    if (want_len) { /* one byte per 4 cells of every diagonal, rounded up per diagonal */
        codes = malloc((size_t)n * (size_t)m / 4 + (size_t)n_strips * (size_t)stride + 1);
        base = malloc(sizeof(size_t) * (size_t)n_strips * (size_t)stride);
    }
    if (!buf || (want_len && (!codes || !base))) {
        free(buf);
        free(codes);
        free(base);
        return -1;
    }
    diag_fn step = want_len ? diag_codes : diag_cost;
#ifdef QS_AVX2
    if (qs_dtw_simd())
        step = want_len ? diag_codes_avx2 : diag_cost_avx2;
#endif
    /* x, then y reversed (so y[j] along a diagonal is read with increasing addresses) and
     * padding, then the strip's top row, then the three diagonal buffers; the overrun past x
     * reads y, the overrun past y reads the padding: both only feed cells that are discarded */
    double *xp = buf, *yr = buf + n, *top = yr + m + QS_PAD;
    double *dd[3];
    for (int k = 0; k < 3; ++k)
        dd[k] = top + m + QS_PAD + k * w;
    memcpy(xp, x, sizeof(double) * (size_t)n);
    for (long j = 0; j < m; ++j) {
        yr[j] = y[m - 1 - j];
        top[j] = INFINITY;
    }
    for (long j = m; j < m + QS_PAD; ++j) {
        yr[j] = 0.0;
        top[j] = INFINITY;
    }
    size_t next = 0;
    for (long s = 0; s < n_strips; ++s) {
        long r0 = s * QS_BLOCK;
        long ns = n - r0 < QS_BLOCK ? n - r0 : QS_BLOCK;
        const double *xs = xp + r0;
        for (int k = 0; k < 3; ++k)
            for (long i = 0; i < w; ++i)
                dd[k][i] = INFINITY;
        /* local diagonal -2 holds cell (r0 - 1, -1): the virtual origin for the first strip */
        dd[0][0] = r0 == 0 ? 0.0 : INFINITY;
        long last = ns + m - 2;
        for (long d = 0; d <= last; ++d) {
            double *d2 = dd[d % 3], *d1 = dd[(d + 1) % 3], *d0 = dd[(d + 2) % 3];
            long lo = d - m + 1 > 0 ? d - m + 1 : 0;
            long hi = d < ns - 1 ? d : ns - 1;
            /* the cell above the strip on diagonal d - 1 is (r0 - 1, d) */
            d1[0] = d < m ? top[d] : INFINITY;
            uint8_t *c = NULL;
            if (want_len) {
                base[s * stride + d] = next;
                c = codes + next;
                next += (size_t)((hi - lo + 4) / 4);
            }
            step(xs, yr + (m - 1 - d), lo, hi, d2, d1, d0, c);
            d0[lo] = INFINITY;
            d0[hi + 2] = INFINITY;
            if (hi == ns - 1) /* the strip's last row becomes the next strip's top */
                top[d - hi] = d0[ns];
        }
    }
    *out_cost = top[m - 1];
    *out_len = want_len ? (double)path_length(n, m, codes, base) : NAN;
    free(buf);
    free(codes);
    free(base);
    return 0;
}
