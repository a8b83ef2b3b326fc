/* What --check says about a scene beyond its geometry: the physics on, the measured cost,
 * and the findings of the speed-accuracy chart and the stability map (advice.h). The
 * figures quoted are those of docs/speed_accuracy.md (the quick chart, `make chart`, and
 * the stability map, scripts/stability_map.py); when the chart is redrawn and a figure
 * changes, the sentence here changes with it. */
#include "advice.h"

#include <math.h>
#include <mpi.h>

#include "errors.h"
#include "kernel.h"
#include "particles.h"

/* The untimed first steps (the first neighbour search fills caches and pages) and the
 * timed ones: at least ADVICE_MIN_STEPS, at most ADVICE_MAX_STEPS or the wall budget. */
#define ADVICE_WARMUP 1
#define ADVICE_MIN_STEPS 3
#define ADVICE_MAX_STEPS 100

static const char *visc_name(int f) { return f == VISC_MORRIS ? "morris" : "km"; }

static const char *wall_name(int w)
{
    return w == WALL_LAW ? "wall law" : w == WALL_FREE_SLIP ? "free slip" : "no slip";
}

void advice_physics(const struct scene *sc, FILE *out)
{
    int sinks = 0;
    for (int i = 0; i < sc->nsink; i++) sinks += !sc->sink[i].generated;
    fprintf(out, "  physics: %d-D; %s kernel, h = %g dx; viscosity %s (nu = %g m2/s)", sc->dim,
            sc->kernel == KERN_WENDLAND ? "Wendland C2" : "cubic spline", sc->h_factor, visc_name(sc->visc_form),
            sc->nu);
    if (sc->eddy_viscosity)
        fprintf(out, ", eddy viscosity %s", sc->eddy_model == EDDY_SMAGORINSKY ? "Smagorinsky" : "mixing length");
    else
        fprintf(out, ", no eddy viscosity");
    fprintf(out, ", delta-SPH %s", sc->density_diffusion ? "on" : "off");
    if (sc->alpha > 0.0) fprintf(out, ", artificial viscosity alpha = %g", sc->alpha);
    fprintf(out, "; walls: %s", wall_name(sc->wall_mode));
    if (sc->wall_mode == WALL_LAW) fprintf(out, " (ks = %g m)", sc->ks);
    fprintf(out, ", edges %s", sc->wall_edges == EDGES_PLANE ? "plane" : "edge");
    fprintf(out, "; %d inflow(s) (%d from gutters), %d rain box(es), %d sink(s) and %d grate(s), %d probe(s)\n",
            sc->ninflow, sc->ngutter, sc->nrain, sinks, sc->ngrate, sc->nprobe);
}

void advice_measure(struct sim *m, const struct scene *sc, double wall_s, struct advice_cost *c)
{
    int stop = 0;
    MPI_Comm_size(m->comm, &c->nranks);
    c->steps = 0, c->wall = 0.0, c->sim_time = 0.0, c->psteps = 0.0, c->unstable = 0;
    double local = 0.0, t0 = 0.0, tsim0 = 0.0;
    m->t_stop = 0.0;
    for (long k = 0; !stop && m->t < sc->t_end; k++) {
        if (k == ADVICE_WARMUP) t0 = MPI_Wtime(), tsim0 = m->t;
        if (k >= ADVICE_WARMUP) local += (double)m->s.n;
        if (sim_step(m) != ISPH_OK) {
            c->unstable = 1;
            break;
        }
        if (k >= ADVICE_WARMUP) {
            c->steps++;
            c->wall = MPI_Wtime() - t0;
            stop = c->steps >= ADVICE_MAX_STEPS || (c->steps >= ADVICE_MIN_STEPS && c->wall >= wall_s);
        }
        MPI_Bcast(&stop, 1, MPI_INT, 0, m->comm); /* rank 0's clock decides for all */
    }
    MPI_Bcast(&c->wall, 1, MPI_DOUBLE, 0, m->comm);
    c->sim_time = m->t - tsim0;
    MPI_Allreduce(&local, &c->psteps, 1, MPI_DOUBLE, MPI_SUM, m->comm);
    const double n = (double)m->s.n;
    MPI_Allreduce(&n, &c->particles, 1, MPI_DOUBLE, MPI_SUM, m->comm);
}

