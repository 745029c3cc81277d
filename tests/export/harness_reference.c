/* Closes the sampled loop in C around one exported controller (ctrl.h, prefix m, double)
 * and the exact ZOH plant of plant.h behind its input characteristic (PLANT_DEADZONE, the
 * operations of analysis/input_map.h), tracking the reference profile of plant.h: level i
 * of REF_LEVELS held for REF_HOLD samples each. Prints "<k> <r> <y>" per sample (y before
 * the sample's control update, as the simulation reads it). Compiled by export_test with
 * -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Werror. */
#include <stddef.h>
#include <stdio.h>

#include "ctrl.h"
#include "plant.h"

static double plant_input(double u) {
  const double w = u - PLANT_U0;
  return w > PLANT_UPPER ? w - PLANT_UPPER : (w < PLANT_LOWER ? w - PLANT_LOWER : w - w);
}

int main(void) {
  static const double levels[] = {REF_LEVELS};
  const size_t count = sizeof levels / sizeof levels[0];
  double x[PLANT_N], next[PLANT_N], ring[PLANT_D + 1];
  size_t slot = 0, i, j, k;
  m_pid_state s;
  for (i = 0; i < PLANT_N; ++i) x[i] = 0.0;
  for (i = 0; i < PLANT_D + 1; ++i) ring[i] = 0.0;
  m_pid_reset(&s, 0.0);
  for (k = 0; k < count * REF_HOLD; ++k) {
    const size_t following = slot + 1 == PLANT_D + 1 ? 0 : slot + 1;
    const double u_old = ring[slot], u_next = ring[following], r = levels[k / REF_HOLD];
    double y = 0.0, u, v, u_new;
    for (i = 0; i < PLANT_N; ++i) y += plant_c[i] * x[i];
    u = m_pid_step(&M_PID_COEFFS, &s, r, y);
    v = plant_input(u);
    u_new = PLANT_D == 0 ? v : u_next;
    for (i = 0; i < PLANT_N; ++i) {
      double value = plant_gamma_a[i] * u_old + plant_gamma_b[i] * u_new;
      for (j = 0; j < PLANT_N; ++j) value += plant_phi[i * PLANT_N + j] * x[j];
      next[i] = value;
    }
    for (i = 0; i < PLANT_N; ++i) x[i] = next[i];
    ring[slot] = v;
    slot = following;
    printf("%lu %.17g %.17g\n", (unsigned long)k, r, y);
  }
  return 0;
}
