/* main.c - bench_lanes: the paper plant's RK4 step (with the Table 1 stepper), then the rigid
 * body's (with the stepper, the renormalisation and the domain check), at every ISA level
 * this processor has, best of 3, in plant steps per CPU second (CPU time: the machine may be
 * shared), and the digest of the final states, the same at every level. Prints figures, asserts
 * nothing; not part of the tests. Build and run: benchmarks/lanes/run.sh. */
#include <stdio.h>

double plant_scalar(unsigned long *digest);
double plant_sse2(unsigned long *digest);
double plant_avx2(unsigned long *digest);
double plant_avx512(unsigned long *digest);
double rigid_scalar(unsigned long *digest);
double rigid_sse2(unsigned long *digest);
double rigid_avx2(unsigned long *digest);
double rigid_avx512(unsigned long *digest);

/* One plant's table: each level the processor has, best of 3. */
static void table(const char *plant, double (*const run[4])(unsigned long *), const int available[4])
{
    const char *names[4] = {"scalar", "sse2", "avx2", "avx512"};
    const int widths[4] = {1, 2, 4, 8};
    double scalar_rate = 0;
    int i, r;
    printf("%s\nlevel   W  M plant-steps/s (CPU)  x scalar  digest of the final states\n", plant);
    for (i = 0; i < 4; ++i) {
        double best = 1e30;
        unsigned long digest = 0;
        if (!available[i])
            continue;
        for (r = 0; r < 3; ++r) {
            const double s = run[i](&digest);
            if (s < best)
                best = s;
        }
        if (i == 0)
            scalar_rate = 64.0 * 30000 / best;
        printf("%-6s  %d  %20.1f  %8.2f  %016lx\n", names[i], widths[i], 64.0 * 30000 / best / 1e6,
               64.0 * 30000 / best / scalar_rate, digest);
    }
}

int main(void)
{
    double (*const paper[4])(unsigned long *) = {plant_scalar, plant_sse2, plant_avx2,
                                                 plant_avx512};
    double (*const rigid[4])(unsigned long *) = {rigid_scalar, rigid_sse2, rigid_avx2,
                                                 rigid_avx512};
    int available[4] = {1, 1, 0, 0};
    __builtin_cpu_init();
    available[2] = __builtin_cpu_supports("x86-64-v3") != 0;
    available[3] = __builtin_cpu_supports("x86-64-v4") != 0;
    table("the paper's plant", paper, available);
    table("the rigid body (Crazyflie, aero on)", rigid, available);
    return 0;
}
