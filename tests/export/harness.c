/* Closes the sampled loop in C: the exported controllers (headers ctrl_a.h and ctrl_b.h,
 * prefixes a and b, possibly of different real types) against the exact ZOH plant of
 * plant.h, with identune's own operation order (analysis/simulation.cpp), behind the
 * plant's input characteristic v = dz(u - u0) when plant.h defines PLANT_DEADZONE (the
 * operations of analysis/input_map.h). Prints
 * "<tag> <k> <u[k] as a hex float>" for every sample, so that the test can compare bit for
 * bit. Compiled by export_test with -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Werror. */
#include <stddef.h>
#include <stdio.h>

#include "ctrl_a.h"
#include "ctrl_b.h"
#include "plant.h"

#ifdef PLANT_DEADZONE
static double plant_input(double u) {
  const double w = u - PLANT_U0;
  return w > PLANT_UPPER ? w - PLANT_UPPER : (w < PLANT_LOWER ? w - PLANT_LOWER : w - w);
}
#else
static double plant_input(double u) { return u; }
#endif

#define DEFINE_RUN(NAME, REAL, STATE, COEFFS, RESET, STEP)                        \
  static void NAME(const char* tag) {                                             \
    double x[PLANT_N], next[PLANT_N], ring[PLANT_D + 1];                          \
    size_t slot = 0, i, j;                                                        \
    int k;                                                                        \
    STATE s;                                                                      \
    for (i = 0; i < PLANT_N; ++i) x[i] = 0.0;                                     \
    for (i = 0; i < PLANT_D + 1; ++i) ring[i] = 0.0;                              \
    RESET(&s, (REAL)0.0);                                                         \
    for (k = 0; k < STEPS; ++k) {                                                 \
      const size_t following = slot + 1 == PLANT_D + 1 ? 0 : slot + 1;            \
      const double u_old = ring[slot], u_next = ring[following];                  \
      double y = 0.0, u, v, u_new;                                                \
      for (i = 0; i < PLANT_N; ++i) y += plant_c[i] * x[i];                       \
      u = (double)STEP(&COEFFS, &s, (REAL)1.0, (REAL)y);                          \
      v = plant_input(u);                                                         \
      u_new = PLANT_D == 0 ? v : u_next;                                          \
      for (i = 0; i < PLANT_N; ++i) {                                             \
        double value = plant_gamma_a[i] * u_old + plant_gamma_b[i] * u_new;      \
        for (j = 0; j < PLANT_N; ++j) value += plant_phi[i * PLANT_N + j] * x[j]; \
        next[i] = value;                                                          \
      }                                                                           \
      for (i = 0; i < PLANT_N; ++i) x[i] = next[i];                               \
      ring[slot] = v;                                                             \
      slot = following;                                                           \
      printf("%s %d %a\n", tag, k, u);                                            \
    }                                                                             \
  }

DEFINE_RUN(run_a, a_real, a_pid_state, A_PID_COEFFS, a_pid_reset, a_pid_step)
DEFINE_RUN(run_b, b_real, b_pid_state, B_PID_COEFFS, b_pid_reset, b_pid_step)

int main(void) {
  run_a("a");
  run_b("b");
  return 0;
}
