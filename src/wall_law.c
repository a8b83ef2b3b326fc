/* wall_law.c - friction velocity from the wall law (paper section 2.2, eq. 9; see wall_law.h).
 *
 * Everything is solved in wall units. With Re = U y/nu (the only combination of the inputs
 * that matters for a smooth wall) and s = sqrt(Re) (the y+ = U+ the sublayer law would give):
 *
 * 1. Smooth wall. Along the piecewise profile Re = y+ U+(y+) is increasing, and at y+_c it
 *    equals y+_c^2. So Re <= y+_c^2 -> sublayer, u_tau = U/s (closed form, no iteration).
 *    Otherwise solve for x = U+ (then u_tau = U/x) the log law written as
 *        h(x) = x + ln(x)/kappa - ln(Re)/kappa - B = 0,
 *    which is increasing in x > 0 (h' = 1 + 1/(kappa x)). Bracket: in the log region
 *    U+ >= y+_c, hence y+ = Re/U+ <= Re/y+_c and U+ <= hi = ln(Re/y+_c)/kappa + B; feeding
 *    that back, y+ >= Re/hi and U+ >= lo = max(y+_c, ln(Re/hi)/kappa + B). Analytically
 *    h(lo) <= 0 <= h(hi) (h(hi) = ln(hi/y+_c)/kappa, h(y+_c) = (2 ln y+_c - ln Re)/kappa,
 *    h(ln(Re/hi)/kappa+B) = ln(lo/hi)/kappa); the bracket is only ~10 % wide, so GSL's Brent
 *    solver needs a few iterations for a relative interval of 1e-12. Working with ln(Re)
 *    rather than u_tau keeps the iteration free of overflow for any finite U, y, nu.
 *
 * 2. Rough wall (ks > 0). Log law with an additive roughness length (the "Colebrook-White
 *    type" blend of the smooth and fully rough laws):
 *        U+ = (1/kappa) ln(y/y0),   y0 = ks/30 + e^{-kappa B} nu/u_tau.
 *    ks/30 is Nikuradse's fully rough roughness length, U+ = (1/kappa) ln(30 y/ks) for
 *    ks+ = ks u_tau/nu > 70 (Nikuradse 1933, Schlichting "Boundary-Layer Theory", ch. on
 *    rough pipes: U+ = 5.75 log10(y/ks) + 8.5, the same law with kappa = 0.40);
 *    e^{-kappa B} nu/u_tau makes the smooth limit (ks -> 0) the smooth log law exactly. The
 *    additive form is the one used in coastal and sediment hydraulics, z0 = ks/30 + nu/(9 u*)
 *    (e.g. Soulsby 1997, "Dynamics of Marine Sands", sec. 3; Christoffersen & Jonsson 1985,
 *    Ocean Eng. 12:387-423, with an extra damping factor on the rough part); we write
 *    e^{-kappa B} (= 1/8.4 for 0.41, 5.2) instead of 1/9 so that B is the only smooth constant.
 *    With r = 30 y/ks and y+ the profile is U+_r(y+) = ln(y+ / (y+/r + beta))/kappa,
 *    beta = e^{-kappa B}, and D(y+) = U+_r(y+) - y+ is concave in y+. The composite law is
 *    "sublayer until the rough profile crosses the line U+ = y+ from above, rough beyond":
 *    at s, D(s) >= 0 or D'(s) > 0 -> sublayer, else rough. This is continuous in U as long as
 *    the rough profile meets the line at all, which needs r >= r_min (tangency, computed at
 *    init; r_min = 1.711 for 0.41, 5.2, touching at y+ = 0.61). A particle closer to the wall
 *    than r_min ks/30 (about ks/18) sits inside the roughness, where no log law holds; there
 *    ks is reduced to 30 y/r_min (documented regularisation, not physics). The rough branch solves
 *        h(x) = x + ln(1 + beta r x/Re)/kappa - ln(r)/kappa = 0   (x = U+, increasing)
 *    on [max(0, (ln r - ln(1 + beta r hi/Re))/kappa), hi], hi = min(s, ln(r)/kappa).
 *
 * Failure handling: no path allocates, aborts or returns NaN; if GSL reports an error (which
 * the brackets above exclude up to rounding) the better bracket end is returned. Inputs whose
 * Re or r = 30 y/ks leave the double range (never in a simulation) take the same equations in
 * logarithms (h_rough_log, ln Re from ln U + ln y - ln nu).
 *
 * Cost (test_wall_law, -O2, this machine's EPYC): sublayer ~8 ns; log/rough branch ~300 ns,
 * i.e. about 6 evaluations of h (two for the bracket, ~4 Brent steps) plus GSL's overhead.
 * Narrowing the bracket further by fixed-point steps was tried and gains nothing. */
#include "wall_law.h"

#include <float.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>

