/* The lockstep simulator's step in C: sensing, collision, stop checks, actuation, integration.
 *
 * The same formulas, in the same order, with the same IEEE double operations as the numpy loop
 * of fuzzydsl/sim/batch.py (_step_numpy), one robot at a time: +, -, *, / and sqrt are exactly
 * rounded either way; sin, cos, hypot, log and fmod are the C library's, which numpy calls for
 * float64 too; minima, maxima, clips and numpy's interp, remainder and SplitMix64 are written out
 * below with numpy's semantics. Compiled with -ffp-contract=off (no fused multiply-add) and
 * without sin/cos builtins (no sincos fusion). tests/sim/test_step_kernel.py checks this file
 * against the numpy loop bit for bit.
 *
 * Layouts (row-major, one row per live robot): see the index constants below and
 * fuzzydsl/sim/step_native.py, which owns the arrays. A finished robot (ist[FINISHED]) is skipped.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdint.h>

/* Threads for the per-robot loops below (set by the caller, fz_sim_set_threads): robots are
 * independent and each thread steps its own contiguous share of rows, so the results do not
 * depend on the count. */
static long threads_wanted = 1, share_override = 0;
/* t threads at most; share > 0: at least that many rows per thread in every loop (tests),
 * else each loop's own minimum (a share must outweigh starting a thread) */
void fz_sim_set_threads(long t, long share) { threads_wanted = t < 1 ? 1 : t; share_override = share; }
static long threads_for(long n, long min_share) {
    long ms = share_override > 0 ? share_override : min_share;
    long T = threads_wanted < n / ms ? threads_wanted : n / ms;
    return T > 16 ? 16 : T < 1 ? 1 : T;
}

typedef void (*range_fn)(void *arg, long lo, long hi);
typedef struct { range_fn fn; void *arg; long lo, hi; } share_t;
static void *share_run(void *p) { share_t *s = (share_t *)p; s->fn(s->arg, s->lo, s->hi); return 0; }

/* fn(arg, lo, hi) over [0, n) in shares of at least min_share rows, one thread each */
static void parallel_for(long n, long min_share, range_fn fn, void *arg) {
    long T = threads_for(n, min_share);
    if (T <= 1) { fn(arg, 0, n); return; }
    share_t sh[16];
    pthread_t tid[16];
    long started = 1;
    for (long t = 0; t < T; t++) sh[t] = (share_t){fn, arg, n * t / T, n * (t + 1) / T};
    for (long t = 1; t < T; t++, started++)
        if (pthread_create(&tid[t], 0, share_run, &sh[t]) != 0) break;
    fn(arg, sh[0].lo, sh[0].hi);
    for (long t = started; t < T; t++) fn(arg, sh[t].lo, sh[t].hi);  /* a thread that could not start */
    for (long t = 1; t < started; t++) pthread_join(tid[t], 0);
}

/* global doubles G[] */
enum { G_BODY, G_DT, G_REACH, G_MAXR, G_RPM, G_ALIN, G_AANG, G_STALL, G_FLOOR, G_J = 9, G_F = 18,
       G_HEAD = 27, G_XP = 36 };
/* global ints GI[] */
enum { GI_HAS_RPM, GI_HAS_ALIN, GI_HAS_AANG, GI_WORLD, GI_QLEN, GI_RAYS, GI_C, GI_E, GI_B, GI_NXP,
       GI_LAT };
/* per-robot constants cst[] (doubles) and icst[] (int64) */
enum { C_TX, C_TY, C_TPHI, C_POS_TOL, C_ANG_TOL, C_V_TOL, C_W_TOL, C_WF, C_NOISE = 10, NC = 11 };
enum { I_MAX_STEPS, I_STALL_STEPS, I_STOP_BUMP, I_LATENCY, I_SEED, NIC };
/* per-robot state st[] (doubles) and ist[] (int64) */
enum { S_X, S_Y, S_PHI, S_OX, S_OY, S_OPHI, S_M = 6, S_VO = 9, S_VT = 12, S_WP = 15, S_BEST_POS = 17,
       S_BEST_ANG, S_PATH, S_MIN_CLEAR, S_PEAK_RPM, S_PEAK_ACC, S_PEAK_WACC, S_SEG, NS };
enum { T_REST, T_COLL, T_CONTACT, T_PREV_BUMP, T_FINISHED, NIS };

#define N_IR 9
#define PI_ 3.141592653589793
#define TWO_PI 6.283185307179586

typedef struct {
    const double *circles; const uint8_t *cok;  /* (n, C, 3), (n, C) */
    const double *edges; const uint8_t *eok; const int64_t *epoly;  /* (n, E, 4), (n, E), (n, E) */
    const double *bounds; const uint8_t *bok;  /* (n, B, 3), (n, B) */
} scene_t;

/* one batch's arrays (see fuzzydsl/sim/batch_native.py) */
typedef struct {
    const double *G; const int64_t *GI; const double *cst; const int64_t *icst;
    double *st; int64_t *ist; const double *ray_dir; scene_t s; double *queue;
} sim_t;

/* numpy's minimum / maximum: NaN propagates, else the comparison; equal values (0.0 and -0.0)
 * give the second operand, as numpy does. */
static inline double np_min(double a, double b) { return isnan(a) ? a : isnan(b) ? b : (a < b ? a : b); }
static inline double np_max(double a, double b) { return isnan(a) ? a : isnan(b) ? b : (a > b ? a : b); }
/* np.clip(x, lo, hi): NaN kept; x itself on a tie with a bound (np.clip(-0.0, 0.0, 1.0) is -0.0) */
static inline double np_clip(double x, double lo, double hi) {
    return isnan(x) ? x : x < lo ? lo : x > hi ? hi : x;
}
static inline double np_clip01(double x) { return np_clip(x, 0.0, 1.0); }

/* numpy's float remainder (npy_remainder via npy_divmod), b > 0 here */
static inline double np_mod(double a, double b) {
    double mod = fmod(a, b);
    if (!b) return mod;
    if (mod) { if ((b < 0) != (mod < 0)) mod += b; }
    else mod = copysign(0.0, b);
    return mod;
}
/* runs.wrap: (a + pi) % 2pi - pi. fmod is slow; where its result is known exactly it is not
 * called: x in (0, 2pi) is its own remainder, x in [2pi, 4pi) gives x - 2pi (exact, Sterbenz),
 * x in (-2pi, 0) gives x and numpy then adds 2pi (rounded, as here). */
static inline double wrap(double a) {
    double x = a + PI_, mod;
    if (x > 0.0 && x < TWO_PI) mod = x;
    else if (x >= TWO_PI && x < 2.0 * TWO_PI) mod = x - TWO_PI;
    else if (x < 0.0 && x > -TWO_PI) mod = x + TWO_PI;
    else mod = np_mod(x, TWO_PI);
    return mod - PI_;
}

