/*
 * biobiped-hop: run one of the paper's hopping experiments in the C simulator and print its
 * Table V row beside the paper's, for users who work in C. Links only libbiobiped.
 *
 *   biobiped-hop --experiment N [--duration S] [--integrator rosw|rosw-fixed|dp5|rk4]
 *                [--rtol R] [--step H] [--no-header] [--csv | --json]
 *
 * Output: a labelled table by default (--no-header drops the column labels; --header, the old
 * opt-in, is still accepted); --csv the same rows as comma-separated values with a header
 * line; --json one object with the key names of `biobiped hop --json` (SI units in the key
 * names, full precision, null for what a run does not have).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "biobiped/biobiped.h"

/* Table V of the paper: energy [J] of hip, knee, ankle and leg; duty factor and ground
 * clearance [m] of runs 3 and 4 (0 where not reported). */
static const double paper[5][6] = {{0, 0, 0, 0, 0, 0},
                                   {39.0458, 43.9008, 6.3861, 89.3327, 0, 0},
                                   {63.5794, 58.5832, 6.4685, 128.6311, 0, 0},
                                   {42.8959, 46.5979, 10.1847, 99.6787, 0.30, 0.13},
                                   {54.2539, 49.5667, 8.4033, 112.2286, 0.29, 0.14}};

static const char *const joint_key[BB_NJOINT] = {"hip", "knee", "ankle"};

enum { FMT_TEXT, FMT_CSV, FMT_JSON };

static void usage(FILE *f) {
  fprintf(f, "usage: biobiped-hop --experiment N [--duration S] [--integrator rosw|rosw-fixed|"
             "dp5|rk4] [--rtol R] [--step H] [--no-header] [--csv | --json]\n"
             "  N: 1..4 (Table III) or 0 (all structures); S: simulated seconds (default 10)\n"
             "  R: relative tolerance in (0, 1); H: the fixed step [s] > 0 (rosw-fixed, rk4)\n"
             "  prints a labelled table (--no-header: without the labels), CSV or JSON\n");
}

/* The value of option opt as a finite number, the whole text of it ("1e-3x", "nan", "inf"
 * and an overflow like "1e999" are refused); else one line naming the option, and -1. */
static int parse_double(const char *opt, const char *s, double *v) {
  char *end;
  *v = strtod(s, &end);
  if (end == s || *end != '\0' || !isfinite(*v)) {
    fprintf(stderr, "biobiped-hop: %s: expected a finite number, got '%s'\n", opt, s);
    return -1;
  }
  return 0;
}

/* One line naming the option, its rule and the value given; the exit status of a usage error. */
static int bad_value(const char *opt, const char *rule, const char *s) {
  fprintf(stderr, "biobiped-hop: %s: must be %s (got '%s')\n", opt, rule, s);
  return 2;
}

/* A model check that failed on a field an option sets ("rtol: must be ..."), told as that
 * option's error: 1 if msg is about field, else 0. */
static int option_error(const char *msg, const char *field, const char *opt) {
  const size_t n = strlen(field);
  if (strncmp(msg, field, n) != 0 || msg[n] != ':') return 0;
  fprintf(stderr, "biobiped-hop: %s%s\n", opt, msg + n);
  return 1;
}

/* Processor time [s] (C99 has no wall clock; a run is one busy thread, so they agree). */
static double wall(void) { return (double)clock() / CLOCKS_PER_SEC; }

/* The duty factor and ground clearance of a run: the means over the legs. */
static double mean2(const double v[BB_NLEG]) { return 0.5 * (v[0] + v[1]); }

static void print_text(const bb_sim_metrics *me, int experiment, double rtf, int header) {
  if (header)
    printf("%-4s %-6s %9s %9s %9s %9s %6s %9s   %s\n", "exp", "", "hip [J]", "knee [J]",
           "ankle [J]", "leg [J]", "duty", "clear [m]", "(simulated s per CPU s)");
  printf("%-4d %-6s %9.2f %9.2f %9.2f %9.2f %6.3f %9.3f   (%.0fx, %ld steps)\n", experiment,
         "ours", me->energy_joint[BB_HIP], me->energy_joint[BB_KNEE], me->energy_joint[BB_ANKLE],
         me->energy_leg, mean2(me->duty_factor), mean2(me->ground_clearance), rtf, me->nsteps);
  if (experiment >= 1) {
    const double *p = paper[experiment];
    printf("%-4d %-6s %9.2f %9.2f %9.2f %9.2f", experiment, "paper", p[0], p[1], p[2], p[3]);
    if (p[4] > 0)
      printf(" %6.2f %9.2f\n", p[4], p[5]);
    else
      printf(" %6s %9s\n", "-", "-");
  }
}

