/*
 * alternate: alternate hopping on BioBiped1 (experiment 3): one leg at a time, the legs in
 * turn (antiphase), the other retracted, with 7 cm apexes; through the control callback.
 *
 *   alternate [duration]      (default 10 s)
 *
 * Prints every flight (which leg pushed, its apex) and the time each leg touched the ground,
 * both together and neither. The controller is examples/hop_control.h with `alternate` set.
 */
#include "hop_control.h"

int main(int argc, char **argv) {
  const double duration = argc > 1 ? atof(argv[1]) : 10.0;
  bb_sim_model m;
  bb_sim_data *d;
  bb_sim_metrics me;
  hop_control c;
  double *buf;
  size_t nw = 0, r, both = 0, none = 0, counted = 0;
  bb_sim_output out;
  int rc, i, k, igy[4];
  if (!(duration > 1.0)) {
    fprintf(stderr, "usage: alternate [duration > 1 s]\n");
    return 2;
  }
  hop_control_default(&c, 1);
  c.ntarget = 1;
  c.target_start[0] = 0.0;
  c.target_apex[0] = 0.07;
  c.ankle[0] = c.ankle[1] = 0.5;
  c.ankle_lo = 0.1;
  c.ankle_hi = 0.8;
  if (hop_control_setup(&m, &d, &c) != 0) return 1;
  /* Outputs at 500 Hz, to count the time in contact. */
  out.rate = 500.0;
  out.capacity = (size_t)(duration * out.rate) + 2;
  out.buffer = buf = malloc(out.capacity * (size_t)bb_sim_nchannel() * sizeof(double));
  out.nwritten = &nw;
  bb_sim_set_output(d, &out);
  bb_sim_set_stop(d, duration);
  rc = bb_sim_step(&m, d, duration);
  if (rc != BB_OK) {
    fprintf(stderr, "alternate: %s\n", bb_sim_data_error(d));
    return 1;
  }
  bb_sim_data_metrics(&m, d, &me);
  for (i = 0; i < c.nhops; i++)
    printf("hop %2d  t = %7.3f s  pushed by leg %d  apex %6.2f cm  target %.1f cm\n", i + 1,
           c.hop_t[i], c.hop_leg[i], 100 * c.hop_apex[i], 100 * c.hop_target[i]);
  for (k = 0; k < 4; k++) igy[k] = c.igrf_y[k / 2][k % 2];
  for (r = 0; r < nw; r++) {
    const double *row = buf + r * (size_t)bb_sim_nchannel();
    const int left = row[igy[0]] + row[igy[1]] > c.contact_force;
    const int right = row[igy[2]] + row[igy[3]] > c.contact_force;
    if (row[0] < m.metrics_skip) continue;
    counted++;
    both += left && right;
    none += !left && !right;
  }
  printf("after %g s: duty factor %.2f (left), %.2f (right); both feet down %.0f %% of the time, "
         "in the air %.0f %%\n", m.metrics_skip, me.duty_factor[0], me.duty_factor[1],
         100.0 * (double)both / (double)counted, 100.0 * (double)none / (double)counted);
  printf("%d flights in %g s, %.1f J per leg\n", c.nhops, duration, me.energy_leg);
  free(buf);
  free(c.row);
  bb_sim_data_free(d);
  return 0;
}