void advice_cost_print(const struct scene *sc, const struct advice_cost *c, FILE *out)
{
    if (c->unstable) {
        fprintf(out, "  warning: the run went unstable in its first steps, before the cost could be measured\n");
        return;
    }
    if (c->steps < 1 || c->wall <= 0.0 || c->sim_time <= 0.0) {
        fprintf(out, "  cost: not measured (t_end reached in the first step)\n");
        return;
    }
    const double dt = c->sim_time / (double)c->steps;
    const double rate = c->psteps / (c->wall * c->nranks);       /* particle-steps/s per core */
    const double core_s = c->wall * c->nranks / c->sim_time;      /* core-seconds per simulated s */
    const double to_end = c->wall / c->sim_time * sc->t_end;      /* wall seconds to t_end */
    fprintf(out,
            "  cost, measured over %ld steps of this build on %d rank(s): dt = %.3g s (%.3g steps per simulated "
            "second), %.3g particle-steps/s per core\n",
            c->steps, c->nranks, dt, 1.0 / dt, rate);
    char when[32];
    if (to_end < 120.0)
        snprintf(when, sizeof when, "%.0f s", to_end);
    else if (to_end < 7200.0)
        snprintf(when, sizeof when, "%.0f min", to_end / 60.0);
    else
        snprintf(when, sizeof when, "%.1f h", to_end / 3600.0);
    fprintf(out,
            "    %.3g core-seconds per simulated second at %.0f particles; t_end = %g s in about %s of wall time "
            "on %d rank(s)\n",
            core_s, c->particles, sc->t_end, when, c->nranks);
    fprintf(out, "    (a first-steps estimate: inflow and rain add particles, and the step follows the flow)\n");
}

/* A flow without gravity or periodic along an axis (Couette, Poiseuille, the open
 * channel) is driven at speeds that sim_largest_speed's free fall does not measure, with
 * a c0 of its own: the c0 rules below are not applied to it. */
static int advice_driven(const struct scene *sc)
{
    const double g2 = sc->gravity[0] * sc->gravity[0] + sc->gravity[1] * sc->gravity[1] +
                      sc->gravity[2] * sc->gravity[2];
    return g2 == 0.0 || sc->periodic[0] || sc->periodic[1] || sc->periodic[2];
}

/* The stability map's jets: a 2-D jet falling 0.12 m on a floor stopped at its first impact
 * (exit 2, the water hammer) wherever c0 was below ADVICE_JET_C0 x its speed at the floor,
 * Vi = sqrt(V^2 + 2 g 0.12 m): 4.7 x and 2.5 x stopped, with delta-SPH on and off; 7.9 x and
 * more ran. The speed an inflow's water can reach is its face speed with the fall from the
 * face to the domain's floor added, sqrt(V^2 + 2 g dz): more than sim_largest_speed's larger
 * of the two, which the automatic c0 (10 x) takes; the automatic c0 kept every jet mapped
 * above 8 x. */
#define ADVICE_JET_C0 5.0

static void advice_jets(const struct scene *sc, double c0, FILE *out)
{
    const int vert = scene_vertical_axis(sc);
    const double g = sqrt(sc->gravity[0] * sc->gravity[0] + sc->gravity[1] * sc->gravity[1] +
                          sc->gravity[2] * sc->gravity[2]);
    for (int i = 0; i < sc->ninflow; i++) {
        const struct scene_inflow *f = &sc->inflow[i];
        const double fall = fmax(f->hi[vert] - sc->lo[vert], 0.0);
        const double vi = sqrt(f->velocity * f->velocity + 2.0 * g * fall);
        if (f->velocity <= 0.0 || c0 >= ADVICE_JET_C0 * vi) continue;
        fprintf(out,
                "  warning: inflow.%s's water can reach %.3g m/s (%g m/s and a %.3g m fall): c0 = %g m/s is %.2g x "
                "that; the stability map's jet on a floor stopped at its first impact below %g x "
                "(docs/speed_accuracy.md, \"Jets and impacts\")\n",
                f->name, vi, f->velocity, fall, c0, c0 / vi, ADVICE_JET_C0);
    }
}

