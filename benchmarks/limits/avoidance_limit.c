/* A hand-written kernel for rules/avoidance.fz (the paper's section 5, 25 rules): the limit the
 * generated C is measured against in benchmarks/compile.py. It uses everything known about this
 * one system:
 * - the five inputs share one Ruspini partition (Far, Middle, Close, breakpoints 0.5, 0.9,
 *   1.3 V): below 0.5 V a sensor is Far with degree 1, above 1.3 V Close with degree 1, and only
 *   between them is any degree fractional (two ramps, Middle = 1 - Far - Close; the ramps as
 *   products by 1/0.4, within rounding of the engine's quotients);
 * - a point where no sensor is between 0.5 and 1.3 V (a fifth of the uniform points) has only
 *   degrees 0 and 1, so its outputs are one of 2^5 constants, one per pattern of Close
 *   sensors: computed once per batch by the general path and looked up;
 * - the rules written out with min/max, branch-free (SSE2's min/max where there is SSE2);
 * - the three outputs are uniform partitions of triangles: the max-min centroid in closed
 *   form per interval between two peaks (by inclusion-exclusion, the polynomials expanded:
 *   area a - a^2/2 + b - b^2/2 - m + m^2, moment a/2 - a^2/2 + a^3/6 + b/2 - b^3/6 - m/2 +
 *   m^2/2 with m = min(a, b, 1/2)).
 * The benchmark checks its results against the engine (1e-9 of each range) before timing it. */
#include <stddef.h>

typedef struct { double IR1, IR2, IR3, IR8, IR9; } fz_limit_in;
typedef struct { double Vxob, Vyob, Omegaob; } fz_limit_out;

#if defined(__SSE2__)
#include <emmintrin.h>
/* min/max as the SSE2 instructions: compilers turn a ? : on a computed value and a constant
 * into a branch, which random points mispredict */
static double mn(double a, double b) { return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(a), _mm_set_sd(b))); }
static double mx(double a, double b) { return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b))); }
#else
static double mn(double a, double b) { return b < a ? b : a; }
static double mx(double a, double b) { return b > a ? b : a; }
#endif

#define UP(h, w) ((h) = mx((h), (w)))

/* one interval between the peaks of terms t and t + 1 (levels a, b), peaks low + t s apart by s */
#define INTERVAL(a_, b_, t, low, s)                                                             \
    do {                                                                                    \
        const double a = (a_), b = (b_), m = mn(mn(a, b), 0.5);                             \
        const double A = a * (1.0 - 0.5 * a) + b * (1.0 - 0.5 * b) - m * (1.0 - m);         \
        const double U = a * (0.5 + a * (-0.5 + a * (1.0 / 6.0))) +                         \
                         b * (0.5 - b * b * (1.0 / 6.0)) - m * (0.5 - 0.5 * m);             \
        area += A;                                                                          \
        mom += ((low) + (t) * (s)) * A + (s) * U;                                           \
    } while (0)

/* the centroid of max_t min(h_t, tri_t) over 3 or 5 triangles; 0 where nothing fired */
static double centroid3(const double *h, double low, double s)
{
    double area = 0.0, mom = 0.0;
    INTERVAL(h[0], h[1], 0, low, s);
    INTERVAL(h[1], h[2], 1, low, s);
    return area > 0.0 ? mom / area : 0.0;
}

static double centroid5(const double *h, double low, double s)
{
    double area = 0.0, mom = 0.0;
    INTERVAL(h[0], h[1], 0, low, s);
    INTERVAL(h[1], h[2], 1, low, s);
    INTERVAL(h[2], h[3], 2, low, s);
    INTERVAL(h[3], h[4], 3, low, s);
    return area > 0.0 ? mom / area : 0.0;
}

