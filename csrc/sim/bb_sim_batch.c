/*
 * Batches of simulations on threads (docs/batch.md): bb_sim_run_many runs n jobs, each a
 * bb_sim_run of its own model, on t threads.
 *
 * The only file of the library that uses more than C99: POSIX threads. Built with BB_NO_THREADS
 * defined it uses none and runs every job in the calling thread, with the same results.
 *
 * Why the results do not depend on the thread count: every job is one bb_sim_run, which reads
 * its model and writes only its own job struct, output buffer and final state; the library
 * keeps no state between calls. Threads only decide which job runs when (they take the next
 * job index from a counter under a mutex, so that long and short runs balance), never what a
 * job computes.
 */
#ifndef BB_NO_THREADS
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#endif
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

typedef struct batch {
  bb_sim_job *jobs;
  int n;
  int next;      /* the next job index to hand out */
  int done;      /* jobs finished */
  int stopped;   /* the progress callback asked to stop */
  bb_sim_batch_fn progress;
  void *ctx;
#ifndef BB_NO_THREADS
  int threaded;  /* 1 while other threads share the batch: lock is initialised and used */
  pthread_mutex_t lock;
#endif
} batch;

static void lock(batch *b) {
#ifndef BB_NO_THREADS
  if (b->threaded) pthread_mutex_lock(&b->lock);
#else
  (void)b;
#endif
}

static void unlock(batch *b) {
#ifndef BB_NO_THREADS
  if (b->threaded) pthread_mutex_unlock(&b->lock);
#else
  (void)b;
#endif
}

static void run_job(bb_sim_job *j) {
  j->message[0] = '\0';
  if (j->model == NULL) {
    j->rc = bbu_error(BB_ERR_NULL, j->message, sizeof j->message, "model: NULL");
    return;
  }
  j->rc = bb_sim_run(j->model, j->x0, j->duration, j->out, &j->metrics, j->x_end, j->progress,
                     j->progress_ctx, j->message, sizeof j->message);
}

/* Take jobs until none is left (or the batch is stopped); report each one finished. */
static void *worker(void *arg) {
  batch *b = (batch *)arg;
  for (;;) {
    int i;
    lock(b);
    i = b->stopped || b->next >= b->n ? -1 : b->next++;
    unlock(b);
    if (i < 0) break;
    run_job(&b->jobs[i]);
    lock(b);
    b->done++;
    if (b->progress != NULL && !b->stopped && b->progress(b->ctx, b->done, b->n) != 0)
      b->stopped = 1;
    unlock(b);
  }
  return NULL;
}

int bb_sim_run_many(bb_sim_job *jobs, int n, int threads, bb_sim_batch_fn progress, void *ctx) {
  batch b;
  int i;
  if (n < 0 || threads < 1) return BB_ERR_RANGE;
  if (n == 0) return BB_OK;
  if (jobs == NULL) return BB_ERR_NULL;
  /* Every job starts as "not run", so that a stopped batch leaves its code in the rest. */
  for (i = 0; i < n; i++) {
    jobs[i].rc = BB_ERR_INTERRUPTED;
    memset(&jobs[i].metrics, 0, sizeof jobs[i].metrics);
    snprintf(jobs[i].message, sizeof jobs[i].message,
             "not run: the batch was stopped before this run started");
  }
  b.jobs = jobs;
  b.n = n;
  b.next = 0;
  b.done = 0;
  b.stopped = 0;
  b.progress = progress;
  b.ctx = ctx;
#ifndef BB_NO_THREADS
  b.threaded = 0;
  if (threads > n) threads = n;
  if (threads > BB_SIM_MAX_THREADS) threads = BB_SIM_MAX_THREADS;
  if (threads > 1 && pthread_mutex_init(&b.lock, NULL) == 0) {
    /* The thread ids live on the stack: the library allocates nothing. */
    pthread_t tid[BB_SIM_MAX_THREADS - 1];
    int started = 0;
    b.threaded = 1;
    /* Threads that cannot be started: the others, and the calling thread, take their jobs. */
    while (started < threads - 1 && pthread_create(&tid[started], NULL, worker, &b) == 0)
      started++;
    worker(&b);
    for (i = 0; i < started; i++) pthread_join(tid[i], NULL);
    pthread_mutex_destroy(&b.lock);
    return BB_OK;
  }
#else
  (void)threads;
#endif
  /* One thread (or no mutex to be had): every job in the calling thread. */
  worker(&b);
  return BB_OK;
}