/* A number for CSV and JSON: shortest round-trip form; non-finite values as `none`. */
static void put_num(double v, const char *none) {
  if (isfinite(v))
    printf("%.17g", v);
  else
    printf("%s", none);
}

/* One row per source (ours, paper); empty fields where a source has no value. Columns as the
 * JSON keys. */
static void print_csv(const bb_sim_model *m, const bb_sim_metrics *me, int experiment, double rtf,
                      int header) {
  const int ground = m->ground_enabled != 0;
  int j;
  if (header)
    printf("experiment,source,hip_J,knee_J,ankle_J,leg_J,duty_factor,ground_clearance_m,"
           "hop_height_m,steps,realtime_factor\n");
  printf("%d,ours", experiment);
  for (j = 0; j < BB_NJOINT; j++) {
    putchar(',');
    put_num(me->energy_joint[j], "");
  }
  putchar(',');
  put_num(me->energy_leg, "");
  printf(",");
  if (ground) put_num(mean2(me->duty_factor), "");
  printf(",");
  if (ground) put_num(mean2(me->ground_clearance), "");
  printf(",");
  if (ground) put_num(me->hop_height, "");
  printf(",%ld,", me->nsteps);
  put_num(rtf, "");
  putchar('\n');
  if (experiment >= 1) {
    const double *p = paper[experiment];
    printf("%d,paper", experiment);
    for (j = 0; j < 4; j++) printf(",%.7g", p[j]);
    if (p[4] > 0)
      printf(",%.7g,%.7g,,,\n", p[4], p[5]);
    else
      printf(",,,,,\n");
  }
}

static void print_json(const bb_sim_model *m, const bb_sim_metrics *me, int experiment,
                       double duration, double rtf) {
  const int ground = m->ground_enabled != 0;
  int j;
  printf("{\n \"experiment\": %d,\n \"duration_s\": ", experiment);
  put_num(duration, "null");
  printf(",\n \"simulated_s\": ");
  put_num(me->t_end, "null");
  printf(",\n \"energy_J\": {");
  for (j = 0; j < BB_NJOINT; j++) {
    printf("\"%s\": ", joint_key[j]);
    put_num(me->energy_joint[j], "null");
    printf(", ");
  }
  printf("\"leg\": ");
  put_num(me->energy_leg, "null");
  printf("},\n \"duty_factor\": ");
  put_num(ground ? mean2(me->duty_factor) : NAN, "null");
  printf(",\n \"ground_clearance_m\": ");
  put_num(ground ? mean2(me->ground_clearance) : NAN, "null");
  printf(",\n \"hop_height_m\": ");
  put_num(ground ? me->hop_height : NAN, "null");
  printf(",\n \"flights\": %d,\n \"peak_grf_bw\": ", me->nflights);
  put_num(me->peak_grf, "null");
  printf(",\n \"mean_peak_grf_bw\": ");
  put_num(me->mean_peak_grf, "null");
  printf(",\n \"max_voltage_V\": ");
  put_num(me->max_abs_voltage, "null");
  printf(",\n \"max_command_voltage_V\": ");
  put_num(me->max_command_voltage, "null");
  printf(",\n \"steps\": %ld,\n \"rejected_steps\": %ld,\n \"realtime_factor\": ",
         me->nsteps, me->nrejected);
  put_num(rtf, "null");
  printf(",\n \"paper\": ");
  if (experiment >= 1) {
    const double *p = paper[experiment];
    printf("{\"hip\": %.7g, \"knee\": %.7g, \"ankle\": %.7g, \"leg\": %.7g", p[0], p[1],
           p[2], p[3]);
    if (p[4] > 0) printf(", \"duty_factor\": %.7g, \"ground_clearance\": %.7g", p[4], p[5]);
    printf("}");
  } else {
    printf("null");
  }
  printf("\n}\n");
}

