/* A hand-written kernel for rules/fuzzy_pi.fz (Table 1): the limit the generated C is measured
 * against in benchmarks/compile.py. It uses everything known about this one system: both inputs
 * and both outputs are uniform partitions of 7 triangles on their range, so at most two terms of
 * an input are non-zero (the segment of x and the next: the degrees as a product, within
 * rounding of the engine's quotients), exactly 4 of the 49 rules fire, and on each interval
 * between two output peaks the aggregate max(min(a, 1 - u), min(b, u)) has a closed-form area
 * and moment by inclusion-exclusion (max(F, G) = F + G - min(F, G)). The 4 rules' conclusions
 * lie within 4 adjacent terms of dKp and 3 of dKi, so only the 5 (4) intervals around the lowest
 * of them can be non-zero: a window of fixed width, no loop, no branch (SSE2's min/max where
 * there is SSE2: compilers make branches of clamps against constants). The benchmark checks its
 * results against the engine before timing it. */
#include <stddef.h>

#if defined(__SSE2__)
#include <emmintrin.h>
static double mn(double a, double b) { return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(a), _mm_set_sd(b))); }
static double mx(double a, double b) { return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b))); }
#else
static double mn(double a, double b) { return b < a ? b : a; }
static double mx(double a, double b) { return b > a ? b : a; }
#endif

typedef struct { double e, ed; } fz_limit_in;
typedef struct { double dKp, dKi; } fz_limit_out;

/* Table 1, rows e = NB..PB, columns ed = NB..PB, terms NB..PB = 0..6 */
static const unsigned char DKP[7][7] = {
    {6, 6, 5, 5, 4, 3, 3}, {6, 6, 5, 4, 4, 3, 2}, {5, 5, 5, 4, 4, 3, 2}, {5, 5, 4, 3, 2, 1, 1},
    {4, 4, 3, 2, 2, 1, 1}, {4, 3, 2, 1, 1, 1, 0}, {3, 3, 1, 1, 1, 0, 0}};
static const unsigned char DKI[7][7] = {
    {0, 0, 1, 1, 2, 3, 3}, {0, 0, 1, 2, 2, 3, 3}, {0, 1, 2, 2, 3, 4, 4}, {1, 1, 2, 3, 4, 5, 5},
    {1, 2, 3, 4, 4, 5, 6}, {3, 3, 4, 4, 5, 6, 6}, {3, 3, 4, 5, 5, 6, 6}};

/* one interval between the peaks of terms t and t + 1 (levels a, b), in units of the spacing s:
 * area a - a^2/2 + b - b^2/2 - m + m^2, moment about the left peak a/2 - a^2/2 + a^3/6 + b/2 -
 * b^3/6 - m/2 + m^2/2, m = min(a, b, 1/2) */
#define INTERVAL(h, t, low, s)                                                                   \
    do {                                                                                     \
        const double a = (h)[t], b = (h)[(t) + 1], m = mn(mn(a, b), 0.5);                    \
        const double A = a * (1.0 - 0.5 * a) + b * (1.0 - 0.5 * b) - m * (1.0 - m);          \
        const double U = a * (0.5 + a * (-0.5 + a * (1.0 / 6.0))) +                          \
                         b * (0.5 - b * b * (1.0 / 6.0)) - m * (0.5 - 0.5 * m);              \
        area += A;                                                                           \
        mom += ((low) + (t) * (s)) * A + (s) * U;                                            \
    } while (0)

/* the window of `width` intervals that holds every interval touching a term from lo up */
static int window(int lo, int width) { return lo < 1 ? 0 : (lo - 1 > 6 - width ? 6 - width : lo - 1); }

static void degrees(double x, int *k, double *lo, double *hi)
{
    double u = (mn(mx(x, -1.0), 1.0) + 1.0) * 3.0;
    *k = (int)u;
    *k = *k > 5 ? 5 : *k;
    u -= *k;
    *lo = 1.0 - u;
    *hi = u;
}

void fz_limit_eval_batch(const fz_limit_in *in, fz_limit_out *out, long n)
{
    long i;
    for (i = 0; i < n; i++) {
        double hp[7] = {0, 0, 0, 0, 0, 0, 0}, hi_[7] = {0, 0, 0, 0, 0, 0, 0}, d0[2], d1[2];
        double area, mom;
        int k0, k1, a, b, lp = 6, li = 6, t;
        if (in[i].e != in[i].e || in[i].ed != in[i].ed) {
            out[i].dKp = out[i].dKi = 0.0;
            continue;
        }
        degrees(in[i].e, &k0, &d0[0], &d0[1]);
        degrees(in[i].ed, &k1, &d1[0], &d1[1]);
        for (a = 0; a < 2; a++) {
            for (b = 0; b < 2; b++) {
                const double w = mn(d0[a], d1[b]);
                const int p = DKP[k0 + a][k1 + b], q = DKI[k0 + a][k1 + b];
                hp[p] = mx(hp[p], w);
                hi_[q] = mx(hi_[q], w);
                lp = p < lp ? p : lp;
                li = q < li ? q : li;
            }
        }
        area = mom = 0.0;
        t = window(lp, 5);
        INTERVAL(hp, t, -0.3, 0.1);
        INTERVAL(hp, t + 1, -0.3, 0.1);
        INTERVAL(hp, t + 2, -0.3, 0.1);
        INTERVAL(hp, t + 3, -0.3, 0.1);
        INTERVAL(hp, t + 4, -0.3, 0.1);
        out[i].dKp = area > 0.0 ? mom / area : 0.0;
        area = mom = 0.0;
        t = window(li, 4);
        INTERVAL(hi_, t, -0.06, 0.02);
        INTERVAL(hi_, t + 1, -0.06, 0.02);
        INTERVAL(hi_, t + 2, -0.06, 0.02);
        INTERVAL(hi_, t + 3, -0.06, 0.02);
        out[i].dKi = area > 0.0 ? mom / area : 0.0;
    }
}
