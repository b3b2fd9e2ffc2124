/* The centroid of max_t min(h_t, tri_t) over a uniform partition of n triangles peaking at
 * low + t s (the hand-written limit kernels' shared closed form): on each interval between two
 * peaks, in u in [0, 1], the aggregate is max(min(a, 1 - u), min(b, u)), whose area and moment
 * follow by inclusion-exclusion (max(F, G) = F + G - min(F, G)). Area and moment are both in
 * units of s, so their ratio needs no rescaling. 0 where nothing fired. */
static double centroid(const double *h, int n, double low, double s)
{
    double area = 0.0, mom = 0.0;
    int t;
    for (t = 0; t < n - 1; t++) {
        const double a = h[t], b = h[t + 1];
        double m = a < b ? a : b, A, U;
        m = m < 0.5 ? m : 0.5;
        A = (a - 0.5 * a * a) + (b - 0.5 * b * b) - (m - m * m);
        U = (0.5 * a * (1.0 - a) * (1.0 - a) + 1.0 / 6.0 - (0.5 * (1.0 - a) * (1.0 - a) - (1.0 - a) * (1.0 - a) * (1.0 - a) / 3.0))
            + (b * b * b / 3.0 + 0.5 * b * (1.0 - b * b)) - 0.5 * (m - m * m);
        area += A;
        mom += (low + t * s) * A + s * U;
    }
    return area > 0.0 ? mom / area : 0.0;
}
