/*
 * The control callback's cost at 1 kHz (benchmarks/bench_control.py builds and times it):
 * experiment 3's built-in gait, but from a callback that writes the built-in reference
 * (angle and speed, for the end of each period) as interpolated points every 1 ms, as a
 * user's trajectory generator would. The physics is the built-in run's (tests: its energies
 * within 0.05 %), so the difference in speed is the cost of the control at 1 kHz.
 *
 *   bench_control_callback duration     prints the leg energy and the integrator steps
 */
#include <stdio.h>
#include <stdlib.h>

#include <biobiped/biobiped.h>

static int points(const bb_sim_model *m, const bb_sim_data *d, double u[BB_NLEG][BB_NJOINT],
                  void *user) {
  bb_sim_ctrl *c = bb_sim_data_ctrl((bb_sim_data *)user); /* the block itself */
  double th[BB_NLEG][BB_NJOINT];
  int l, j;
  bb_sim_builtin_reference(m, bb_sim_data_time(d) + m->control_period, th, c->thetadot);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) u[l][j] = th[l][j];
  return 0;
}

int main(int argc, char **argv) {
  const double duration = argc > 1 ? atof(argv[1]) : 10.0;
  bb_sim_model m;
  bb_sim_data *d;
  bb_sim_metrics me;
  char msg[512];
  int l, j;
  if (bb_sim_default(&m, 3, NULL, msg, sizeof msg) != BB_OK ||
      bb_sim_setup(&m, msg, sizeof msg) != BB_OK ||
      (d = bb_sim_data_create(&m, msg, sizeof msg)) == NULL) {
    fprintf(stderr, "%s\n", msg);
    return 1;
  }
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) bb_sim_data_ctrl(d)->mode[l][j] = BB_CTRL_INTERPOLATED;
  bb_sim_set_control(d, points, d);
  bb_sim_set_stop(d, duration);
  if (bb_sim_step(&m, d, duration) != BB_OK) {
    fprintf(stderr, "%s\n", bb_sim_data_error(d));
    return 1;
  }
  bb_sim_data_metrics(&m, d, &me);
  printf("energy %.4f J per leg, %ld steps, %ld rejected, %ld right-hand sides\n", me.energy_leg,
         me.nsteps, me.nrejected, me.nrhs);
  bb_sim_data_free(d);
  return 0;
}
