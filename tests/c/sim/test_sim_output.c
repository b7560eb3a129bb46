/*
 * Tests of the output channels (csrc/sim/bb_sim_output.c): the group table, the names, the
 * lookup by name (with the former names), and the row writer against the quantities it
 * reads, at the current instant of a data block.
 */
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"

static void test_groups(void) {
  const int ng = bb_sim_nchannel_group(), nc = bb_sim_nchannel();
  int g, i, next = 0, nstruct = 0;
  char name[64];
  BB_CHECK(ng > 20 && bb_sim_channel_group_at(ng) == NULL && bb_sim_channel_group_at(-1) == NULL);
  for (g = 0; g < ng; g++) {
    const bb_sim_channel_group *c = bb_sim_channel_group_at(g);
    const int scalar = c->rows == 1 && c->cols == 1;
    BB_CHECK_MSG(c->first == next, "%s starts at %d, not %d", c->name, c->first, next);
    BB_CHECK(strlen(c->doc) > 3 && c->unit != NULL);
    BB_CHECK(scalar || (c->rows == BB_NLEG && (c->cols == BB_NJOINT || c->cols == BB_NSTRUCT ||
                                               c->cols == 2 || c->cols == 1)));
    nstruct += c->cols == BB_NSTRUCT && strncmp(c->name, "budget_", 7) != 0;
    /* Every channel of the group is named after it and found back by its name. */
    for (i = 0; i < c->rows * c->cols; i++) {
      BB_CHECK(bb_sim_channel(c->first + i, name, sizeof name, NULL) == BB_OK);
      BB_CHECK(strncmp(name, c->name, strlen(c->name)) == 0);
      BB_CHECK(name[strlen(c->name)] == (scalar ? '\0' : '['));
      BB_CHECK_MSG(bb_sim_channel_find(name) == c->first + i, "%s", name);
      if (c->alias[0]) {
        char old[64];
        snprintf(old, sizeof old, "%s%s", c->alias, name + strlen(c->name));
        BB_CHECK_MSG(bb_sim_channel_find(old) == c->first + i, "%s", old);
      }
    }
    next += c->rows * c->cols;
  }
  BB_CHECK(next == nc && nstruct == 4);
  /* The documented examples and the renamed groups. */
  BB_CHECK(bb_sim_channel_find("q[0][knee]") == bb_sim_channel_find("q[0][hip]") + 1);
  BB_CHECK(bb_sim_channel_find("tau[1][vas]") == bb_sim_channel_find("tau_proximal[1][vas]"));
  BB_CHECK(bb_sim_channel_find("taum[0][sol]") == bb_sim_channel_find("tau_structure_motor[0][sol]"));
  BB_CHECK(bb_sim_channel_find("tau_m[1][ankle]") == bb_sim_channel_find("tau_em[1][ankle]"));
  BB_CHECK(bb_sim_channel_find("tau2[0][gas]") == bb_sim_channel_find("tau_distal[0][gas]"));
  BB_CHECK(bb_sim_channel_find("grf_y[0][toe]") > 0 && bb_sim_channel_find("t") == 0);
  BB_CHECK(bb_sim_channel_find("q[0][elbow]") == -1 && bb_sim_channel_find("q") == -1);
  BB_CHECK(bb_sim_channel_find("q[2][hip]") == -1 && bb_sim_channel_find(NULL) == -1);
  BB_CHECK(bb_sim_channel_find("tx") == -1 && bb_sim_channel_find("") == -1);
  /* The first 150 channels keep the indices they had before the table (new ones append). */
  BB_CHECK(bb_sim_channel_find("grf_total") == 149);
}

/* The row at an instant holds what the evaluation there holds. */
static void test_row(void) {
  bb_sim_model m;
  bb_sim_data *d;
  bbs_eval e;
  double row[512], total = 0.0;
  char msg[256];
  int l, j, s, c;
  BB_CHECK(bb_sim_default(&m, 4, NULL, msg, sizeof msg) == BB_OK && bb_sim_setup(&m, msg, sizeof msg) == BB_OK);
  d = bb_sim_data_create(&m, NULL, 0);
  BB_CHECK(bb_sim_step(&m, d, 0.3456) == BB_OK && bb_sim_read(&m, d, row) == BB_OK);
  bbs_evaluate(&m, NULL, bb_sim_data_time(d), bb_sim_data_state(d), &e, NULL);
  BB_CHECK(row[bb_sim_channel_find("t")] == bb_sim_data_time(d));
  BB_CHECK(row[bb_sim_channel_find("z")] == bb_sim_data_state(d)[0]);
  BB_CHECK(row[bb_sim_channel_find("zdot")] == bb_sim_data_state(d)[m.nq]);
  for (l = 0; l < BB_NLEG; l++) {
    for (j = 0; j < BB_NJOINT; j++) {
      char name[64];
      snprintf(name, sizeof name, "qdot[%d][%s]", l, j == 0 ? "hip" : j == 1 ? "knee" : "ankle");
      BB_CHECK(row[bb_sim_channel_find(name)] == bb_sim_data_state(d)[bbs_qd(&m, l, j)]);
      BB_CHECK(row[bb_sim_channel_group_at(9)->first + 3 * l + j] == e.tau_m[l][j]); /* tau_em */
    }
    for (s = 0; s < BB_NSTRUCT; s++) {
      char name[64];
      snprintf(name, sizeof name, "tau_distal[%d][%s]", l, bb_structure_name(s));
      BB_CHECK(row[bb_sim_channel_find(name)] == e.leg[l].tau_struct[s][1]);
    }
    for (c = 0; c < 2; c++) total += e.contact_force[2 * l + c][1];
  }
  BB_CHECK(row[bb_sim_channel_find("grf_total")] == total);
  bb_sim_data_free(d);
}

int main(void) {
  BB_RUN(test_groups);
  BB_RUN(test_row);
  return tst_summary("test_sim_output");
}
