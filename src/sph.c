/* sph.c - the pair sums of the WCSPH equations (paper section 2.1).
 *
 * Every sum is a gather over the neighbour list of particle a, in the list's fixed
 * order, so the result of a particle does not depend on how the work is split.
 * Conventions: r_ab = r_a - r_b, v_ab = v_a - v_b, grad_a W_ab = F(r) r_ab with
 * F = (1/r) dW/dr (kernel.h). */
#include "sph.h"

#include <math.h>

#include "scene.h"

double sph_pressure(const struct sph_params *p, double rho)
{
    const double x = rho / p->rho0;
    double xg;
    if (p->gamma == 7.0) {
        const double x2 = x * x;
        xg = x2 * x2 * x2 * x;
    } else {
        xg = pow(x, p->gamma);
    }
    return p->B * (xg - 1.0);
}

double sph_density(const struct sph_params *p, double pres)
{
    double t = 1.0 + pres / p->B;
    if (t < 1e-6) t = 1e-6; /* deep tension: keep the root defined */
    return p->rho0 * pow(t, 1.0 / p->gamma);
}

void sph_pass_density(const struct sph_params *p, const struct kern *k, struct part_store *s,
                      const struct nlist *l)
{
    const int dim = p->dim;
    const double *pos = s->pos, *vel = s->vel, *vvis = s->vvis, *rho = s->rho, *mass = s->mass;
    /* F of each pair from the list build (same positions), and -m_b/rho_b per entry */
    const double *fl = l->f_ok && l->f_h == k->h ? l->f : NULL;
    const size_t nall = s->n + s->n_ghost;
    double *nvol = l->tmp && l->cap_tmp >= nall ? l->tmp : NULL;
    if (nvol)
        for (size_t b = 0; b < nall; b++) nvol[b] = -mass[b] / rho[b];
    for (size_t a = 0; a < s->n; a++) {
        const double xa0 = pos[3 * a], xa1 = pos[3 * a + 1], xa2 = pos[3 * a + 2];
        const double va0 = vel[3 * a], va1 = vel[3 * a + 1], va2 = vel[3 * a + 2];
        const double rhoa = rho[a];
        double drho = 0.0, diff = 0.0;
        double g[9] = {0}; /* g[3*i+j] = d v_i / d x_j */
        for (size_t q = l->start[a]; q < l->start[a + 1]; q++) {
            const size_t b = (size_t)l->nbr[q];
            const double r0 = xa0 - pos[3 * b], r1 = xa1 - pos[3 * b + 1], r2 = xa2 - pos[3 * b + 2];
            const double rr = r0 * r0 + r1 * r1 + r2 * r2;
            const double F = fl ? fl[q] : kern_f(k, sqrt(rr));
            const double mb = mass[b];
            /* eq. 5 in the velocity-difference form: drho_a/dt = sum m_b v_ab . grad W */
            drho += mb * F *
                    ((va0 - vel[3 * b]) * r0 + (va1 - vel[3 * b + 1]) * r1 + (va2 - vel[3 * b + 2]) * r2);
            /* velocity gradient from differences (eq. 4), with the wall's no-slip images:
             * dv_i/dx_j = -sum V_b v_ab,i F r_ab,j */
            const double u0 = va0 - vvis[3 * b], u1 = va1 - vvis[3 * b + 1], u2 = va2 - vvis[3 * b + 2];
            const double w = (nvol ? nvol[b] : -mb / rho[b]) * F;
            g[0] += w * u0 * r0;
            g[1] += w * u0 * r1;
            g[2] += w * u0 * r2;
            g[3] += w * u1 * r0;
            g[4] += w * u1 * r1;
            g[5] += w * u1 * r2;
            g[6] += w * u2 * r0;
            g[7] += w * u2 * r1;
            g[8] += w * u2 * r2;
            /* delta-SPH (Molteni & Colagrossi 2009): 2 sum V_b psi_ab r.gradW / (r^2+eta^2), psi_ab =
             * rho_a - rho_b, less rho0 g.r_ab / c0^2 in Fourtakas et al.'s (2019) form */
            if (p->diffusion) {
                double psi = rhoa - rho[b];
                if (p->delta_hydro) psi -= p->drho_h[0] * r0 + p->drho_h[1] * r1 + p->drho_h[2] * r2;
                diff += mb / rho[b] * psi * F * rr / (rr + p->eta2);
            }
        }
        if (p->diffusion) drho += 2.0 * p->delta_hc0 * diff;
        s->drho[a] = drho;
        /* |S| = sqrt(2 S_ij S_ij), S = (G + G^T)/2 */
        double s2 = 0.0;
        for (int i = 0; i < dim; i++)
            for (int j = 0; j < dim; j++) {
                const double sij = 0.5 * (g[3 * i + j] + g[3 * j + i]);
                s2 += sij * sij;
            }
        const double l2 = p->mixing ? s->lmix[a] * s->lmix[a] : p->ls2;
        s->nut[a] = p->eddy ? l2 * sqrt(2.0 * s2) : 0.0;
        /* tangential divergence for eq. 10: div v - n.G.n */
        const double *n = s->wnorm + 3 * a;
        double tr = 0.0, ngn = 0.0;
        for (int i = 0; i < dim; i++) {
            tr += g[3 * i + i];
            for (int j = 0; j < dim; j++) ngn += n[i] * g[3 * i + j] * n[j];
        }
        s->divt[a] = tr - ngn;
    }
}