/* numpy.interp (arr_interp) on the sensor table: x NaN → NaN, below → fp[0], above → fp[-1] */
static double np_interp(double x, const double *xp, const double *fp, long m) {
    if (isnan(x)) return x;
    if (x < xp[0]) return fp[0];
    if (x > xp[m - 1]) return fp[m - 1];
    long lo = 0, hi = m - 1;  /* xp[lo] <= x; find j with xp[j] <= x < xp[j+1], or j = m-1 */
    if (x == xp[m - 1]) return fp[m - 1];
    while (hi - lo > 1) { long mid = (lo + hi) / 2; if (xp[mid] <= x) lo = mid; else hi = mid; }
    long j = lo;
    if (xp[j] == x) return fp[j];
    double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
    double r = slope * (x - xp[j]) + fp[j];
    if (isnan(r)) {
        r = slope * (x - xp[j + 1]) + fp[j + 1];
        if (isnan(r) && fp[j] == fp[j + 1]) r = fp[j];
    }
    return r;
}

/* noise.py: SplitMix64 finaliser */
static inline uint64_t mix(uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
/* noise.standard_normal for one run: channels N_IR */
static void normals(uint64_t seed, long step, double *z) {
    uint64_t base = mix(mix(seed) + (uint64_t)step * (uint64_t)(2 * N_IR + 1));
    double u[2 * N_IR];
    for (int j = 0; j < 2 * N_IR; j++)
        u[j] = ((double)(mix(base + (uint64_t)j) >> 11) + 1.0) * (1.0 / 9007199254740992.0);
    for (int c = 0; c < N_IR; c++)
        z[c] = sqrt(-2.0 * log(u[c])) * cos(TWO_PI * u[N_IR + c]);
}

/* hypot(a, b) compared with t without calling hypot where the sum of squares decides: 1 if
 * hypot(a, b) <= t for certain, 0 if hypot(a, b) > t for certain, -1 if the caller must call
 * hypot. hypot is within an ulp of sqrt(a^2 + b^2) and a*a + b*b within a few ulps of a^2 + b^2,
 * so a relative margin of 1e-12 on the squares is certain; tiny or huge t, NaN and overflow to
 * inf of t*t are left to hypot (a^2 + b^2 = inf with t*t finite is > t for certain). */
static inline int hypot_cmp(double a, double b, double t) {
    double s = a * a + b * b, tt = t * t;
    if (!(tt >= 1e-200 && tt <= 1e300)) return -1;
    if (s <= tt * (1.0 - 1e-12)) return 1;
    if (s >= tt * (1.0 + 1e-12)) return 0;
    return -1;
}
static inline int hypot_le(double a, double b, double t) {
    int c = hypot_cmp(a, b, t);
    return c >= 0 ? c : hypot(a, b) <= t;
}

/* scene._point_segment: distance from p to segment a-b */
static inline double point_segment(double px, double py, double ax, double ay, double bx, double by) {
    double abx = bx - ax, aby = by - ay, apx = px - ax, apy = py - ay;
    double l2 = abx * abx + aby * aby;
    double u = np_clip01((apx * abx + apy * aby) / (l2 > 0.0 ? l2 : 1.0));
    return hypot(apx - u * abx, apy - u * aby);
}
static inline double orient(double ux, double uy, double vx, double vy, double wx, double wy) {
    return (vx - ux) * (wy - uy) - (vy - uy) * (wx - ux);
}
static inline int segments_cross(double ax, double ay, double bx, double by,
                                 double px, double py, double qx, double qy) {
    double d1 = orient(px, py, qx, qy, ax, ay), d2 = orient(px, py, qx, qy, bx, by);
    double d3 = orient(ax, ay, bx, by, px, py), d4 = orient(ax, ay, bx, by, qx, qy);
    return (d1 * d2 < 0.0) && (d3 * d4 < 0.0);
}

/* scene.inside for one point of robot i: inside one of its polygons (even-odd; a polygon's
 * edges are contiguous) */
static int inside(const scene_t *s, long i, long E, double qx, double qy) {
    const double *e = s->edges + i * E * 4;
    const uint8_t *ok = s->eok + i * E;
    const int64_t *pl = s->epoly + i * E;
    int64_t cur = -1;
    int parity = 0;
    for (long j = 0; j < E; j++) {
        if (!ok[j]) continue;
        if (pl[j] != cur) { if (parity) return 1; cur = pl[j]; parity = 0; }
        double x0 = e[4 * j], y0 = e[4 * j + 1], x1 = e[4 * j + 2], y1 = e[4 * j + 3];
        int straddle = (y0 > qy) != (y1 > qy);
        if (!straddle) continue;
        double xc = x0 + (qy - y0) * (x1 - x0) / (y1 - y0);
        if (qx < xc) parity ^= 1;
    }
    return parity;
}

/* scene.raycast for one ray of robot i */
static double raycast(const scene_t *s, long i, long C, long E, double ox, double oy, double dx,
                      double dy, double max_range) {
    double best = INFINITY;
    if (C) {
        const double *c = s->circles + i * C * 3;
        const uint8_t *ok = s->cok + i * C;
        double tmin = INFINITY;
        for (long j = 0; j < C; j++) {
            double ocx = ox - c[3 * j], ocy = oy - c[3 * j + 1];
            double b = ocx * dx + ocy * dy;
            double cc = (ocx * ocx + ocy * ocy) - c[3 * j + 2] * c[3 * j + 2];
            double disc = b * b - cc;
            int hit = disc >= 0.0;
            double sq = sqrt(hit ? disc : 0.0);
            double t0 = -b - sq;
            double t = cc <= 0.0 ? 0.0 : (t0 >= 0.0 ? t0 : INFINITY);
            t = (hit && ok[j]) ? t : INFINITY;
            tmin = np_min(tmin, t);
        }
        best = np_min(best, tmin);
    }
    if (E) {
        const double *e = s->edges + i * E * 4;
        const uint8_t *ok = s->eok + i * E;
        double tmin = INFINITY;
        for (long j = 0; j < E; j++) {
            double sx = e[4 * j + 2] - e[4 * j], sy = e[4 * j + 3] - e[4 * j + 1];
            double denom = dx * sy - dy * sx;
            double wx = e[4 * j] - ox, wy = e[4 * j + 1] - oy;
            double t = (wx * sy - wy * sx) / denom;
            double u = (wx * dy - wy * dx) / denom;
            int good = fabs(denom) > 1e-15 && t >= 0.0 && u >= 0.0 && u <= 1.0 && ok[j];
            tmin = np_min(tmin, good ? t : INFINITY);
        }
        best = np_min(best, tmin);
        if (inside(s, i, E, ox, oy)) best = 0.0;
    }
    return best <= max_range ? best : INFINITY;
}

/* scene.segment_clearance for robot i */
static double segment_clearance(const scene_t *s, long i, long C, long E, double ax, double ay,
                                double bx, double by) {
    double best = INFINITY;
    if (C) {
        const double *c = s->circles + i * C * 3;
        const uint8_t *ok = s->cok + i * C;
        double dmin = INFINITY;
        for (long j = 0; j < C; j++) {
            double d = point_segment(c[3 * j], c[3 * j + 1], ax, ay, bx, by) - c[3 * j + 2];
            dmin = np_min(dmin, ok[j] ? d : INFINITY);
        }
        best = np_min(best, dmin);
    }
    if (E) {
        const double *e = s->edges + i * E * 4;
        const uint8_t *ok = s->eok + i * E;
        double da = INFINITY, db = INFINITY, dm = INFINITY;
        int crosses = 0;
        for (long j = 0; j < E; j++) {
            double px = e[4 * j], py = e[4 * j + 1], qx = e[4 * j + 2], qy = e[4 * j + 3];
            double a = point_segment(ax, ay, px, py, qx, qy);
            double b = point_segment(bx, by, px, py, qx, qy);
            double m = np_min(point_segment(px, py, ax, ay, bx, by), point_segment(qx, qy, ax, ay, bx, by));
            da = np_min(da, ok[j] ? a : INFINITY);
            db = np_min(db, ok[j] ? b : INFINITY);
            dm = np_min(dm, ok[j] ? m : INFINITY);
            if (ok[j] && segments_cross(ax, ay, bx, by, px, py, qx, qy)) crosses = 1;
        }
        int ia = inside(s, i, E, ax, ay), ib = inside(s, i, E, bx, by);
        double sa = ia ? -da : da, sb = ib ? -db : db;
        int touching = crosses || ia || ib;
        best = np_min(best, touching ? np_min(np_min(sa, sb), 0.0) : np_min(np_min(da, db), dm));
    }
    return best;
}

/* True only if no ray from (ox, oy) can give a finite distance in raycast: the robot has no
 * valid polygon edge (a near-parallel edge's t is too ill-conditioned to bound) and each valid
 * circle either lies farther than max_range from the origin, with a margin far above the
 * rounding of t0 = -b - sqrt(b^2 - c) (about 1e-8 m at worst), or lies outside the cone of the
 * rays: the origin outside the circle and the angle between the axis (ux, uy) and the centre
 * more than the cone's half-width plus the circle's half-angle plus 1e-6 rad (ch, sh: cos and
 * sin of the half-width plus that margin, which is far above the rounding of the rays'
 * directions and of b^2 - c, so such a ray's disc is negative). NaN or a negative radius:
 * false. */
static int out_of_range(const scene_t *s, long i, long C, long E, double ox, double oy, double max_range,
                        double ux, double uy, double ch, double sh) {
    const uint8_t *eok = s->eok + i * E;
    for (long j = 0; j < E; j++) if (eok[j]) return 0;
    const double *c = s->circles + i * C * 3;
    const uint8_t *ok = s->cok + i * C;
    for (long j = 0; j < C; j++) {
        if (!ok[j]) continue;
        double rad = c[3 * j + 2], dx = ox - c[3 * j], dy = oy - c[3 * j + 1];
        double lim = max_range + rad + 1e-6, q2 = dx * dx + dy * dy;
        if (!(rad >= 0.0)) return 0;
        if (q2 > lim * lim) continue;
        /* outside the cone: cos(angle to the centre) < cos(half-width + half-angle + margin),
         * i.e. dot < ch * sqrt(q2 - rad^2) - sh * rad (times |q|); q = centre - origin */
        if (!(ch > 0.0) || !(q2 > rad * rad * (1.0 + 1e-9))) return 0;
        double dot = -(dx * ux + dy * uy);
        double bound = ch * sqrt(q2 - rad * rad) - sh * rad;
        if (!(dot < bound - 1e-12 * sqrt(q2))) return 0;
    }
    return 1;
}

static int near(const scene_t *s, long i, long B, double x, double y, double reach) {
    const double *b = s->bounds + i * B * 3;
    const uint8_t *ok = s->bok + i * B;
    for (long j = 0; j < B; j++) {
        double d = hypot(b[3 * j] - x, b[3 * j + 1] - y) - b[3 * j + 2];
        if ((ok[j] ? d : INFINITY) <= reach) return 1;
    }
    return 0;
}

static inline void mat3(const double *A, double a, double b, double c, double *out) {
    out[0] = a * A[0] + b * A[1] + c * A[2];
    out[1] = a * A[3] + b * A[4] + c * A[5];
    out[2] = a * A[6] + b * A[7] + c * A[8];
}
static inline double absmax3(const double *m) { return np_max(np_max(fabs(m[0]), fabs(m[1])), fabs(m[2])); }

/* The segment clearance of the start point (step 0) for every robot. */
void fz_sim_start(long n, const double *G, const int64_t *GI, double *st, const double *circles,
                  const uint8_t *cok, const double *edges, const uint8_t *eok, const int64_t *epoly) {
    scene_t s = {circles, cok, edges, eok, epoly, 0, 0};
    (void)G;
    for (long i = 0; i < n; i++) {
        double *S = st + i * NS;
        S[S_SEG] = segment_clearance(&s, i, GI[GI_C], GI[GI_E], S[S_X], S[S_Y], S[S_X], S[S_Y]);
    }
}

/* One robot's sensing and stop checks (fz_sim_sense, below): ir (9), bump, reason. */
static inline void sense_one(const sim_t *ctx, long i, long k, double *ir, uint8_t *bump_out, int64_t *reason,
                             double *pos_err_out) {
    const double *G = ctx->G;
    const int64_t *GI = ctx->GI;
    const scene_t s = ctx->s;
    const long C = GI[GI_C], E = GI[GI_E], B = GI[GI_B], R = GI[GI_RAYS], nxp = GI[GI_NXP];
    const double body = G[G_BODY], reach = G[G_REACH], maxr = G[G_MAXR];
    const double *xp = G + G_XP, *fp = G + G_XP + nxp, *head = G + G_HEAD;
    const double *cst = ctx->cst, *ray_dir = ctx->ray_dir;
    const int64_t *icst = ctx->icst;
    double *st = ctx->st;
    int64_t *ist = ctx->ist;
    const double *K = cst + i * NC;
    const int64_t *KI = icst + i * NIC;
    double *S = st + i * NS;
    int64_t *T = ist + i * NIS;
    *reason = -1;
    for (int c = 0; c < N_IR; c++) ir[c] = G[G_FLOOR];
    *bump_out = 0;
    if (T[T_FINISHED]) return;  /* frozen: the controller sees a quiet robot */
    const double x = S[S_X], y = S[S_Y], phi = S[S_PHI];
    if (B && near(&s, i, B, x, y, reach)) {
        const double *rd = ray_dir + i * N_IR * R;
        /* the cone's half-width: the largest ray offset from its sensor's axis */
        double hw = 0.0;
        for (int c = 0; c < N_IR; c++)
            for (long r = 0; r < R; r++) hw = np_max(hw, fabs(rd[c * R + r] - head[c]));
        const double ch = cos(hw + 1e-6), sh = sin(hw + 1e-6);
        for (int c = 0; c < N_IR; c++) {
            double a_ax = head[c] + phi;
            double ux = cos(a_ax), uy = sin(a_ax);
            double ox = x + body * ux, oy = y + body * uy;
            double dmin = INFINITY;
            /* every ray of this sensor would give inf: its direction (a cos and a sin per
             * ray, most of the sensing time) is not needed */
            if (!out_of_range(&s, i, C, E, ox, oy, maxr, ux, uy, ch, sh))
            for (long r = 0; r < R; r++) {
                double a_r = rd[c * R + r] + phi;
                double d = raycast(&s, i, C, E, ox, oy, cos(a_r), sin(a_r), maxr);
                dmin = r ? np_min(dmin, d) : d;
            }
            ir[c] = np_interp(isfinite(dmin) ? dmin : maxr, xp, fp, nxp);
        }
    }
    double noise = K[C_NOISE];
    if (noise > 0.0) {
        double z[N_IR];
        normals((uint64_t)KI[I_SEED], k, z);
        for (int c = 0; c < N_IR; c++) ir[c] = np_max(ir[c] * (1.0 + noise * z[c]), 0.0);
    }
    int bump = S[S_SEG] - body <= 1e-9;
    T[T_COLL] += bump && !T[T_PREV_BUMP];
    T[T_CONTACT] += bump;
    T[T_PREV_BUMP] = bump;
    *bump_out = (uint8_t)bump;
    S[S_MIN_CLEAR] = np_min(S[S_MIN_CLEAR], S[S_SEG] - body);

    double pos_err = hypot(x - K[C_TX], y - K[C_TY]);
    *pos_err_out = pos_err;
    double ang_err = fabs(wrap(phi - K[C_TPHI]));
    const double *vt = S + S_VT;
    int at_rest = hypot_le(vt[0], vt[1], K[C_V_TOL]) && (fabs(vt[2]) <= K[C_W_TOL]);
    int in_tol = (pos_err <= K[C_POS_TOL]) && (ang_err <= K[C_ANG_TOL]);
    int better = (pos_err < S[S_BEST_POS] - 1e-3) || (ang_err < S[S_BEST_ANG] - G[G_STALL]);
    if (better) { S[S_BEST_POS] = pos_err; S[S_BEST_ANG] = ang_err; }
    T[T_REST] = (at_rest && !in_tol && !better) ? T[T_REST] + 1 : 0;
    int settled = in_tol && at_rest;
    int contact = bump && KI[I_STOP_BUMP] && !settled;
    int stalled = T[T_REST] >= KI[I_STALL_STEPS] && !settled && !contact;
    int timeout = k >= KI[I_MAX_STEPS] && !settled && !contact && !stalled;
    if (settled || contact || stalled || timeout) {
        *reason = settled ? 0 : contact ? 1 : stalled ? 2 : 3;
        T[T_FINISHED] = 1;
    }
}

typedef struct { const sim_t *m; long k; double *ir; uint8_t *bump; int64_t *reason; } sense_args_t;
static void sense_range(void *p, long lo, long hi) {
    sense_args_t *a = (sense_args_t *)p;
    for (long i = lo; i < hi; i++) {
        double pos_err;
        sense_one(a->m, i, a->k, a->ir + i * N_IR, a->bump + i, a->reason + i, &pos_err);
    }
}

/* Sense at the true pose and check the stop conditions (batch.py steps 1 and 2). Writes ir
 * (n, 9), bump (n), and reason (n): -1 still running (or finished before), else 0 settled,
 * 1 contact, 2 stalled, 3 time limit (the robot is then marked finished). */
void fz_sim_sense(long n, long k, const double *G, const int64_t *GI, const double *cst,
                  const int64_t *icst, double *st, int64_t *ist, const double *ray_dir,
                  const double *circles, const uint8_t *cok, const double *edges, const uint8_t *eok,
                  const int64_t *epoly, const double *bounds, const uint8_t *bok,
                  double *ir_out, uint8_t *bump_out, int64_t *reason) {
    sim_t m = {G, GI, cst, icst, st, ist, ray_dir, {circles, cok, edges, eok, epoly, bounds, bok}, 0};
    sense_args_t a = {&m, k, ir_out, bump_out, reason};
    parallel_for(n, 256, sense_range, &a);
}

/* One robot's actuation and integration (fz_sim_actuate, below) for its command cmd (3). */
static inline void actuate_one(const sim_t *ctx, long i, long k, const double *cmd, uint8_t *sat_out, uint8_t *acc_out) {
    const double *G = ctx->G;
    const int64_t *GI = ctx->GI;
    const scene_t s = ctx->s;
    const long C = GI[GI_C], E = GI[GI_E], q_len = GI[GI_QLEN];
    const double dt = G[G_DT], rpm_max = G[G_RPM], *J = G + G_J, *F = G + G_F;
    const int has_rpm = GI[GI_HAS_RPM], has_alin = GI[GI_HAS_ALIN], has_aang = GI[GI_HAS_AANG];
    const int world = GI[GI_WORLD];
    const double *cst = ctx->cst;
    const int64_t *icst = ctx->icst, *ist = ctx->ist;
    double *st = ctx->st, *queue = ctx->queue;
    const double *K = cst + i * NC;
    const int64_t *KI = icst + i * NIC;
    double *S = st + i * NS;
    *sat_out = *acc_out = 0;
    if (ist[i * NIS + T_FINISHED]) return;
    const double *c = cmd;
    double exe[3] = {c[0], c[1], c[2]};
    if (GI[GI_LAT]) {
        double *q = queue + i * q_len * 3;
        long slot = k % q_len;
        q[3 * slot] = c[0]; q[3 * slot + 1] = c[1]; q[3 * slot + 2] = c[2];
        long lat = (long)KI[I_LATENCY];
        long src = ((k - lat) % q_len + q_len) % q_len;
        for (int j = 0; j < 3; j++) exe[j] = k >= lat ? q[3 * src + j] : 0.0;
    }
    double m[3];
    mat3(J, exe[0], exe[1], exe[2], m);
    int saturated = 0;
    if (has_rpm) {
        double pk = absmax3(m);
        saturated = pk > rpm_max;
        double f = saturated ? rpm_max / pk : 1.0;
        for (int j = 0; j < 3; j++) m[j] = m[j] * f;
    }
    int limited = 0;
    if (has_alin || has_aang) {
        double base[3] = {S[S_M], S[S_M + 1], S[S_M + 2]};
        if (world) {
            double vp[3];
            mat3(F, S[S_M], S[S_M + 1], S[S_M + 2], vp);
            double cr = cos(-vp[2] * dt), sr = sin(-vp[2] * dt);
            mat3(J, cr * vp[0] - sr * vp[1], sr * vp[0] + cr * vp[1], vp[2], base);
        }
        double dm[3] = {m[0] - base[0], m[1] - base[1], m[2] - base[2]}, dv[3];
        mat3(F, dm[0], dm[1], dm[2], dv);
        double sc = 1.0;
        if (has_alin) {
            double lim = G[G_ALIN] * dt;
            if (hypot_cmp(dv[0], dv[1], lim) != 1) {  /* not within the limit for certain */
                double nl = hypot(dv[0], dv[1]);
                sc = nl > lim ? lim / (nl > 0 ? nl : 1.0) : sc;
            }
        }
        if (has_aang) {
            double lim = G[G_AANG] * dt, na = fabs(dv[2]);
            sc = np_min(sc, na > lim ? lim / (na > 0 ? na : 1.0) : 1.0);
        }
        limited = sc < 1.0;
        if (limited) for (int j = 0; j < 3; j++) m[j] = base[j] + sc * dm[j];
        if (world && has_rpm) {
            double pk = absmax3(m);
            double f = pk > rpm_max ? rpm_max / pk : 1.0;
            for (int j = 0; j < 3; j++) m[j] = m[j] * f;
        }
    }
    double om_prev = S[S_VT + 2];
    double *vo = S + S_VO, *vt = S + S_VT;
    mat3(F, m[0], m[1], m[2], vo);
    mat3(F, m[0] * K[C_WF], m[1] * K[C_WF + 1], m[2] * K[C_WF + 2], vt);
    S[S_PEAK_WACC] = np_max(S[S_PEAK_WACC], fabs(vt[2] - om_prev) / dt);
    S[S_PEAK_RPM] = np_max(S[S_PEAK_RPM], absmax3(m));
    double x = S[S_X], y = S[S_Y];
    double phi_t = wrap(S[S_PHI] + vt[2] * dt);
    double ct = cos(phi_t), st_ = sin(phi_t);
    double wvx = ct * vt[0] - st_ * vt[1], wvy = st_ * vt[0] + ct * vt[1];
    {
        /* the step's acceleration changes the peak only if it can exceed it: below the peak for
         * certain (hypot(...)/dt <= hypot(...)(1 + 2^-53)/dt), the peak stays as np_max leaves it */
        double ax = wvx - S[S_WP], ay = wvy - S[S_WP + 1], pk = S[S_PEAK_ACC];
        if (!(pk > 0.0 && hypot_cmp(ax, ay, pk * dt * (1.0 - 1e-9)) == 1))
            S[S_PEAK_ACC] = np_max(pk, hypot(ax, ay) / dt);
    }
    S[S_WP] = wvx; S[S_WP + 1] = wvy;
    double nx = x + wvx * dt, ny = y + wvy * dt;
    S[S_PATH] = S[S_PATH] + hypot(nx - x, ny - y);
    S[S_SEG] = (C || E) ? segment_clearance(&s, i, C, E, x, y, nx, ny) : INFINITY;
    S[S_X] = nx; S[S_Y] = ny; S[S_PHI] = phi_t;
    double phi_o = wrap(S[S_OPHI] + vo[2] * dt);
    double co, so;
    if (phi_o == phi_t && phi_o != 0.0) { co = ct; so = st_; }  /* odometry = truth: same angle */
    else { co = cos(phi_o); so = sin(phi_o); }
    S[S_OX] = S[S_OX] + (co * vo[0] - so * vo[1]) * dt;
    S[S_OY] = S[S_OY] + (so * vo[0] + co * vo[1]) * dt;
    S[S_OPHI] = phi_o;
    S[S_M] = m[0]; S[S_M + 1] = m[1]; S[S_M + 2] = m[2];
    *sat_out = (uint8_t)saturated;
    *acc_out = (uint8_t)limited;
}

typedef struct { const sim_t *m; long k; const double *cmd; uint8_t *sat, *acc; } actuate_args_t;
static void actuate_range(void *p, long lo, long hi) {
    actuate_args_t *a = (actuate_args_t *)p;
    for (long i = lo; i < hi; i++) actuate_one(a->m, i, a->k, a->cmd + 3 * i, a->sat + i, a->acc + i);
}

/* Actuation, kinematics, limits, metrics of the step and integration (batch.py steps 4 and 5)
 * for the commands cmd (n, 3). Writes sat (n) and acc (n): the wheel limit / the acceleration
 * ramp acted. The executed motor speeds are left in st[S_M..], the true velocity in st[S_VT..]. */
void fz_sim_actuate(long n, long k, const double *G, const int64_t *GI, const double *cst,
                    const int64_t *icst, double *st, const int64_t *ist, double *queue,
                    const double *cmd, const double *circles, const uint8_t *cok, const double *edges,
                    const uint8_t *eok, const int64_t *epoly, uint8_t *sat_out, uint8_t *acc_out) {
    sim_t m = {G, GI, cst, icst, st, (int64_t *)ist, 0, {circles, cok, edges, eok, epoly, 0, 0}, queue};
    actuate_args_t a = {&m, k, cmd, sat_out, acc_out};
    parallel_for(n, 512, actuate_range, &a);
}

/* ---------------------------------------------------------------------------------------------
 * A lookup table (fuzzydsl/compile/lut_interp.py, Interpolator) at points already clamped: the
 * cell search and the interpolation in Interpolator's order. Per input i: uni[i] (arithmetic
 * cell), low[i], inv[i], size[i], nodes / winv from node_at[i]; d <= 2: coef (n_out, 4, cells) =
 * a, b, c, d of the bilinear form, ny the second axis' size; d >= 3: flat (n_out, cells) values,
 * strides[i], offsets[2^d] of a cell's corners. lo/hi: the inputs' ranges (for the clamp). */
typedef struct {
    int64_t d, n_out, cells, ny;
    const int64_t *uni, *size, *node_at, *strides, *offsets;
    const double *low, *inv, *nodes, *winv, *coef, *flat, *lo, *hi;
    /* a bucket index per non-uniform input (a binary search's mispredicted branches cost more
     * than the interpolation): nb[i] buckets over [low, high] from bucket_at[i]; bucket b holds
     * how many nodes lie at or below the start of bucket b - 1, a lower bound of searchsorted's
     * answer for any x the bucket can receive, from which a short scan finds it exactly */
    const int64_t *nb, *bucket_at, *buckets;
    const double *binv;
} lut_t;

static inline void lut_cell(const lut_t *T, double x, long i, long top, long *c_out, double *t_out) {
    if (T->uni[i]) {
        double u = (x - T->low[i]) * T->inv[i];
        u = np_clip(u, 0.0, (double)(T->size[i] - 1));
        long c = (long)u;
        if (top < T->size[i] - 1 && c > top) c = top;
        *c_out = c;
        *t_out = u - (double)c;
        return;
    }
    const double *nd = T->nodes + T->node_at[i];
    const long n = T->size[i];
    long lo;  /* searchsorted right: the number of nodes <= x */
    if (!isnan(x)) {
        double u = (x - T->low[i]) * T->binv[i];
        long b = u > 0.0 ? (u < (double)(T->nb[i] - 1) ? (long)u : T->nb[i] - 1) : 0;
        lo = T->buckets[T->bucket_at[i] + b];
        while (lo < n && nd[lo] <= x) lo++;
    } else {
        long hi = n;
        lo = 0;
        while (lo < hi) { long mid = (lo + hi) / 2; if (x < nd[mid]) hi = mid; else lo = mid + 1; }
    }
    long c = lo - 1;
    c = c < 0 ? 0 : c > top ? top : c;
    *c_out = c;
    *t_out = (x - nd[c]) * T->winv[T->node_at[i] + c];
}

/* one point x[d] -> out[n_out] */
static void lut_point(const lut_t *T, const double *x, double *out) {
    const long d = T->d, cells = T->cells;
    if (d <= 2) {
        long i, j = 0;
        double t, s = 0.0;
        lut_cell(T, x[0], 0, T->size[0] - 1, &i, &t);
        if (d == 2) {
            lut_cell(T, x[1], 1, T->size[1] - 1, &j, &s);
            i = i * T->ny + j;
        }
        for (long k = 0; k < T->n_out; k++) {
            const double *cf = T->coef + k * 4 * cells;
            double o = cf[3 * cells + i];
            o *= s;
            o += cf[cells + i];
            o *= t;
            double tmp = cf[2 * cells + i] * s;
            o += tmp;
            o += cf[i];
            out[k] = o;
        }
        return;
    }
    long base = 0;
    double ts[8], v[256];  /* d <= 8 (the caller checks) */
    for (long i = 0; i < d; i++) {
        long c;
        lut_cell(T, x[i], i, T->size[i] - 2, &c, &ts[i]);
        base += c * T->strides[i];
    }
    long m = 1L << d;
    for (long k = 0; k < T->n_out; k++) {
        const double *f = T->flat + k * cells;
        for (long q = 0; q < m; q++) v[q] = f[base + T->offsets[q]];
        long len = m;
        for (long i = 0; i < d; i++) {
            long half = len / 2;
            for (long q = 0; q < half; q++) {
                double h = v[q + half] - v[q];
                h *= ts[i];
                v[q] += h;
            }
            len = half;
        }
        out[k] = v[0];
    }
}

/* the table on X (d, n) -> out (n_out, n) */
void fz_lut_eval(long n, const lut_t *T, const double *X, double *out) {
    double x[8], o[64];
    for (long p = 0; p < n; p++) {
        for (long i = 0; i < T->d; i++) x[i] = X[i * n + p];
        lut_point(T, x, o);
        for (long k = 0; k < T->n_out; k++) out[k * n + p] = o[k];
    }
}

/* the straight controller's arrays (fz_straight's arguments) */
typedef struct {
    const double *P; const uint8_t *hold;
    double *lin_int, *lin_prev; uint8_t *lin_has; double *lin_tent;
    double *ang_int, *ang_prev; uint8_t *ang_has; double *ang_tent;
    double *h0, *d0; uint8_t *started; double *progress;
    const lut_t *tuner; const int64_t *tin, *tout; const lut_t *ang; const int64_t *ain, *aout;
} straight_t;

/* One row of fz_straight (below), its observation finite. */
static inline void straight_one(const straight_t *S, long i, double dt, double x_, double y_, double phi_, double tx_,
                                double ty_, double tphi_, const double *d_known, double *vx_out, double *vy_out,
                                double *w_out) {
    const double *P = S->P;
    const double kp0 = P[0], ki0 = P[1], e_scale = P[2], v_max = P[3], kp0w = P[4], ki0w = P[5];
    const double omega_max = P[6], p1 = P[7], f = P[8];
    double xin[8], o[64];
    /* ---- linear axis: tuned PI of the distance */
    double d = d_known ? *d_known : hypot(tx_ - x_, ty_ - y_);
    double e = -d;
    double rate = S->lin_has[i] ? (e - S->lin_prev[i]) / dt : 0.0;
    xin[S->tin[0]] = np_clip(np_clip(e / e_scale, -1.0, 1.0), S->tuner->lo[S->tin[0]], S->tuner->hi[S->tin[0]]);
    xin[S->tin[1]] = np_clip(np_clip(rate / v_max, -1.0, 1.0), S->tuner->lo[S->tin[1]], S->tuner->hi[S->tin[1]]);
    lut_point(S->tuner, xin, o);
    double kp = np_max(kp0 + o[S->tout[0]], 0.0), ki = np_max(ki0 + o[S->tout[1]], 0.0);
    S->lin_tent[i] = S->lin_int[i] + ki * dt * e;
    S->lin_prev[i] = e;
    S->lin_has[i] = 1;
    double s = -(kp * e + S->lin_tent[i]);
    int sat = (s > v_max) || (s < 0.0);
    s = np_min(np_max(s, 0.0), v_max);
    if (!sat && !S->hold[i]) S->lin_int[i] = S->lin_tent[i];
    /* ---- heading reference */
    if (!S->started[i]) { S->h0[i] = phi_; S->d0[i] = d; S->started[i] = 1; }
    int tiny = S->d0[i] < 1e-3;
    double safe_d0 = tiny ? 1.0 : S->d0[i];
    if (!tiny) S->progress[i] = np_max(S->progress[i], np_min(1.0, 1.0 - d / safe_d0));
    double dphi = wrap(tphi_ - S->h0[i]);
    double p = S->progress[i];
    int done = p >= f, before = p <= p1;
    double ref = done ? tphi_ : before ? S->h0[i] : S->h0[i] + dphi * (p - p1) / (f - p1);
    double slope = (done || before) ? 0.0 : dphi / ((f - p1) * safe_d0);
    if (tiny) { ref = tphi_; slope = 0.0; }
    /* ---- angular tuner */
    double d_norm = S->d0[i] > 0 ? d / (S->d0[i] > 0 ? S->d0[i] : 1.0) : 0.0;
    double ea = wrap(phi_ - ref);
    double arate = S->ang_has[i] ? (ea - S->ang_prev[i]) / dt : 0.0;
    xin[S->ain[0]] = np_clip(np_clip(ea / PI_, -1.0, 1.0), S->ang->lo[S->ain[0]], S->ang->hi[S->ain[0]]);
    xin[S->ain[1]] = np_clip(np_clip(arate / omega_max, -1.0, 1.0), S->ang->lo[S->ain[1]], S->ang->hi[S->ain[1]]);
    xin[S->ain[2]] = np_clip(np_min(np_max(d_norm, 0.0), 1.0), S->ang->lo[S->ain[2]], S->ang->hi[S->ain[2]]);
    lut_point(S->ang, xin, o);
    double kpw = np_max(kp0w + o[S->aout[0]], 0.0), kiw = np_max(ki0w + o[S->aout[1]], 0.0);
    S->ang_tent[i] = S->ang_int[i] + kiw * dt * ea;
    S->ang_prev[i] = ea;
    S->ang_has[i] = 1;
    double w = slope * s - (kpw * ea + S->ang_tent[i]);
    int wsat = fabs(w) > omega_max;
    if (!wsat && !S->hold[i]) S->ang_int[i] = S->ang_tent[i];
    w = np_max(-omega_max, np_min(omega_max, w));
    /* ---- world velocity along the line, into the robot frame of the heading to come */
    int far = d > 1e-9;
    double safe = far ? d : 1.0;
    double ux = far ? (tx_ - x_) / safe : 0.0, uy = far ? (ty_ - y_) / safe : 0.0;
    double vxw = s * ux, vyw = s * uy, a = phi_ + w * dt;
    double c = cos(a), sn = sin(a);
    *vx_out = c * vxw + sn * vyw;
    *vy_out = -sn * vxw + c * vyw;
    *w_out = w;
}

/* ---------------------------------------------------------------------------------------------
 * The straight-line controller (fuzzydsl/sim/straight.py, BatchStraight with its BatchTunedPI and
 * BatchAngularTuner) on lookup tables, for the rows of a batch: the same equations in the same
 * order. P: kp0, ki0, e_scale, v_max, kp0_omega, ki0_omega, omega_max, turn_from, f (the finish
 * after max(finish, turn_from + 1e-3)). tin/tout, ain/aout: where the tuner's (e, ed) / (dKp,
 * dKi) and the angular table's (e, de, d) / (KpW, KiW) sit in the tables' orders. Returns 0, or
 * -1 (nothing changed) if an observation is not finite: the numpy path then raises as it should. */
long fz_straight(long n, double dt, const double *P, const double *x, const double *y, const double *phi,
                 const double *tx, const double *ty, const double *tphi, const uint8_t *hold,
                 double *lin_int, double *lin_prev, uint8_t *lin_has, double *lin_tent,
                 double *ang_int, double *ang_prev, uint8_t *ang_has, double *ang_tent,
                 double *h0, double *d0, uint8_t *started, double *progress,
                 const lut_t *tuner, const int64_t *tin, const int64_t *tout,
                 const lut_t *ang, const int64_t *ain, const int64_t *aout,
                 double *vx_out, double *vy_out, double *w_out) {
    for (long i = 0; i < n; i++)
        if (!(isfinite(x[i]) && isfinite(y[i]) && isfinite(phi[i]) && isfinite(tx[i]) && isfinite(ty[i]) &&
              isfinite(tphi[i]))) return -1;
    straight_t S = {P, hold, lin_int, lin_prev, lin_has, lin_tent, ang_int, ang_prev, ang_has, ang_tent,
                    h0, d0, started, progress, tuner, tin, tout, ang, ain, aout};
    for (long i = 0; i < n; i++)
        straight_one(&S, i, dt, x[i], y[i], phi[i], tx[i], ty[i], tphi[i], 0, vx_out + i, vy_out + i, w_out + i);
    return 0;
}

/* runs.wrap on an array (tests/sim/test_step_kernel.py checks the fast paths against numpy's) */
void fz_sim_wrap(long n, const double *a, double *out) {
    for (long i = 0; i < n; i++) out[i] = wrap(a[i]);
}

/* ---------------------------------------------------------------------------------------------
 * The IR memory of fuzzydsl/sim/ir_memory.py (BatchIRMemory.remember and .recalled) for the
 * rows of a batch, in the numpy form's order: per row, sensors 0..8, each hit stored in the
 * next slot of the ring. Rows (n, m) of px, py, valid; slot (n); ir (n, 9). atan2 and hypot are
 * the C library's (numpy's arctan2 and hypot call them); np.round is rint (half to even);
 * astype(int64) of NaN is INT64_MIN (the x86 conversion numpy's cast compiles to); % is floor
 * modulo, as numpy's on integers. */
static inline int64_t np_to_i64(double v) {
    return (isnan(v) || v >= 9223372036854775808.0 || v < -9223372036854775808.0) ? INT64_MIN : (int64_t)v;
}
static inline int64_t np_imod(int64_t a, int64_t b) {
    int64_t r = a % b;
    return (r != 0 && ((r < 0) != (b < 0))) ? r + b : r;
}

void fz_ir_remember(long n, long m, double r, double sector, double seen, const double *x, const double *y,
                    const double *phi, const double *ir, double *px, double *py, uint8_t *valid, int64_t *slot,
                    const double *axp, const double *afp, long nap) {
    for (long i = 0; i < n; i++) {
        const double *v = ir + i * N_IR;
        for (int c = 0; c < N_IR; c++) {
            if (!(v[c] > seen)) continue;
            double a = phi[i] + (double)c * sector;
            double reach = r + np_interp(v[c], axp, afp, nap);
            int64_t s = slot[i];
            px[i * m + s] = x[i] + reach * cos(a);
            py[i * m + s] = y[i] + reach * sin(a);
            valid[i * m + s] = 1;
            slot[i] = np_imod(s + 1, m);
        }
    }
}

/* out (n, 9) = max(ir, voltage of the nearest remembered point in each sensor's sector) */
typedef struct {
    long m; double r, sector, maxr; const double *x, *y, *phi, *px, *py; const uint8_t *valid; const double *ir;
    const double *wxp, *wfp; long nwp; double *out;
} recall_args_t;
static void recall_range(void *p, long lo, long hi) {
    const recall_args_t *A = (const recall_args_t *)p;
    const long m = A->m, nwp = A->nwp;
    const double r = A->r, sector = A->sector, maxr = A->maxr;
    const double *x = A->x, *y = A->y, *phi = A->phi, *px = A->px, *py = A->py, *ir = A->ir, *wxp = A->wxp;
    const double *wfp = A->wfp;
    const uint8_t *valid = A->valid;
    double *out = A->out;
    const double far2 = (maxr + r) * (maxr + r) * (1.0 + 1e-9);
    /* the sectors' borders (c + 1/2)·sector as unit vectors in the robot frame */
    double bx[N_IR], by[N_IR];
    for (int c = 0; c < N_IR; c++) { bx[c] = cos((c + 0.5) * sector); by[c] = sin((c + 0.5) * sector); }
    for (long i = lo; i < hi; i++) {
        double near[N_IR];
        for (int c = 0; c < N_IR; c++) near[c] = INFINITY;
        const double cp = cos(phi[i]), sp = sin(phi[i]);
        for (long j = 0; j < m; j++) {
            /* A point that is not valid, or no nearer than the sensors' range (maxr) to the body,
             * gives the floor voltage, as no point does: skipped. Its distance is bounded first
             * without hypot (the margin covers the rounding of the squares). NaN is never skipped. */
            if (!valid[i * m + j]) continue;
            double dx = px[i * m + j] - x[i], dy = py[i * m + j] - y[i];
            double s2 = dx * dx + dy * dy;
            if (s2 > far2) continue;
            /* The sector, rint((atan2(dy, dx) - phi) / sector) mod 9, without atan2 where that is
             * certain: the point turned into the robot frame lies strictly between two borders
             * (cross products, each more than 1e-12 rad from the border; the numpy form's
             * rounding moves the angle by ~1e-15 rad). Else, or NaN, inf, the robot's own
             * centre: atan2 as the numpy form. */
            double rx = cp * dx + sp * dy, ry = cp * dy - sp * dx;
            double tol = 1e-12 * (fabs(rx) + fabs(ry));
            int64_t sec = -1;
            double lo_side = bx[N_IR - 1] * ry - by[N_IR - 1] * rx;  /* border below sector 0 */
            for (int c = 0; c < N_IR; c++) {
                double hi_side = bx[c] * ry - by[c] * rx;
                if (lo_side > tol && hi_side < -tol) { sec = c; break; }
                lo_side = hi_side;
            }
            if (sec < 0) sec = np_imod(np_to_i64(rint((atan2(dy, dx) - phi[i]) / sector)), N_IR);
            /* a point that cannot be nearer than its sector's nearest so far changes nothing
             * (np_min keeps the first on a tie: the same value) */
            double nb = near[sec] + r;
            if (nb >= 1e-100 && nb < 1e150 && s2 >= nb * nb * (1.0 + 1e-9)) continue;
            double gap = hypot(dx, dy) - r;
            if (gap >= maxr) continue;
            near[sec] = np_min(near[sec], gap);  /* the other sectors' minima meet inf: unchanged */
        }
        for (int c = 0; c < N_IR; c++) {
            double d = np_max(near[c], 0.0);
            double v = np_interp(isfinite(d) ? d : maxr, wxp, wfp, nwp);
            out[i * N_IR + c] = np_max(ir[i * N_IR + c], v);
        }
    }
}

void fz_ir_recall(long n, long m, double r, double sector, double maxr, const double *x, const double *y,
                  const double *phi, const double *px, const double *py, const uint8_t *valid, const double *ir,
                  const double *wxp, const double *wfp, long nwp, double *out) {
    recall_args_t a = {m, r, sector, maxr, x, y, phi, px, py, valid, ir, wxp, wfp, nwp, out};
    parallel_for(n, 128, recall_range, &a);
}

/* ---------------------------------------------------------------------------------------------
 * Steps k0 .. k1-1 of the lockstep loop (fuzzydsl/sim/batch_native.py) with the straight
 * controller on lookup tables, all in C: per step and robot, sense_one, straight_one,
 * actuate_one, the same functions the three-call step uses, in the same order, so the same
 * floats. Finished robots are skipped; a robot that finishes writes reason[i] and kend[i] (its
 * step). Returns the next step to run and sets *status:
 *   0: ran to k1, or every robot has finished (returns the step after the last);
 *   1: at the returned step a live robot's observation (odometry pose, target) is not finite:
 *      nothing of that step was done, the caller runs it its own way (as fz_straight's -1);
 *   2: at the returned step the command of live robot *bad_row (the first in row order) is not
 *      finite, bad_cmd[3]: the step's sensing was done for every robot, nothing actuated after
 *      that row (the caller raises). */
/* fz_sim_run_straight (below) on the robots lo .. hi-1 */
static long run_straight(const sim_t *ctx, const straight_t *Sp, long lo, long hi, long k0, long k1, int64_t *reason,
                         int64_t *kend, int64_t *status, int64_t *bad_row, double *bad_cmd) {
    sim_t m = *ctx;
    straight_t S = *Sp;
    const double *G = m.G, *cst = m.cst;
    double *st = m.st;
    int64_t *ist = m.ist;
    const double dt = G[G_DT];
    *status = 0;
    for (long k = k0; k < k1; k++) {
        for (long i = lo; i < hi; i++) {
            if (ist[i * NIS + T_FINISHED]) continue;
            const double *Sv = st + i * NS, *K = cst + i * NC;
            if (!(isfinite(Sv[S_OX]) && isfinite(Sv[S_OY]) && isfinite(Sv[S_OPHI]) && isfinite(K[C_TX]) &&
                  isfinite(K[C_TY]) && isfinite(K[C_TPHI]))) { *status = 1; return k; }
        }
        long live = 0, bad = -1;
        for (long i = lo; i < hi; i++) {
            if (ist[i * NIS + T_FINISHED]) continue;
            double ir[N_IR], cmd[3];
            uint8_t bump, sat, acc;
            int64_t rs;
            double pos_err;
            sense_one(&m, i, k, ir, &bump, &rs, &pos_err);
            if (rs >= 0) { reason[i] = rs; kend[i] = k; continue; }
            if (bad >= 0) continue;  /* the rest of the step: sensing only */
            const double *Sv = st + i * NS, *K = cst + i * NC;
            /* the controller's distance is hypot(tx - x, ty - y) at the odometry pose; where that
             * is the true pose (no wheel error), it is the sensing's pos_err: x - tx = -(tx - x)
             * exactly and hypot ignores signs */
            int same_pose = Sv[S_OX] == Sv[S_X] && Sv[S_OY] == Sv[S_Y];
            straight_one(&S, i, dt, Sv[S_OX], Sv[S_OY], Sv[S_OPHI], K[C_TX], K[C_TY], K[C_TPHI],
                         same_pose ? &pos_err : 0, cmd, cmd + 1, cmd + 2);
            if (!(isfinite(cmd[0]) && isfinite(cmd[1]) && isfinite(cmd[2]))) {
                bad = i;
                bad_cmd[0] = cmd[0]; bad_cmd[1] = cmd[1]; bad_cmd[2] = cmd[2];
                continue;
            }
            actuate_one(&m, i, k, cmd, &sat, &acc);
            live++;
        }
        if (bad >= 0) { *status = 2; *bad_row = bad; return k; }
        if (!live) return k + 1;
    }
    return k1;
}

typedef struct {
    const sim_t *ctx; const straight_t *S; long lo, hi, k0, k1; int64_t *reason, *kend;
    int64_t status, bad_row; double bad_cmd[3]; long next;
} job_t;

static void *job_run(void *arg) {
    job_t *j = (job_t *)arg;
    j->next = run_straight(j->ctx, j->S, j->lo, j->hi, j->k0, j->k1, j->reason, j->kend, &j->status, &j->bad_row,
                           j->bad_cmd);
    return 0;
}


long fz_sim_run_straight(long n, long k0, long k1, const double *G, const int64_t *GI, const double *cst,
                         const int64_t *icst, double *st, int64_t *ist, const double *ray_dir,
                         const double *circles, const uint8_t *cok, const double *edges, const uint8_t *eok,
                         const int64_t *epoly, const double *bounds, const uint8_t *bok, double *queue,
                         const double *P, const uint8_t *hold,
                         double *lin_int, double *lin_prev, uint8_t *lin_has, double *lin_tent,
                         double *ang_int, double *ang_prev, uint8_t *ang_has, double *ang_tent,
                         double *h0, double *d0, uint8_t *started, double *progress,
                         const lut_t *tuner, const int64_t *tin, const int64_t *tout,
                         const lut_t *ang, const int64_t *ain, const int64_t *aout,
                         int64_t *reason, int64_t *kend, int64_t *status, int64_t *bad_row, double *bad_cmd) {
    sim_t m = {G, GI, cst, icst, st, ist, ray_dir, {circles, cok, edges, eok, epoly, bounds, bok}, queue};
    straight_t S = {P, hold, lin_int, lin_prev, lin_has, lin_tent, ang_int, ang_prev, ang_has, ang_tent,
                    h0, d0, started, progress, tuner, tin, tout, ang, ain, aout};
    long T = threads_for(n, 512);
    if (T <= 1) return run_straight(&m, &S, 0, n, k0, k1, reason, kend, status, bad_row, bad_cmd);
    /* robots are independent: contiguous shares, one thread each, every share the whole block.
     * Only a block in which nothing unusual happened counts: any other status is reported as 3
     * (the caller restores the block's start and runs it on one thread, which reports it). */
    job_t jobs[16];
    pthread_t tid[16];
    for (long t = 0; t < T; t++) {
        jobs[t] = (job_t){&m, &S, n * t / T, n * (t + 1) / T, k0, k1, reason, kend, 0, -1, {0, 0, 0}, 0};
    }
    long started_n = 1;
    for (long t = 1; t < T; t++, started_n++)
        if (pthread_create(&tid[t], 0, job_run, &jobs[t]) != 0) break;
    job_run(&jobs[0]);
    for (long t = started_n; t < T; t++) job_run(&jobs[t]);  /* a thread that could not start: here */
    for (long t = 1; t < started_n; t++) pthread_join(tid[t], 0);
    long next = k0;
    *status = 0;
    for (long t = 0; t < T; t++) {
        if (jobs[t].status != 0) *status = 3;
        if (jobs[t].next > next) next = jobs[t].next;
    }
    return next;
}

/* hypot_le on arrays (tests/sim/test_step_kernel.py checks it against numpy's hypot(a, b) <= t) */
void fz_sim_hypot_le(long n, const double *a, const double *b, const double *t, uint8_t *out) {
    for (long i = 0; i < n; i++) out[i] = (uint8_t)hypot_le(a[i], b[i], t[i]);
}