static void general(const double *x, fz_limit_out *out)
{
    double F[5], M[5], C[5], w[25], vx[3] = {0, 0, 0}, vy[5] = {0, 0, 0, 0, 0},
           om[5] = {0, 0, 0, 0, 0};
    int k;
    for (k = 0; k < 5; k++) {
        const double v = mn(mx(x[k], 0.0), 3.1);
        F[k] = mn(mx((0.9 - v) * 2.5, 0.0), 1.0);
        C[k] = mn(mx((v - 0.9) * 2.5, 0.0), 1.0);
        M[k] = 1.0 - F[k] - C[k];
    }
    /* inputs: 0 IR1, 1 IR2, 2 IR3, 3 IR8, 4 IR9 */
    w[0] = mn(mn(C[0], F[1]), F[4]);
    w[1] = mn(mn(F[0], F[3]), C[4]);
    w[2] = mn(mn(F[0], M[3]), C[4]);
    w[3] = mn(mn(M[0], C[1]), F[2]);
    w[4] = mn(mn(F[0], C[3]), M[4]);
    w[5] = mn(mn(mn(mn(C[0], C[1]), M[2]), F[3]), M[4]);
    w[6] = mn(mn(mn(mn(C[0], C[1]), M[2]), M[3]), C[4]);
    w[7] = mn(mn(mn(F[0], M[1]), M[2]), F[4]);
    w[8] = mn(C[1], C[2]);
    w[9] = mn(C[3], F[4]);
    w[10] = mn(C[0], mx(mn(C[1], 1.0 - C[4]), mn(M[1], F[4])));
    w[11] = mn(mn(C[0], C[1]), C[4]);
    w[12] = mn(mn(C[0], 1.0 - C[1]), C[4]);
    w[13] = mn(mn(C[0], 1.0 - C[1]), M[4]);
    w[14] = mn(mn(M[0], F[1]), F[4]);
    w[15] = mn(mn(M[0], 1.0 - F[1]), F[4]);
    w[16] = mn(mn(M[0], F[1]), 1.0 - F[4]);
    w[17] = mn(mn(M[0], C[1]), M[4]);
    w[18] = mn(mn(M[0], M[1]), C[4]);
    w[19] = mn(M[0], mx(mn(M[1], M[4]), mn(C[1], C[4])));
    w[20] = mn(mn(mn(F[0], F[1]), 1.0 - C[3]), F[4]);
    w[21] = mn(mn(F[0], C[3]), C[4]);
    w[22] = mn(mn(F[0], 1.0 - C[3]), M[4]);
    w[23] = mn(mn(mn(F[0], M[1]), 1.0 - M[2]), F[4]);
    w[24] = mn(mn(F[0], C[1]), 1.0 - C[2]);
    /* Vxob: Zero, Forward, ForwardBig */
    UP(vx[0], w[0]); UP(vx[0], w[6]); UP(vx[0], w[10]); UP(vx[0], w[11]); UP(vx[0], w[12]);
    UP(vx[0], w[13]); UP(vx[0], w[17]); UP(vx[0], w[18]); UP(vx[0], w[19]);
    UP(vx[1], w[2]); UP(vx[1], w[3]); UP(vx[1], w[4]); UP(vx[1], w[8]); UP(vx[1], w[9]);
    UP(vx[1], w[14]); UP(vx[1], w[15]); UP(vx[1], w[16]); UP(vx[1], w[21]); UP(vx[1], w[24]);
    UP(vx[2], w[1]); UP(vx[2], w[5]); UP(vx[2], w[7]); UP(vx[2], w[20]); UP(vx[2], w[22]);
    UP(vx[2], w[23]);
    /* Vyob: BackwardBig, Backward, Zero, Forward, ForwardBig */
    UP(vy[0], w[5]); UP(vy[0], w[7]); UP(vy[0], w[10]); UP(vy[0], w[24]);
    UP(vy[1], w[3]); UP(vy[1], w[15]); UP(vy[1], w[17]); UP(vy[1], w[23]);
    UP(vy[2], w[4]); UP(vy[2], w[8]); UP(vy[2], w[11]); UP(vy[2], w[19]); UP(vy[2], w[20]);
    UP(vy[3], w[9]); UP(vy[3], w[14]); UP(vy[3], w[16]); UP(vy[3], w[18]); UP(vy[3], w[22]);
    UP(vy[4], w[0]); UP(vy[4], w[1]); UP(vy[4], w[2]); UP(vy[4], w[6]); UP(vy[4], w[12]);
    UP(vy[4], w[13]); UP(vy[4], w[21]);
    /* Omegaob: NegativeBig, Negative, Zero, Positive, PositiveBig */
    UP(om[0], w[5]); UP(om[0], w[7]); UP(om[0], w[8]); UP(om[0], w[10]); UP(om[0], w[24]);
    UP(om[1], w[15]); UP(om[1], w[17]); UP(om[1], w[23]);
    UP(om[2], w[20]);
    UP(om[3], w[3]); UP(om[3], w[13]); UP(om[3], w[14]); UP(om[3], w[16]); UP(om[3], w[18]);
    UP(om[3], w[22]);
    UP(om[4], w[0]); UP(om[4], w[1]); UP(om[4], w[2]); UP(om[4], w[4]); UP(om[4], w[6]);
    UP(om[4], w[9]); UP(om[4], w[11]); UP(om[4], w[12]); UP(om[4], w[19]); UP(om[4], w[21]);
    out->Vxob = centroid3(vx, 0.0, 0.15);
    out->Vyob = centroid5(vy, -0.3, 0.15);
    out->Omegaob = centroid5(om, -1.0, 0.5);
}

void fz_limit_eval_batch(const fz_limit_in *in, fz_limit_out *out, long n)
{
    fz_limit_out crisp[32];
    long i;
    int code, k;
    for (code = 0; code < 32; code++) {  /* sensor k at 3.1 V (Close) where bit k is set, else 0 V */
        double x[5];
        for (k = 0; k < 5; k++) x[k] = (code >> k) & 1 ? 3.1 : 0.0;
        general(x, &crisp[code]);
    }
    for (i = 0; i < n; i++) {
        const double *x = &in[i].IR1;
        int frac = 0;
        if (x[0] != x[0] || x[1] != x[1] || x[2] != x[2] || x[3] != x[3] || x[4] != x[4]) {
            out[i].Vxob = out[i].Vyob = out[i].Omegaob = 0.0;
            continue;
        }
        code = 0;
        for (k = 0; k < 5; k++) {
            frac |= (x[k] > 0.5) & (x[k] < 1.3);
            code |= (x[k] >= 1.3) << k;
        }
        if (frac) general(x, &out[i]);
        else out[i] = crisp[code];
    }
}
