/*
 * Tests of the batch runner (csrc/sim/bb_sim_batch.c):
 *  - the results of a batch are bit for bit those of one bb_sim_run per job, on 1, 2 and n
 *    threads (metrics, time series, final states);
 *  - a failing job in the middle (a model not set up, a duration beyond the step budget, a
 *    diverging model) keeps its own code and message and the others their results;
 *  - bad arguments are refused; a progress callback sees every job and can stop the batch;
 *    a job's own progress callback stops its run mid-way.
 * Built with -DBB_NO_THREADS as well (make test-c), where every thread count runs serially.
 */
#include <stdlib.h>
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"

enum { NJOB = 5 };
static const double DURATION = 0.6, RATE = 100.0;

/* Experiment `experiment`, with the knee motors' P gain kp_knee [V/rad] where it is > 0 (it acts
 * from the first instant, unlike GAS, which stays slack in the first 0.6 s of the guide
 * postures). */
static bb_sim_model model(int experiment, double kp_knee) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  if (kp_knee > 0.0) m.kp[0][BB_KNEE] = m.kp[1][BB_KNEE] = kp_knee;
  BB_CHECK_MSG(bb_sim_setup(&m, msg, sizeof msg) == BB_OK, "%s", msg);
  return m;
}

typedef struct buffers {
  double rows[NJOB][320 * 200]; /* room for every channel (276 with the energy budget) */
  size_t nwritten[NJOB];
  double x_end[NJOB][BB_SIM_MAXSTATE];
  bb_sim_output out[NJOB];
} buffers;

/* Jobs over the given models, each with its own output buffer and final state. */
static void make_jobs(bb_sim_job *jobs, const bb_sim_model *models, buffers *b) {
  int i;
  const int nch = bb_sim_nchannel();
  BB_CHECK((size_t)nch * (size_t)(DURATION * RATE + 2) <= sizeof b->rows[0] / sizeof(double));
  memset(b, 0, sizeof *b);
  for (i = 0; i < NJOB; i++) {
    b->out[i].rate = RATE;
    b->out[i].buffer = b->rows[i];
    b->out[i].capacity = (size_t)(DURATION * RATE) + 1;
    b->out[i].nwritten = &b->nwritten[i];
    memset(&jobs[i], 0, sizeof jobs[i]);
    jobs[i].model = &models[i];
    jobs[i].duration = DURATION;
    jobs[i].out = &b->out[i];
    jobs[i].x_end = b->x_end[i];
  }
}

static int same_job(const bb_sim_job *a, const buffers *ba, const bb_sim_job *b,
                    const buffers *bb, int i) {
  const int nch = bb_sim_nchannel();
  return a[i].rc == b[i].rc && strcmp(a[i].message, b[i].message) == 0 &&
         memcmp(&a[i].metrics, &b[i].metrics, sizeof a[i].metrics) == 0 &&
         ba->nwritten[i] == bb->nwritten[i] &&
         memcmp(ba->rows[i], bb->rows[i], ba->nwritten[i] * (size_t)nch * sizeof(double)) == 0 &&
         memcmp(ba->x_end[i], bb->x_end[i], sizeof ba->x_end[i]) == 0;
}

static int count_calls(void *ctx, int done, int n) {
  int *calls = (int *)ctx;
  (void)n;
  calls[0]++;
  if (done > calls[1]) calls[1] = done;
  return 0;
}

static int stop_after_two(void *ctx, int done, int n) {
  (void)ctx;
  (void)n;
  return done >= 2;
}

static void test_threads_bit_identical(void) {
  static bb_sim_model models[NJOB];
  static bb_sim_job ref[NJOB], jobs[NJOB];
  static buffers bref, b;
  const int counts[] = {1, 2, NJOB, 16};
  char msg[256];
  int i, c;
  for (i = 0; i < NJOB; i++) models[i] = model(4, 20.0 + 4.0 * i);
  /* The reference: one bb_sim_run per job. */
  make_jobs(ref, models, &bref);
  for (i = 0; i < NJOB; i++) {
    ref[i].rc = bb_sim_run(&models[i], NULL, DURATION, ref[i].out, &ref[i].metrics,
                           ref[i].x_end, NULL, NULL, msg, sizeof msg);
    BB_CHECK(ref[i].rc == BB_OK);
    strcpy(ref[i].message, "");
    BB_CHECK(bref.nwritten[i] == (size_t)(DURATION * RATE) + 1);
  }
  /* The designs differ, so the runs do: a batch that mixed them up would be caught. */
  BB_CHECK(ref[0].metrics.energy_leg != ref[1].metrics.energy_leg);
  for (c = 0; c < (int)(sizeof counts / sizeof counts[0]); c++) {
    int calls[2] = {0, 0};
    make_jobs(jobs, models, &b);
    BB_CHECK(bb_sim_run_many(jobs, NJOB, counts[c], count_calls, calls) == BB_OK);
    for (i = 0; i < NJOB; i++) BB_CHECK_MSG(same_job(jobs, &b, ref, &bref, i), "threads %d, job %d",
                                            counts[c], i);
    BB_CHECK(calls[0] == NJOB && calls[1] == NJOB);
  }
}