void sph_pass_force(const struct sph_params *p, const struct kern *k, struct part_store *s,
                    const struct nlist *l)
{
    /* velocities enter only the viscous terms here: those of the no-slip images */
    const double *pos = s->pos, *vel = s->vvis, *rho = s->rho, *mass = s->mass, *pres = s->pres,
                 *nut = s->nut;
    /* Kajtar-Monaghan form (eq. 2-3) reproduces nu lap(v) with the factor 2(d+2) for
     * divergence-free flow (Monaghan 2005, sec. 4.3); verified by the Poiseuille and
     * Couette start-up tests, not copied. */
    const double kfac = 2.0 * (p->dim + 2);
    const int morris = p->visc_form == VISC_MORRIS;
    /* F of each pair from the list build (same positions), and p_b/rho_b^2 per entry */
    const double *fl = l->f_ok && l->f_h == k->h ? l->f : NULL;
    const size_t nall = s->n + s->n_ghost;
    double *prr = l->tmp && l->cap_tmp >= nall ? l->tmp : NULL;
    if (prr)
        for (size_t b = 0; b < nall; b++) prr[b] = pres[b] / (rho[b] * rho[b]);
    for (size_t a = 0; a < s->n; a++) {
        const double xa0 = pos[3 * a], xa1 = pos[3 * a + 1], xa2 = pos[3 * a + 2];
        const double va0 = vel[3 * a], va1 = vel[3 * a + 1], va2 = vel[3 * a + 2];
        const double rhoa = rho[a], pa = pres[a] / (rhoa * rhoa), nuta = nut[a];
        double ax = 0.0, ay = 0.0, az = 0.0;
        for (size_t q = l->start[a]; q < l->start[a + 1]; q++) {
            const size_t b = (size_t)l->nbr[q];
            const double r0 = xa0 - pos[3 * b], r1 = xa1 - pos[3 * b + 1], r2 = xa2 - pos[3 * b + 2];
            const double rr = r0 * r0 + r1 * r1 + r2 * r2;
            const double F = fl ? fl[q] : kern_f(k, sqrt(rr));
            const double u0 = va0 - vel[3 * b], u1 = va1 - vel[3 * b + 1], u2 = va2 - vel[3 * b + 2];
            const double mb = mass[b], rhob = rho[b];
            /* Pressure: the symmetric form (p_a/rho_a^2 + p_b/rho_b^2), which conserves
             * momentum exactly, instead of the paper's (1/rho_a)(p_a/rho_a + p_b/rho_b). */
            double pab = pa + (prr ? prr[b] : pres[b] / (rhob * rhob));
            /* wall.tension = off: an image stands for the wall, which pushes water but does
             * not pull it; where the water under a grate's brink goes into tension its
             * images pulled it onto the walls, the guard held it at d_min, and particles
             * crowded on the corner line of a bar and the shaft wall (docs/method.md) */
            if (pab < 0.0 && !p->wall_pull && part_is_image(s, b)) pab = 0.0;
            const double fp = -mb * pab * F;
            ax += fp * r0;
            ay += fp * r1;
            az += fp * r2;
            /* molecular (eq. 2) plus eddy (eq. 3) viscosity, arithmetic mean of nut */
            const double nuab = p->nu + 0.5 * (nuta + nut[b]);
            if (morris) {
                /* Morris et al. 1997: sum m_b (mu_a + mu_b)/(rho_a rho_b) (r.gradW)/(r^2+eta^2) v_ab */
                const double fv = mb * 2.0 * nuab / (0.5 * (rhoa + rhob)) * F * rr / (rr + p->eta2);
                ax += fv * u0;
                ay += fv * u1;
                az += fv * u2;
            } else {
                /* Kajtar & Monaghan: 2(d+2) sum m_b nu_ab (v_ab.r_ab)/(rho_ab (r^2+eta^2)) gradW */
                const double fv = mb * kfac * nuab * (u0 * r0 + u1 * r1 + u2 * r2) /
                                  (0.5 * (rhoa + rhob) * (rr + p->eta2)) * F;
                ax += fv * r0;
                ay += fv * r1;
                az += fv * r2;
            }
        }
        if (p->av > 0.0) {
            /* Monaghan (1992) artificial viscosity on approaching pairs: the dissipation
             * that lets a particle lattice settle (docs/validation.md, hydrostatic tank) */
            for (size_t q = l->start[a]; q < l->start[a + 1]; q++) {
                const size_t b = (size_t)l->nbr[q];
                const double r0 = xa0 - pos[3 * b], r1 = xa1 - pos[3 * b + 1], r2 = xa2 - pos[3 * b + 2];
                const double vr =
                    (va0 - vel[3 * b]) * r0 + (va1 - vel[3 * b + 1]) * r1 + (va2 - vel[3 * b + 2]) * r2;
                if (vr >= 0.0) continue;
                const double rr = r0 * r0 + r1 * r1 + r2 * r2;
                const double F = fl ? fl[q] : kern_f(k, sqrt(rr));
                const double fa = mass[b] * p->av * vr / ((rr + p->eta2) * 0.5 * (rhoa + rho[b])) * F;
                ax += fa * r0;
                ay += fa * r1;
                az += fa * r2;
            }
        }
        s->acc[3 * a] = ax + p->gravity[0];
        s->acc[3 * a + 1] = ay + p->gravity[1];
        s->acc[3 * a + 2] = az + p->gravity[2];
    }
}

