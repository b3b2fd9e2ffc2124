/* A hand-written kernel for rules/fuzzy_pi.fz (Table 1): the limit the generated C is measured
 * against in benchmarks/compile.py. It uses everything known about this one system: both inputs
 * and both outputs are uniform partitions of 7 triangles on their range, so at most two terms of
 * an input are non-zero (the segment of x and the next), at most 4 of the 49 rules fire, and
 * on each interval between two output peaks the aggregate max(min(a, 1 - u), min(b, u)) has a
 * closed-form area and moment by inclusion-exclusion (max(F, G) = F + G - min(F, G)). The
 * benchmark checks its results against the engine before timing it. */
#include <stddef.h>

typedef struct { double e, ed; } fz_limit_in;
typedef struct { double dKp, dKi; } fz_limit_out;

/* Table 1, rows e = NB..PB, columns ed = NB..PB, terms NB..PB = 0..6 */
static const unsigned char DKP[7][7] = {
    {6, 6, 5, 5, 4, 3, 3}, {6, 6, 5, 4, 4, 3, 2}, {5, 5, 5, 4, 4, 3, 2}, {5, 5, 4, 3, 2, 1, 1},
    {4, 4, 3, 2, 2, 1, 1}, {4, 3, 2, 1, 1, 1, 0}, {3, 3, 1, 1, 1, 0, 0}};
static const unsigned char DKI[7][7] = {
    {0, 0, 1, 1, 2, 3, 3}, {0, 0, 1, 2, 2, 3, 3}, {0, 1, 2, 2, 3, 4, 4}, {1, 1, 2, 3, 4, 5, 5},
    {1, 2, 3, 4, 4, 5, 6}, {3, 3, 4, 4, 5, 6, 6}, {3, 3, 4, 5, 5, 6, 6}};

/* segment k in 0..5 of x in [-1, 1] and the degrees of terms k and k + 1 */
static void degrees(double x, int *k, double *lo, double *hi)
{
    double u;
    x = x < -1.0 ? -1.0 : (x > 1.0 ? 1.0 : x);
    u = (x + 1.0) * 3.0;
    *k = (int)u;
    if (*k > 5) *k = 5;
    u -= *k;
    *lo = 1.0 - u;
    *hi = u;
}

#include "partition_centroid.h"

void fz_limit_eval_batch(const fz_limit_in *in, fz_limit_out *out, long n)
{
    long i;
    for (i = 0; i < n; i++) {
        double hp[7] = {0, 0, 0, 0, 0, 0, 0}, hi_[7] = {0, 0, 0, 0, 0, 0, 0}, d0[2], d1[2];
        int k0, k1, a, b;
        if (in[i].e != in[i].e || in[i].ed != in[i].ed) {
            out[i].dKp = out[i].dKi = 0.0;
            continue;
        }
        degrees(in[i].e, &k0, &d0[0], &d0[1]);
        degrees(in[i].ed, &k1, &d1[0], &d1[1]);
        for (a = 0; a < 2; a++) {
            for (b = 0; b < 2; b++) {
                const double w = d0[a] < d1[b] ? d0[a] : d1[b];
                const int p = DKP[k0 + a][k1 + b], q = DKI[k0 + a][k1 + b];
                hp[p] = w > hp[p] ? w : hp[p];
                hi_[q] = w > hi_[q] ? w : hi_[q];
            }
        }
        out[i].dKp = centroid(hp, 7, -0.3, 0.1);
        out[i].dKi = centroid(hi_, 7, -0.06, 0.02);
    }
}
