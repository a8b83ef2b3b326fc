/* Study program: uniform open-channel flow on a slope, tests/scenes/open_channel.ini (the
 * scene of tests/validate_channel.c) with any key overridden. Prints the depth-averaged velocity
 * every 0.5 s against the log-law value U = u_tau (ln(H u_tau/nu)/kappa + B - 1/kappa),
 * u_tau = sqrt(g H S). Usage: build/study_open_channel [section.key=value ...]
 * (e.g. wall.mode=no_slip for the wall law off, physics.eddy_model=mixing_length). */
#include <math.h>
#include <mpi.h>
#include <stdio.h>

#include "sim.h"

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    static struct scene sc;
    static struct sim m;
    struct err_msg e = {{0}};
    if (scene_load(&sc, "tests/scenes/open_channel.ini", (const char *const *)argv + 1, argc - 1, &e) ||
        sim_setup(&m, &sc, MPI_COMM_WORLD, &e)) {
        fprintf(stderr, "%s\n", e.text);
        return 1;
    }
    const double H = sc.fluid[0].hi[1] - sc.fluid[0].lo[1];
    const double g = sqrt(sc.gravity[0] * sc.gravity[0] + sc.gravity[1] * sc.gravity[1]);
    const double S = sc.gravity[0] / -sc.gravity[1];
    const double ut = sqrt(g * H * S);
    const double U = wall_law_channel_mean_speed(&m.law, H, ut);
    printf("H = %g m, S = %g, u_tau = %.4f m/s, log-law U = %.4f m/s\n", H, S, ut, U);
    for (int k = 1; k <= (int)(2 * sc.t_end + 0.5); k++) {
        m.t_stop = 0.5 * k;
        while (m.t < m.t_stop)
            if (sim_step(&m) != ISPH_OK) {
                fprintf(stderr, "%s\n", m.why);
                return 2;
            }
        double u = 0.0;
        for (size_t a = 0; a < m.s.n; a++) u += m.s.vel[3 * a];
        u /= (double)m.s.n;
        printf("t = %4.1f s  U = %.4f m/s (%+.1f %% of the log law)\n", m.t, u, 100 * (u - U) / U);
        fflush(stdout);
    }
    sim_free(&m);
    MPI_Finalize();
    return 0;
}