#define WALL_LAW_RTOL 1e-12 /* relative width of the final Brent bracket */
#define WALL_LAW_MAXITER 100

struct smooth_par {
    double kappa, B, ln_re;
};
struct rough_par {
    double kappa, ln_r, q, ln_q; /* q = beta r / Re */
};
struct tangency_par {
    double kappa, beta;
};

static double h_smooth(double x, void *p)
{
    const struct smooth_par *a = p;
    return x + (log(x) - a->ln_re) / a->kappa - a->B;
}

static double h_rough(double x, void *p)
{
    const struct rough_par *a = p;
    return x + (log1p(a->q * x) - a->ln_r) / a->kappa;
}

/* h_rough with ln(1 + q x) = softplus(ln q + ln x), for q outside double range. */
static double h_rough_log(double x, void *p)
{
    const struct rough_par *a = p;
    double t = a->ln_q + log(x);
    double sp = t > 0.0 ? t + log1p(exp(-t)) : log1p(exp(t));
    return x + (sp - a->ln_r) / a->kappa;
}

/* Root of F in [lo, hi] with Brent; if GSL refuses or fails, the end with smaller |F|. */
static double brent(gsl_root_fsolver *s, gsl_function *F, double lo, double hi)
{
    if (!(lo < hi)) return lo;
    if (gsl_root_fsolver_set(s, F, lo, hi) != GSL_SUCCESS) {
        double flo = fabs(GSL_FN_EVAL(F, lo)), fhi = fabs(GSL_FN_EVAL(F, hi));
        return flo <= fhi ? lo : hi;
    }
    for (int it = 0; it < WALL_LAW_MAXITER; it++) {
        if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) break;
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0.0,
                                   WALL_LAW_RTOL) == GSL_SUCCESS)
            break;
    }
    return gsl_root_fsolver_root(s);
}

/* Maximum over y+ of D(y+) = ln(y+ r/(y+ + r beta))/kappa - y+ as a function of ln r. */
static double tangency_gap(double ln_r, void *p)
{
    const struct tangency_par *a = p;
    double c = exp(ln_r) * a->beta;
    double ym = 0.5 * (-c + sqrt(c * c + 4.0 * c / a->kappa)); /* D'(ym) = 0 */
    return log(ym * exp(ln_r) / (ym + c)) / a->kappa - ym;
}

static double yc_gap(double y, void *p)
{
    const struct smooth_par *a = p;
    return y - log(y) / a->kappa - a->B;
}

int wall_law_params_check(double kappa, double B, double ks, double nu, struct err_msg *e)
{
    if (!(isfinite(kappa) && kappa > 0))
        return err_set(e, "wall law: kappa = %g (allowed: finite, > 0)", kappa);
    if (!(isfinite(B) && B > (1.0 + log(kappa)) / kappa))
        return err_set(e,
                       "wall law: B = %g (allowed: finite, > (1 + ln kappa)/kappa = %g, so that "
                       "the sublayer meets the log law)",
                       B, (1.0 + log(kappa)) / kappa);
    if (!(isfinite(ks) && ks >= 0))
        return err_set(e, "wall law: ks = %g m (allowed: finite, >= 0; 0 = smooth)", ks);
    if (!(isfinite(nu) && nu > 0)) return err_set(e, "wall law: nu = %g m^2/s (allowed: finite, > 0)", nu);
    return ISPH_OK;
}

void wall_law_init(struct wall_law *w, double kappa, double B, double ks, double nu)
{
    struct err_msg e;
    if (wall_law_params_check(kappa, B, ks, nu, &e) != ISPH_OK) err_fatal("%s", e.text);
    gsl_set_error_handler_off();
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s) err_fatal("gsl_root_fsolver_alloc failed");
    w->kappa = kappa;
    w->B = B;
    w->ks = ks;
    w->nu = nu;
    w->beta = exp(-kappa * B);
    w->solver = s;

    /* y+_c: upper root of y - ln(y)/kappa - B, which has its minimum at y = 1/kappa. */
    struct smooth_par sp = {kappa, B, 0.0};
    gsl_function F = {yc_gap, &sp};
    double lo = 1.0 / kappa, hi = 2.0 * lo;
    while (yc_gap(hi, &sp) <= 0.0) hi *= 2.0;
    w->yplus_c = brent(s, &F, lo, hi);
    err_assert(fabs(yc_gap(w->yplus_c, &sp)) < 1e-9 * w->yplus_c);

    /* r_min: smallest r = 30 y/ks for which the rough profile touches U+ = y+. The gap is
     * increasing in r, negative at r = 1 (log of a number < 1) and tends to the smooth
     * profile's (positive) maximum as r -> infinity. */
    struct tangency_par tp = {kappa, w->beta};
    gsl_function T = {tangency_gap, &tp};
    double llo = 0.0, lhi = 1.0;
    while (tangency_gap(lhi, &tp) <= 0.0 && lhi < 700.0) lhi *= 2.0;
    err_assert(tangency_gap(llo, &tp) < 0.0 && tangency_gap(lhi, &tp) > 0.0);
    /* A hair above tangency, so that the sublayer and the rough profile really meet. */
    w->r_min = exp(brent(s, &T, llo, lhi)) * (1.0 + 1e-9);
}

