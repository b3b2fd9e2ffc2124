/* The C harness of codegen/: every generated system against values of the reference engine
 * (expected.h), NaN and out-of-range inputs, check(), and the batch entry point.
 * Build and run: make -C codegen check */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "angular_pi.h"
#include "avoidance.h"
#include "avoidance_type2.h"
#include "fuzzy_pi.h"
#include "nav_avoid.h"
#include "nav_heading.h"
#include "nav_speed.h"

#define FZ_ARGS(...) __VA_ARGS__
#define FZ_LEN(a) (int)(sizeof(a) / sizeof((a)[0]))

static int failures = 0;
static int cases = 0;

static void expect(const char *sys, int line, int k, double got, double want, double span)
{
    cases++;
    if (!(fabs(got - want) <= 1e-9 * span)) {
        failures++;
        printf("expected.h:%d: %s output %d = %.17g, engine %.17g\n", line, sys, k, got, want);
    }
}

/* One function per system: evaluate at x, compare with y (and eval_batch with eval). */
#define FZ_SYSTEM(sys)                                                                      \
    static void case_##sys(const double *x, int nx, const double *y, const double *r,     \
                           int ny, int line)                                              \
    {                                                                                     \
        fz_##sys##_in in[1];                                                              \
        fz_##sys##_out out[1], batch[1];                                                  \
        double got[FZ_##sys##_N_OUTPUTS_];                                                \
        int k;                                                                            \
        if (nx != FZ_##sys##_N_INPUTS_ || ny != FZ_##sys##_N_OUTPUTS_ ||                  \
            sizeof in[0] != sizeof(double) * (size_t)nx) {                                \
            printf("expected.h:%d: %s: wrong number of values\n", line, #sys);            \
            failures++;                                                                   \
            return;                                                                       \
        }                                                                                 \
        memcpy(in, x, sizeof in[0]);                                                      \
        fz_##sys##_eval(in, out);                                                         \
        fz_##sys##_eval_batch(in, batch, 1);                                              \
        memcpy(got, out, sizeof out[0]);                                                  \
        for (k = 0; k < ny; k++) expect(#sys, line, k, got[k], y[k], r[k]);               \
        if (memcmp(out, batch, sizeof out[0]) != 0) {                                     \
            printf("expected.h:%d: %s: eval_batch differs from eval\n", line, #sys);      \
            failures++;                                                                   \
        }                                                                                 \
    }                                                                                     \
    static void nan_##sys(const double *fb, int line)                                     \
    {                                                                                     \
        fz_##sys##_in in[1];                                                              \
        fz_##sys##_out out[1];                                                            \
        double x[FZ_##sys##_N_INPUTS_], got[FZ_##sys##_N_OUTPUTS_];                       \
        int i, k;                                                                         \
        for (i = 0; i < FZ_##sys##_N_INPUTS_; i++) {                                      \
            for (k = 0; k < FZ_##sys##_N_INPUTS_; k++) x[k] = 0.0;                        \
            x[i] = NAN;                                                                   \
            memcpy(in, x, sizeof in[0]);                                                  \
            fz_##sys##_eval(in, out);                                                     \
            memcpy(got, out, sizeof out[0]);                                              \
            for (k = 0; k < FZ_##sys##_N_OUTPUTS_; k++) expect(#sys, line, k, got[k], fb[k], 1.0); \
            cases++;                                                                      \
            if (fz_##sys##_check(in) != i + 1) {                                          \
                printf("expected.h:%d: %s: check() does not name NaN input %d\n", line, #sys, i + 1); \
                failures++;                                                               \
            }                                                                             \
        }                                                                                 \
    }

#define FZ_fuzzy_pi_N_INPUTS_ FZ_FUZZY_PI_N_INPUTS
#define FZ_fuzzy_pi_N_OUTPUTS_ FZ_FUZZY_PI_N_OUTPUTS
#define FZ_angular_pi_N_INPUTS_ FZ_ANGULAR_PI_N_INPUTS
#define FZ_angular_pi_N_OUTPUTS_ FZ_ANGULAR_PI_N_OUTPUTS
#define FZ_avoidance_N_INPUTS_ FZ_AVOIDANCE_N_INPUTS
#define FZ_avoidance_N_OUTPUTS_ FZ_AVOIDANCE_N_OUTPUTS
#define FZ_avoidance_type2_N_INPUTS_ FZ_AVOIDANCE_TYPE2_N_INPUTS
#define FZ_avoidance_type2_N_OUTPUTS_ FZ_AVOIDANCE_TYPE2_N_OUTPUTS
#define FZ_nav_avoid_N_INPUTS_ FZ_NAV_AVOID_N_INPUTS
#define FZ_nav_avoid_N_OUTPUTS_ FZ_NAV_AVOID_N_OUTPUTS
#define FZ_nav_heading_N_INPUTS_ FZ_NAV_HEADING_N_INPUTS
#define FZ_nav_heading_N_OUTPUTS_ FZ_NAV_HEADING_N_OUTPUTS
#define FZ_nav_speed_N_INPUTS_ FZ_NAV_SPEED_N_INPUTS
#define FZ_nav_speed_N_OUTPUTS_ FZ_NAV_SPEED_N_OUTPUTS
FZ_SYSTEM(fuzzy_pi)
FZ_SYSTEM(angular_pi)
FZ_SYSTEM(avoidance)
FZ_SYSTEM(avoidance_type2)
FZ_SYSTEM(nav_avoid)
FZ_SYSTEM(nav_heading)
FZ_SYSTEM(nav_speed)

int main(void)
{
#define FZ_CASE(sys, X, Y, R)                                                             \
    {                                                                                     \
        const double x[] = {FZ_ARGS X}, y[] = {FZ_ARGS Y}, r[] = {FZ_ARGS R};             \
        case_##sys(x, FZ_LEN(x), y, r, FZ_LEN(y), __LINE__);                              \
    }
#define FZ_FALLBACK(sys, F)                                                               \
    {                                                                                     \
        const double fb[] = {FZ_ARGS F};                                                  \
        nan_##sys(fb, __LINE__);                                                          \
    }
#include "expected.h"
    printf("%d checks, %d failures\n", cases, failures);
    return failures != 0;
}