/* The stability map (the 2-D dam break through its impact at a/dx = 10 and 20): with
 * delta-SPH off c0 >= 10 v and CFL <= 0.6 were stable, with it on c0 >= 5 v and CFL <= 0.8
 * (the largest CFL mapped); v is the largest speed the scene can make. */
static void advice_stability(const struct scene *sc, double c0, FILE *out)
{
    const double v = sim_largest_speed(sc), f = advice_driven(sc) ? INFINITY : c0 / v;
    const double fmin = sc->density_diffusion ? 5.0 : 10.0, cmax = sc->density_diffusion ? 0.8 : 0.6;
    const char *dsph = sc->density_diffusion ? "on" : "off";
    if (f < fmin * (1.0 - 1e-6))
        fprintf(out,
                "  warning: c0 = %g m/s is %.3g x the largest speed (%g m/s); the stability map's dam break "
                "went unstable in its impact below %g x with delta-SPH %s (docs/speed_accuracy.md)\n",
                c0, f, v, fmin, dsph);
    advice_jets(sc, c0, out);
    if (sc->cfl > cmax * (1.0 + 1e-6))
        fprintf(out,
                "  warning: CFL %g is above %g, the largest the stability map found stable with delta-SPH %s "
                "(docs/speed_accuracy.md)\n",
                sc->cfl, cmax, dsph);
}

/* The stability map's thin plates: still water 0.2 m | 0.1 m deep across a vertical plate
 * (dx = 5 mm) stayed at rest (the hydrostatic tank's 1 % of sqrt(g H)) only where the plate
 * was at least ADVICE_PLATE_DX thick; thinner, each side's kernel and wall images reach the
 * other side's water through it. --check sees the water it starts with: a solid box thinner
 * than that along an axis with initial fluid blocks against both of its faces across that
 * axis (within the kernel's support 2h), the two blocks and the box sharing a span in the
 * other axes. Water that arrives later (inflow, overtopping) it cannot foresee. */
#define ADVICE_PLATE_DX 6.0

/* 1 if fluid blocks lie against both faces of box b across axis a, wet at the same place */
static int advice_wet_both(const struct scene *sc, const struct scene_solid *b, int a)
{
    const double reach = 2.0 * sc->h_factor * sc->dx;
    for (int i = 0; i < sc->nfluid; i++) {
        const struct scene_fluid *lo = &sc->fluid[i];
        if (lo->hi[a] > b->lo[a] + 1e-9 || lo->hi[a] < b->lo[a] - reach) continue;
        for (int j = 0; j < sc->nfluid; j++) {
            const struct scene_fluid *hi = &sc->fluid[j];
            if (hi->lo[a] < b->hi[a] - 1e-9 || hi->lo[a] > b->hi[a] + reach) continue;
            int shared = 1;
            for (int k = 0; k < sc->dim; k++)
                if (k != a && fmin(fmin(lo->hi[k], hi->hi[k]), b->hi[k]) <=
                                  fmax(fmax(lo->lo[k], hi->lo[k]), b->lo[k]))
                    shared = 0;
            if (shared) return 1;
        }
    }
    return 0;
}

static void advice_plates(const struct scene *sc, FILE *out)
{
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *b = &sc->solid[i];
        if (b->kind != SOLID_BOX || b->hollow || b->generated) continue;
        for (int a = 0; a < sc->dim; a++) {
            const double t = (b->hi[a] - b->lo[a]) / sc->dx;
            if (t >= ADVICE_PLATE_DX * (1.0 - 1e-6) || !advice_wet_both(sc, b, a)) continue;
            fprintf(out,
                    "  warning: box.%s is %.2g dx thick across %c with water on both sides: the stability "
                    "map's plate between two pools moved the still water (or stopped with exit 2) below %g dx; "
                    "thicken it or refine dx (docs/speed_accuracy.md, \"Thin plates\")\n",
                    b->name, t, "xyz"[a], ADVICE_PLATE_DX);
            break;
        }
    }
}