static void test_failure_in_the_middle(void) {
  static bb_sim_model models[NJOB];
  static bb_sim_job ref[NJOB], jobs[NJOB];
  static buffers bref, b;
  char msg[256];
  int i, t;
  for (i = 0; i < NJOB; i++) models[i] = model(3, 0.0);
  models[1].ready = 0;                            /* not set up */
  models[3].max_steps = 10;                       /* the duration is beyond its budget */
  make_jobs(ref, models, &bref);
  for (i = 0; i < NJOB; i++)
    ref[i].rc = bb_sim_run(&models[i], NULL, DURATION, ref[i].out, &ref[i].metrics,
                           ref[i].x_end, NULL, NULL, ref[i].message, sizeof ref[i].message);
  BB_CHECK(ref[1].rc == BB_ERR_INVALID && ref[3].rc == BB_ERR_STEPSIZE);
  for (t = 1; t <= 3; t++) {
    make_jobs(jobs, models, &b);
    jobs[2].model = NULL;
    BB_CHECK(bb_sim_run_many(jobs, NJOB, t, NULL, NULL) == BB_OK);
    BB_CHECK(jobs[0].rc == BB_OK && jobs[4].rc == BB_OK);
    BB_CHECK(jobs[1].rc == BB_ERR_INVALID && strstr(jobs[1].message, "bb_sim_setup"));
    BB_CHECK(jobs[2].rc == BB_ERR_NULL && strstr(jobs[2].message, "model"));
    BB_CHECK(jobs[3].rc == BB_ERR_STEPSIZE && strstr(jobs[3].message, "max_steps"));
    for (i = 0; i < NJOB; i++)
      if (i != 2) BB_CHECK_MSG(same_job(jobs, &b, ref, &bref, i), "threads %d, job %d", t, i);
  }
  (void)msg;
}

static void test_arguments_and_stop(void) {
  static bb_sim_model models[NJOB];
  static bb_sim_job jobs[NJOB];
  static buffers b;
  int i, nrun = 0, nstopped = 0;
  for (i = 0; i < NJOB; i++) models[i] = model(3, 0.0);
  make_jobs(jobs, models, &b);
  BB_CHECK(bb_sim_run_many(jobs, -1, 1, NULL, NULL) == BB_ERR_RANGE);
  BB_CHECK(bb_sim_run_many(jobs, NJOB, 0, NULL, NULL) == BB_ERR_RANGE);
  BB_CHECK(bb_sim_run_many(NULL, NJOB, 1, NULL, NULL) == BB_ERR_NULL);
  BB_CHECK(bb_sim_run_many(NULL, 0, 1, NULL, NULL) == BB_OK);
  /* Stopped after the second run finishes: on one thread exactly two have run. */
  BB_CHECK(bb_sim_run_many(jobs, NJOB, 1, stop_after_two, NULL) == BB_OK);
  for (i = 0; i < NJOB; i++) {
    if (jobs[i].rc == BB_OK) nrun++;
    if (jobs[i].rc == BB_ERR_INTERRUPTED && strstr(jobs[i].message, "not run")) nstopped++;
  }
  BB_CHECK(nrun == 2 && nstopped == NJOB - 2);
  BB_CHECK(jobs[0].rc == BB_OK && jobs[1].rc == BB_OK);
  /* On two threads, at least two and at most three (one more was under way) have run. */
  make_jobs(jobs, models, &b);
  BB_CHECK(bb_sim_run_many(jobs, NJOB, 2, stop_after_two, NULL) == BB_OK);
  for (nrun = 0, i = 0; i < NJOB; i++) nrun += jobs[i].rc == BB_OK;
  BB_CHECK(nrun >= 2 && nrun <= 3);
}

/* A job's own progress callback (bb_sim_job.progress) stops its run mid-way, so that a batch
 * of long runs can stop within a fraction of a second (Python's Ctrl-C); jobs without one run
 * to their end, and a run that was not stopped is bit for bit as without a callback. */
static int stop_past(void *ctx, double t, double t_end) {
  (void)t_end;
  return t > *(const double *)ctx;
}

static int never(void *ctx, double t, double t_end) {
  (void)ctx;
  (void)t;
  (void)t_end;
  return 0;
}

static void test_job_progress_stops_its_run(void) {
  static bb_sim_model models[NJOB];
  static bb_sim_job ref[NJOB], jobs[NJOB];
  static buffers bref, b;
  double at = 0.2;
  int i, c;
  const int counts[] = {1, 2};
  for (i = 0; i < NJOB; i++) models[i] = model(4, 0.0);
  make_jobs(ref, models, &bref);
  BB_CHECK(bb_sim_run_many(ref, NJOB, 1, NULL, NULL) == BB_OK);
  for (c = 0; c < 2; c++) {
    make_jobs(jobs, models, &b);
    jobs[1].progress = stop_past;
    jobs[1].progress_ctx = &at;
    jobs[3].progress = never;
    BB_CHECK(bb_sim_run_many(jobs, NJOB, counts[c], NULL, NULL) == BB_OK);
    BB_CHECK_MSG(jobs[1].rc == BB_ERR_INTERRUPTED, "rc %d", jobs[1].rc);
    BB_CHECK(jobs[1].metrics.t_end > at && jobs[1].metrics.t_end < at + 0.05);
    for (i = 0; i < NJOB; i++)
      if (i != 1) BB_CHECK_MSG(same_job(ref, &bref, jobs, &b, i), "job %d", i);
  }
}

int main(void) {
  BB_RUN(test_job_progress_stops_its_run);
  BB_RUN(test_threads_bit_identical);
  BB_RUN(test_failure_in_the_middle);
  BB_RUN(test_arguments_and_stop);
  return tst_summary("test_sim_batch");
}
