/*
 * balance: BioBiped1 standing on the planar root under a balance controller (the hip servoes
 * the trunk's pitch, the ankle's SOL the hip's position over the feet), through the control
 * callback of the step-by-step simulator, after a horizontal push at the trunk.
 *
 *   balance [impulse [duration]]     (default 2 N s forward, 10 s)
 *
 * Prints the largest |pitch|, the first time |pitch| passes 2 deg (if it does), the hip's
 * forward range and its end. The controller is examples/balance_control.h (the C twin of
 * biobiped.control.BalanceController).
 */
#include "balance_control.h"

int main(int argc, char **argv) {
  const double impulse = argc > 1 ? atof(argv[1]) : 2.0;
  const double duration = argc > 2 ? atof(argv[2]) : 10.0;
  const double deg = 180.0 / 3.14159265358979323846;
  bb_sim_model m;
  bb_sim_data *d;
  balance_control c;
  double worst = 0.0, xmin = 0.0, xmax = 0.0, t_out = -1.0, x = 0.0;
  int k, n, ip, ix;
  if (!(duration > 0.0) || !(impulse == impulse)) {
    fprintf(stderr, "usage: balance [impulse N s] [duration > 0 s]\n");
    return 2;
  }
  balance_control_default(&c);
  if (balance_control_setup(&m, &d, &c, impulse) != 0) return 1;
  ip = bb_sim_channel_find("pitch");
  ix = bb_sim_channel_find("x");
  bb_sim_set_stop(d, duration);
  n = (int)(duration / m.control_period + 0.5);
  for (k = 1; k <= n; k++) {
    double p;
    if (bb_sim_step(&m, d, k * m.control_period - bb_sim_data_time(d)) != BB_OK) {
      fprintf(stderr, "balance: %s\n", bb_sim_data_error(d));
      return 1;
    }
    bb_sim_read(&m, d, c.row);
    p = c.row[ip] * deg;
    if (p < 0.0) p = -p;
    x = c.row[ix];
    if (p > worst) worst = p;
    if (p > 2.0 && t_out < 0.0) t_out = bb_sim_data_time(d);
    if (x < xmin) xmin = x;
    if (x > xmax) xmax = x;
  }
  printf("push %.3f N s, %g s: largest |pitch| %.4f deg, ", impulse, duration, worst);
  if (t_out >= 0.0)
    printf("|pitch| > 2 deg at %.3f s, ", t_out);
  else
    printf("within 2 deg throughout, ");
  printf("hip x from %.4f to %.4f m, at the end %.4f m\n", xmin, xmax, x);
  free(c.row);
  bb_sim_data_free(d);
  return 0;
}