/* The stability map's narrow gaps: a 2-D slot between two plates 1 dx wide clogged (at most 8
 * particles through), 2 dx passed a third to a half of the 8-dx slot's discharge, 4 dx 0.66-0.83
 * of it, 6 dx within 5 %. --check sees the gaps between two solid boxes of the scene's own (not
 * the generated grates, which the gap rule refuses below 4 dx): boxes apart by less than
 * ADVICE_GAP_DX along one axis and overlapping along the others, the slot's middle not inside
 * a third box. */
#define ADVICE_GAP_DX 4.0

static int advice_is_user_box(const struct scene_solid *b)
{
    return b->kind == SOLID_BOX && !b->hollow && !b->generated;
}

/* Copy c of box b (its repeat): its corners */
static void advice_copy(const struct scene_solid *b, int c, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) lo[k] = b->lo[k] + c * b->step[k], hi[k] = b->hi[k] + c * b->step[k];
}

/* 1 if the point x lies inside a solid box (any copy) other than the two copies that make the
 * slot: a third box filling the gap */
static int advice_filled(const struct scene *sc, int pi, int pc, int qi, int qc, const double x[3])
{
    for (int i = 0; i < sc->nsolid; i++) {
        const struct scene_solid *b = &sc->solid[i];
        if (b->kind != SOLID_BOX || b->hollow) continue;
        for (int c = 0; c < b->repeat; c++) {
            if ((i == pi && c == pc) || (i == qi && c == qc)) continue;
            double lo[3], hi[3];
            advice_copy(b, c, lo, hi);
            int in = 1;
            for (int k = 0; k < sc->dim; k++) in &= x[k] > lo[k] && x[k] < hi[k];
            if (in) return 1;
        }
    }
    return 0;
}

/* The slot between copy pc of box pi and copy qc of box qi: its width (m) and axis, or -1
 * where they are not apart along exactly one axis with a span across it */
static int advice_slot(const struct scene *sc, int pi, int pc, int qi, int qc, double *gap, double mid[3])
{
    double plo[3], phi[3], qlo[3], qhi[3];
    advice_copy(&sc->solid[pi], pc, plo, phi);
    advice_copy(&sc->solid[qi], qc, qlo, qhi);
    int axis = -1;
    for (int k = 0; k < sc->dim; k++) {
        const double d = fmax(qlo[k] - phi[k], plo[k] - qhi[k]);
        mid[k] = 0.5 * (fmax(plo[k], qlo[k]) + fmin(phi[k], qhi[k]));
        if (d > -1e-9 * sc->dx && d <= 1e-9 * sc->dx) return -1; /* touching: no span across */
        if (d > 0.0) {
            if (axis >= 0) return -1; /* apart along two axes: a corner, not a slot */
            axis = k, *gap = d;
        }
    }
    return axis;
}

/* The narrowest open slot between the copies of boxes i and j (i == j: between a box's own
 * copies), its axis (-1: none under ADVICE_GAP_DX) and the number of such slots */
static int advice_narrowest(const struct scene *sc, int i, int j, double *narrow, int *count)
{
    int axis = -1;
    *count = 0;
    for (int ci = 0; ci < sc->solid[i].repeat; ci++)
        for (int cj = j == i ? ci + 1 : 0; cj < sc->solid[j].repeat; cj++) {
            double gap = 0.0, mid[3] = {0.0, 0.0, 0.0};
            const int a = advice_slot(sc, i, ci, j, cj, &gap, mid);
            if (a < 0 || gap >= ADVICE_GAP_DX * sc->dx * (1.0 - 1e-6) || advice_filled(sc, i, ci, j, cj, mid))
                continue;
            if (axis < 0 || gap < *narrow) *narrow = gap, axis = a;
            ++*count;
        }
    return axis;
}

static void advice_gaps(const struct scene *sc, FILE *out)
{
    for (int i = 0; i < sc->nsolid; i++)
        for (int j = i; j < sc->nsolid && advice_is_user_box(&sc->solid[i]); j++) {
            double gap = 0.0;
            int n = 0;
            const int axis = advice_is_user_box(&sc->solid[j]) ? advice_narrowest(sc, i, j, &gap, &n) : -1;
            if (axis < 0) continue;
            fprintf(out,
                    "  warning: box.%s and box.%s leave %d gap(s) under %g dx, the narrowest %.2g dx wide across "
                    "%c: the stability map's slot clogged at 1 dx and passed 0.35-0.48 of the 8-dx discharge at "
                    "2 dx, 0.66-0.83 at 4 dx, within 5 %% at 6 dx (docs/speed_accuracy.md, \"Narrow gaps\")\n",
                    sc->solid[i].name, sc->solid[j].name, n, ADVICE_GAP_DX, gap / sc->dx, "xyz"[axis]);
        }
}