void wall_law_free(struct wall_law *w)
{
    if (w->solver) gsl_root_fsolver_free(w->solver);
    w->solver = NULL;
}

double wall_law_u_plus(const struct wall_law *w, double y_plus)
{
    if (!(y_plus > 0)) return 0.0;
    if (y_plus <= w->yplus_c) return y_plus;
    return log(y_plus) / w->kappa + w->B;
}

/* Rough wall: is the sublayer active at y+ = s, with inv_r = 1/r (see the opening comment)? */
static int rough_sublayer(const struct wall_law *w, double s, double inv_r)
{
    double t = s * inv_r + w->beta; /* y0 u_tau/nu */
    double d = log(s / t) / w->kappa - s;
    double dd = w->beta / (w->kappa * s * t) - 1.0;
    return d >= 0.0 || dd > 0.0;
}

double wall_law_u_plus_rough(const struct wall_law *w, double y_plus, double ks_plus)
{
    if (!(y_plus > 0)) return 0.0;
    if (!(ks_plus > 0)) return wall_law_u_plus(w, y_plus);
    double inv_r = fmin(ks_plus / (30.0 * y_plus), 1.0 / w->r_min);
    if (rough_sublayer(w, y_plus, inv_r)) return y_plus;
    return log(y_plus / (y_plus * inv_r + w->beta)) / w->kappa;
}

double wall_law_u_tau(const struct wall_law *w, double U, double y)
{
    if (!(U > 0) || !(y > 0) || !isfinite(U) || !isfinite(y)) return 0.0;
    double re = U * y / w->nu;
    double s = sqrt(re); /* sublayer y+ (= U+) */
    gsl_root_fsolver *solver = w->solver;

    if (w->ks <= 0.0) {
        if (re <= w->yplus_c * w->yplus_c) {
            /* Sublayer: u_tau = sqrt(U nu/y); U/s unless Re underflowed. */
            if (re >= DBL_MIN) return U / s;
            return sqrt(U) * (sqrt(w->nu) / sqrt(y));
        }
        double ln_re = isfinite(re) ? log(re) : log(U) + log(y) - log(w->nu);
        struct smooth_par p = {w->kappa, w->B, ln_re};
        gsl_function F = {h_smooth, &p};
        double hi = (ln_re - log(w->yplus_c)) / w->kappa + w->B;
        double lo = fmax(w->yplus_c, (ln_re - log(hi)) / w->kappa + w->B);
        return U / brent(solver, &F, lo, hi);
    }

    /* Rough wall; ks reduced to 30 y/r_min very close to the wall. */
    if (re < DBL_MIN) return sqrt(U) * (sqrt(w->nu) / sqrt(y)); /* tiny Re: sublayer */
    double inv_r = fmin(w->ks / (30.0 * y), 1.0 / w->r_min);
    if (isfinite(re) && rough_sublayer(w, s, inv_r)) return U / s;
    struct rough_par p = {w->kappa, 0.0, 0.0, 0.0};
    gsl_function F = {h_rough, &p};
    if (inv_r >= DBL_MIN && isfinite(re) && (p.q = w->beta / (inv_r * re)) < 1e290) {
        p.ln_r = -log(inv_r);
    } else {
        /* Extreme inputs: the same law with ln r and ln q, free of overflow. */
        double ln_re = isfinite(re) ? log(re) : log(U) + log(y) - log(w->nu);
        p.ln_r = inv_r >= DBL_MIN ? -log(inv_r) : log(30.0) + log(y) - log(w->ks);
        p.ln_q = log(w->beta) + p.ln_r - ln_re;
        F.function = h_rough_log;
        if (!isfinite(re)) s = INFINITY;
    }
    double hi = fmin(s, p.ln_r / w->kappa);
    double lo = fmax(0.0, hi - GSL_FN_EVAL(&F, hi));
    double x = brent(solver, &F, lo, hi);
    return x > 0.0 ? U / x : U / hi;
}

double wall_law_channel_mean_speed(const struct wall_law *w, double H, double u_tau)
{
    if (!(H > 0) || !(u_tau > 0)) return 0.0;
    /* ln(H/y0) with y0 = beta nu/u_tau + ks/30, written to be exact for ks = 0. */
    double l = log(H * u_tau / w->nu) + w->kappa * w->B - log1p(w->ks * u_tau / (30.0 * w->beta * w->nu));
    double um = u_tau * (l - 1.0) / w->kappa;
    return um > 0.0 ? um : 0.0;
}
