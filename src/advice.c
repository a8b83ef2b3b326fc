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
    const char *dsph = sc->delta_form == DELTA_FOURTAKAS ? "on (fourtakas)" : "on";
    fprintf(out, ", delta-SPH %s", sc->density_diffusion ? dsph : "off");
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

/* |g| (m/s^2) */
static double advice_gravity(const struct scene *sc)
{
    return sqrt(sc->gravity[0] * sc->gravity[0] + sc->gravity[1] * sc->gravity[1] + sc->gravity[2] * sc->gravity[2]);
}

/* A flow without gravity or periodic along an axis (Couette, Poiseuille, the open
 * channel) is driven at speeds that sim_largest_speed's free fall does not measure, with
 * a c0 of its own: the c0 rules below are not applied to it. */
static int advice_driven(const struct scene *sc)
{
    return advice_gravity(sc) == 0.0 || sc->periodic[0] || sc->periodic[1] || sc->periodic[2];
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
    const double g = advice_gravity(sc);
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

/* The stability map's falling sheets: a 2-D sheet 10 dx wide falling freely from a face at V0
 * thins by continuity to b = b0 V0 / sqrt(V0^2 + 2 g z); where b was 3.2 dx at the measuring
 * depth the sheet held (at most 2.9 % of its particles outside it), at 1.7 dx and below it
 * broke into rows that flew apart (17-72 %), with delta-SPH, h = 1.732 dx or Wendland alike;
 * the threshold lies between the two. --check sees an inflow pointing down: its narrowest
 * horizontal extent thinned over the fall to the domain's floor (an upper bound: water that
 * lands on a floor sooner thins less). In 3-D a jet thins across both horizontal axes; the
 * same width rule is applied to each (ASSUMED: the map is 2-D). */
#define ADVICE_SHEET_DX 2.5

static void advice_sheets(const struct scene *sc, FILE *out)
{
    const int vert = scene_vertical_axis(sc);
    const double g = advice_gravity(sc);
    for (int i = 0; i < sc->ninflow; i++) {
        const struct scene_inflow *f = &sc->inflow[i];
        if (f->axis != vert || f->sign > 0 || f->velocity <= 0.0) continue;
        double b0 = INFINITY;
        for (int k = 0; k < sc->dim; k++)
            if (k != vert) b0 = fmin(b0, f->hi[k] - f->lo[k]);
        const double fall = fmax(f->hi[vert] - sc->lo[vert], 0.0);
        const double b = b0 * f->velocity / sqrt(f->velocity * f->velocity + 2.0 * g * fall);
        if (b >= ADVICE_SHEET_DX * sc->dx) continue;
        fprintf(out,
                "  warning: inflow.%s's water, %.2g dx wide at %g m/s, thins to %.2g dx if it falls the %.3g m to "
                "the domain's floor: the stability map's falling sheet broke into rows below about %g dx "
                "(docs/speed_accuracy.md, \"Falling sheets\")\n",
                f->name, b0 / sc->dx, f->velocity, b / sc->dx, fall, ADVICE_SHEET_DX);
    }
}

/* The stability map (the 2-D dam break through its impact at a/dx = 10 and 20): with
 * delta-SPH off c0 >= 10 v was stable, with it on c0 >= 5 v, both at every CFL up to 0.8
 * (the largest mapped); v is the largest speed the scene can make. */
static void advice_stability(const struct scene *sc, double c0, FILE *out)
{
    const double v = sim_largest_speed(sc), f = advice_driven(sc) ? INFINITY : c0 / v;
    const double fmin = sc->density_diffusion ? 5.0 : 10.0, cmax = 0.8;
    const char *dsph = sc->density_diffusion ? "on" : "off";
    if (f < fmin * (1.0 - 1e-6))
        fprintf(out,
                "  warning: c0 = %g m/s is %.3g x the largest speed (%g m/s); the stability map's dam break "
                "went unstable in its impact below %g x with delta-SPH %s (docs/speed_accuracy.md)\n",
                c0, f, v, fmin, dsph);
    advice_jets(sc, c0, out);
    advice_sheets(sc, out);
    if (sc->cfl > cmax * (1.0 + 1e-6))
        fprintf(out,
                "  warning: CFL %g is above %g, the largest the stability map's dam break ran (stable with "
                "delta-SPH off and on; docs/speed_accuracy.md)\n",
                sc->cfl, cmax);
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
    advice_geometry(sc, out);
    advice_stability(sc, c0, out);
    const double f = advice_driven(sc) ? 0.0 : c0 / sim_largest_speed(sc);
    const char *ref = "(docs/speed_accuracy.md)";
    if (sc->cfl < 0.4 * (1.0 - 1e-6))
        fprintf(out,
                "  chart: CFL %g; CFL 0.4 gave the errors of CFL 0.2 for 0.52-0.72 x the cost on the dam break and "
                "the hydrostatic tank (inlet scenes not charted) %s\n",
                sc->cfl, ref);
    if (f > 10.0 * (1.0 + 1e-6))
        fprintf(out,
                "  chart: c0 is %.3g x the largest speed; 20 x gave the dam break's errors of 10 x for 1.72 x "
                "the cost %s\n",
                f, ref);
    advice_kernel(sc, ref, out);
    /* the default is on (scene_keys.c); a scene that sets it off gets what the chart and the
     * 3-D obstacle dam break (studies/stability_obstacle) found without it */
    if (!sc->density_diffusion && !advice_driven(sc))
        fprintf(out,
                "  chart: delta-SPH is off (the default is on); on, it cost the dam break nothing measurable and "
                "cut its wall-pressure swing 7-10 x, the sag's discharge error fell from 0.21 to 0.15, and a 3-D "
                "dam break against a box on the floor ran to its end where off it stopped in the box's front "
                "corner %s\n",
                ref);
    /* the stability map's narrow gaps: a 2-D slot 2-8 dx wide stopped at its sharp lip
     * (density -25 %) with both of these, at every width and h; layer_tension off carried
     * every width, delta-SPH every width but 3 dx (it stopped at 0.27 s of 0.3). Its convex
     * edges: delta-SPH alone kept a sheet off a sloping edge running but on the slope;
     * layer_tension off let it separate (advice_geometry.c) */
    if (!sc->density_diffusion && sc->layer_tension && !advice_driven(sc))
        fprintf(out,
                "  warning: delta-SPH off and wall.layer_tension on: the stability map's slot in a floor plate "
                "went unstable at its sharp lip at every width (2-8 dx), and its sheet off a convex edge at 45-75 "
                "degrees; wall.layer_tension = off carried both, delta-SPH on the slot but at 3 dx %s\n",
                ref);
    if (sc->wall_mode == WALL_NO_SLIP && sc->eddy_viscosity)
        fprintf(out,
                "  chart: no-slip walls with the eddy viscosity; without the wall law the open channel's mean "
                "velocity missed the log law's by 79 %% %s\n",
                ref);
}