/* Floating-point operations per list entry (pair a-b, a owned) of one step, counted by
 * reading the pair loops above and the list build's kernel factor (cells.c: kern_factors),
 * for make bench's share of the compute roof. Each +, -, *, /, sqrt counts 1 (an FMA the
 * compiler forms counts 2, as the peak does), a sign flip, a compare or a select 0; a
 * subexpression written twice (w * u_i of the velocity gradient) counts once.
 *  - kernel factor F, once per pair at the list build: sqrt, q = r/h, 2 - q, the inner
 *    piece sg(-3 + 2.25 q) (3), the outer -0.75 sg t t / q (3): 9;
 *  - density pass: r_ab 3, r^2 5, continuity m_b F (v_ab . r_ab) 11, v_a - vvis_b 3,
 *    w = -V_b F 1, the velocity gradient's 9 terms w u_i r_j 21: 44; delta-SPH adds
 *    m_b/rho_b (rho_a - rho_b) F r^2/(r^2 + eta^2) and its sum: 8; its Fourtakas form
 *    the hydrostatic part g.r_ab (3 products, 2 sums) taken out: 6 more;
 *  - force pass: r_ab 3, r^2 5, vvis_ab 3, p_a/rho_a^2 + p_b/rho_b^2 1, -m_b pab F 2, its
 *    3 components 6, nu_ab 3; Morris m_b 2 nu_ab / rho_ab F r^2/(r^2 + eta^2) 9 and its
 *    3 components 6 (38), or Kajtar-Monaghan's (v_ab . r_ab) form 14 + 6 (43);
 *  - artificial viscosity (alpha > 0), a second loop: r_ab 3, v_ab . r_ab 8, and for an
 *    approaching pair r^2 5, the factor 8, its components 6: 30, counted for every pair.
 * Not counted: the list build's distance test of every candidate (8 per candidate, more
 * candidates than pairs), the per-particle work outside the loops, the wall queries and
 * the wall law's sampling. */
double sph_flop_per_pair(const struct sph_params *p)
{
    double f = 9.0 + 44.0 + (p->visc_form == VISC_MORRIS ? 38.0 : 43.0);
    if (p->diffusion) f += p->delta_hydro ? 14.0 : 8.0;
    if (p->av > 0.0) f += 30.0;
    return f;
}