/* The kernel and its h, from the chart's tank and the stability map's long runs (the still
 * tank at dx = 2 cm): the cubic spline at h = 1.3 dx paired its lattice between 4 and 8 s (49 %
 * of the particles within dx/2 of another at 8 s, the pressure 12.8 % off), at h = 1.732 dx
 * within 2 s; Wendland C2 did not pair at h = 1.3 or 2 dx, its pressure 5-9 % off at h = 1.3 dx
 * (its sum over the lattice) and within 1.3 % at 2 dx. */
static void advice_kernel(const struct scene *sc, const char *ref, FILE *out)
{
    if (sc->kernel == KERN_WENDLAND) {
        if (sc->h_factor < 1.9)
            fprintf(out,
                    "  chart: Wendland C2 at h = %g dx; in the still tank it held the lattice, its pressure 5-9 %% "
                    "off at h = 1.3 dx and within 1.3 %% at h = 2 dx %s\n",
                    sc->h_factor, ref);
        return;
    }
    if (sc->h_factor > 1.5)
        fprintf(out,
                "  chart: h = %g dx; at h = 1.732 dx the cubic spline pairs particles in still water (the "
                "hydrostatic pressure 60 x worse) and the dam break's front moved by under 5 %%, for more pairs "
                "per particle %s\n",
                sc->h_factor, ref);
    else if (sc->t_end > 4.0 && !advice_driven(sc))
        fprintf(out,
                "  chart: t_end = %g s with the cubic spline; the still tank paired its lattice between 4 and 8 s "
                "(49 %% of the particles within dx/2 of another, the pressure 12.8 %% off at 8 s); "
                "physics.kernel = wendland with h = 2 dx held it (0.7 %%) %s\n",
                sc->t_end, ref);
}

void advice_chart(const struct scene *sc, double c0, FILE *out)
{
    advice_gaps(sc, out);
    advice_stability(sc, c0, out);
    advice_plates(sc, out);
    const double f = advice_driven(sc) ? 0.0 : c0 / sim_largest_speed(sc);
    const char *ref = "(docs/speed_accuracy.md)";
    if (sc->cfl < 0.4 * (1.0 - 1e-6))
        fprintf(out,
                "  chart: CFL %g; CFL 0.4 gave the errors of CFL 0.2 for 0.61-0.63 x the cost on the dam break and "
                "the hydrostatic tank (inlet scenes not charted) %s\n",
                sc->cfl, ref);
    if (f > 10.0 * (1.0 + 1e-6))
        fprintf(out,
                "  chart: c0 is %.3g x the largest speed; 20 x gave the dam break's errors of 10 x for 1.46 x "
                "the cost %s\n",
                f, ref);
    advice_kernel(sc, ref, out);
    if (!sc->density_diffusion && !advice_driven(sc))
        fprintf(out,
                "  chart: delta-SPH is off; on, it cost the dam break +-1 %% and cut its wall-pressure swing 5-12 "
                "x, and the sag's discharge error fell from 0.21 to 0.15 %s\n",
                ref);
    /* the stability map's narrow gaps: a 2-D slot 2-8 dx wide stopped at its sharp lip
     * (density -25 %) with both of these, at every width and h; either one off carried it */
    if (!sc->density_diffusion && sc->layer_tension && !advice_driven(sc))
        fprintf(out,
                "  warning: delta-SPH off and wall.layer_tension on: the stability map's slot in a floor plate "
                "went unstable at its sharp lip at every width (2-8 dx); water over a sharp edge needs either "
                "one changed %s\n",
                ref);
    if (sc->wall_mode == WALL_NO_SLIP && sc->eddy_viscosity)
        fprintf(out,
                "  chart: no-slip walls with the eddy viscosity; without the wall law the open channel's mean "
                "velocity missed the log law's by 79 %% %s\n",
                ref);
}
