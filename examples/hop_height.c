/*
 * hop_height: an apex-height controller on BioBiped1 (experiment 3), through the control
 * callback of the step-by-step simulator: 10 cm apexes for 8 s, then 15 cm for 8 s.
 *
 *   hop_height [duration]     (default 16 s; the target changes at half of it)
 *
 * Prints every flight (touchdown time, apex above the standing hip height, target, the ankle
 * wind-up of the push that made it) and, for each target, its last five apexes. The
 * controller is examples/hop_control.h (the C twin of biobiped.control.ApexHeightController).
 */
#include "hop_control.h"

int main(int argc, char **argv) {
  const double duration = argc > 1 ? atof(argv[1]) : 16.0;
  bb_sim_model m;
  bb_sim_data *d;
  bb_sim_metrics me;
  hop_control c;
  int rc, i, k;
  if (!(duration > 1.0)) {
    fprintf(stderr, "usage: hop_height [duration > 1 s]\n");
    return 2;
  }
  hop_control_default(&c, 0);
  c.ntarget = 2;
  c.target_start[0] = 0.0;
  c.target_apex[0] = 0.10;
  c.target_start[1] = 0.5 * duration;
  c.target_apex[1] = 0.15;
  if (hop_control_setup(&m, &d, &c) != 0) return 1;
  bb_sim_set_stop(d, duration);
  rc = bb_sim_step(&m, d, duration);
  if (rc != BB_OK) {
    fprintf(stderr, "hop_height: %s\n", bb_sim_data_error(d));
    return 1;
  }
  bb_sim_data_metrics(&m, d, &me);
  for (i = 0; i < c.nhops; i++)
    printf("hop %2d  t = %7.3f s  apex %6.2f cm  target %5.1f cm  ankle wind-up %.3f rad\n", i + 1,
           c.hop_t[i], 100 * c.hop_apex[i], 100 * c.hop_target[i], c.hop_ankle[i]);
  for (k = 0; k < c.ntarget; k++) {
    /* The last five flights that ended while this target was commanded. */
    int idx[5], n = 0;
    double worst = 0.0;
    for (i = c.nhops - 1; i >= 0 && n < 5; i--)
      if (c.hop_target[i] == c.target_apex[k]) idx[n++] = i;
    printf("target %.1f cm: last %d apexes", 100 * c.target_apex[k], n);
    for (i = n - 1; i >= 0; i--) {
      printf(" %.2f", 100 * c.hop_apex[idx[i]]);
      worst = hop_max(worst, hop_abs(c.hop_apex[idx[i]] - c.target_apex[k]));
    }
    printf(" cm, largest error %.2f cm\n", 100 * worst);
  }
  printf("%d flights in %g s, %.1f J per leg, %ld integrator steps\n", c.nhops, duration,
         me.energy_leg, me.nsteps);
  free(c.row);
  bb_sim_data_free(d);
  return 0;
}