int main(int argc, char **argv) {
  int experiment = -1, integrator = -1, header = 1, format = FMT_TEXT, i, rc;
  int have_rtol = 0, have_step = 0;
  double duration = 10.0, rtol = 0.0, step = 0.0, t0, el, rtf;
  char msg[512];
  bb_sim_model m;
  bb_sim_metrics me;
  for (i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    double d;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      usage(stdout);
      return 0;
    } else if (!strcmp(a, "--header") || !strcmp(a, "--no-header")) {
      header = !strcmp(a, "--header");
    } else if (!strcmp(a, "--csv") || !strcmp(a, "--json")) {
      const int f = !strcmp(a, "--csv") ? FMT_CSV : FMT_JSON;
      if (format != FMT_TEXT && format != f) {
        fprintf(stderr, "biobiped-hop: --csv, --json: choose one output format\n");
        return 2;
      }
      format = f;
    } else if (strcmp(a, "--experiment") && strcmp(a, "--duration") && strcmp(a, "--rtol") &&
               strcmp(a, "--step") && strcmp(a, "--integrator")) {
      fprintf(stderr, "biobiped-hop: unknown option '%s'\n", a);
      usage(stderr);
      return 2;
    } else if (v == NULL) {
      fprintf(stderr, "biobiped-hop: %s: missing value\n", a);
      return 2;
    } else if (!strcmp(a, "--experiment")) {
      /* The range first: converting a double outside int's range is undefined. */
      if (parse_double(a, v, &d)) return 2;
      if (!(d >= 0 && d <= BB_NEXPERIMENT) || d != (int)d)
        return bad_value(a, "an experiment number 0..4 (Table III; 0: all structures)", v);
      experiment = (int)d;
      i++;
    } else if (!strcmp(a, "--duration")) {
      if (parse_double(a, v, &duration)) return 2;
      if (!(duration > 0.0)) return bad_value(a, "a number of seconds > 0", v);
      i++;
    } else if (!strcmp(a, "--rtol")) {
      if (parse_double(a, v, &rtol)) return 2;
      if (!(rtol > 0.0 && rtol < 1.0)) return bad_value(a, "a relative tolerance in (0, 1)", v);
      have_rtol = 1;
      i++;
    } else if (!strcmp(a, "--step")) {
      if (parse_double(a, v, &step)) return 2;
      if (!(step > 0.0)) return bad_value(a, "a step in seconds > 0", v);
      have_step = 1;
      i++;
    } else { /* --integrator */
      integrator = !strcmp(v, "rosw") ? BB_INT_ROSW : !strcmp(v, "rosw-fixed") ? BB_INT_ROSW_FIXED
                   : !strcmp(v, "dp5") ? BB_INT_DP5 : !strcmp(v, "rk4") ? BB_INT_RK4 : -1;
      if (integrator < 0) {
        fprintf(stderr, "biobiped-hop: --integrator: expected rosw, rosw-fixed, dp5 or rk4\n");
        return 2;
      }
      i++;
    }
  }
  if (experiment < 0) {
    usage(stderr);
    return 2;
  }
  if ((rc = bb_sim_default(&m, experiment, NULL, msg, sizeof msg)) != BB_OK) {
    fprintf(stderr, "biobiped-hop: %s (%s)\n", msg, bb_result_name(rc));
    return 1;
  }
  if (integrator >= 0) m.integrator = integrator;
  if (have_rtol) m.rtol = rtol;
  if (have_step) m.h_fixed = step;
  if ((rc = bb_sim_setup(&m, msg, sizeof msg)) != BB_OK) {
    /* The model's finer limits of what the options set are usage errors of those options. */
    if (option_error(msg, "rtol", "--rtol") || option_error(msg, "h_fixed", "--step")) return 2;
    fprintf(stderr, "biobiped-hop: %s (%s)\n", msg, bb_result_name(rc));
    return 1;
  }
  if (duration > bb_sim_max_duration(&m)) {
    fprintf(stderr, "biobiped-hop: --duration: must be at most %g s, the step budget max_steps "
            "= %d steps of at most %g s (got %g)\n", bb_sim_max_duration(&m), m.max_steps,
            bb_sim_max_duration(&m) / m.max_steps, duration);
    return 2;
  }
  t0 = wall();
  rc = bb_sim_run(&m, NULL, duration, NULL, &me, NULL, NULL, NULL, msg, sizeof msg);
  el = wall() - t0;
  if (rc != BB_OK) {
    fprintf(stderr, "biobiped-hop: %s (%s)\n", msg, bb_result_name(rc));
    return 1;
  }
  rtf = el > 0 ? duration / el : 0.0;
  if (format == FMT_JSON)
    print_json(&m, &me, experiment, duration, rtf);
  else if (format == FMT_CSV)
    print_csv(&m, &me, experiment, rtf, header);
  else
    print_text(&me, experiment, rtf, header);
  return 0;
}
