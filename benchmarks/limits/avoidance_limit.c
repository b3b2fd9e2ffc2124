/* A hand-written kernel for rules/avoidance.fz (the paper's section 5, 25 rules), timed beside
 * the generated C in benchmarks/compile.py. It is not a limit: it measured 1.26x slower than
 * the generated code on this machine, and shows what a direct hand translation costs. It uses everything known about
 * this one system: the five inputs share one Ruspini partition (Far, Middle, Close with
 * breakpoints 0.5, 0.9, 1.3 V), so each input costs two clamped ramps and Middle = 1 - Far -
 * Close; the rules are written out with min/max; the three outputs are uniform partitions of
 * triangles, whose max-min centroid has a closed form (partition_centroid.h). The benchmark
 * checks its results against the engine (1e-9 of each range) before timing it. */
#include <stddef.h>

#include "partition_centroid.h"

typedef struct { double IR1, IR2, IR3, IR8, IR9; } fz_limit_in;
typedef struct { double Vxob, Vyob, Omegaob; } fz_limit_out;

static double clamp01(double v) { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }
static double mn(double a, double b) { return b < a ? b : a; }
static double mx(double a, double b) { return b > a ? b : a; }

#define UP(h, w) ((h) = (w) > (h) ? (w) : (h))

void fz_limit_eval_batch(const fz_limit_in *in, fz_limit_out *out, long n)
{
    long i;
    for (i = 0; i < n; i++) {
        const double *x = &in[i].IR1;
        double F[5], M[5], C[5], w[25], vx[3] = {0, 0, 0}, vy[5] = {0, 0, 0, 0, 0},
               om[5] = {0, 0, 0, 0, 0};
        int k;
        for (k = 0; k < 5; k++) {
            const double v = x[k] < 0.0 ? 0.0 : (x[k] > 3.1 ? 3.1 : x[k]);
            F[k] = clamp01((0.9 - v) / 0.4);
            C[k] = clamp01((v - 0.9) / 0.4);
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
        out[i].Vxob = centroid(vx, 3, 0.0, 0.15);
        out[i].Vyob = centroid(vy, 5, -0.3, 0.15);
        out[i].Omegaob = centroid(om, 5, -1.0, 0.5);
    }
}
