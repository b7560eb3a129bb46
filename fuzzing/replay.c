/*
 * A main() for the harnesses without libFuzzer: runs LLVMFuzzerTestOneInput on every file
 * named on the command line (directories: every file in them), for builds with any C compiler,
 * under valgrind, or to replay a crash with a debugger. POSIX (dirent) for directories.
 *
 *   cc -Iinclude -Ifuzzing fuzzing/fuzz_sim.c fuzzing/replay.c build/libbiobiped.a -lnlopt -lm
 *   ./a.out fuzzing/corpus/sim crash-1234
 *
 * Each input gets FUZZ_REPLAY_TIMEOUT seconds (default 60; 0: no limit): past that SIGALRM
 * ends the process, as libFuzzer's -timeout would (the name of the input is printed first).
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static unsigned limit = 60;
static int verbose = 0;

static int run_file(const char *path) {
  FILE *f = fopen(path, "rb");
  uint8_t *buf;
  long n;
  if (f == NULL || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET)) {
    fprintf(stderr, "replay: cannot read %s\n", path);
    if (f) fclose(f);
    return 1;
  }
  buf = malloc((size_t)n + 1);
  if (buf == NULL || fread(buf, 1, (size_t)n, f) != (size_t)n) {
    fprintf(stderr, "replay: cannot read %s\n", path);
    free(buf);
    fclose(f);
    return 1;
  }
  fclose(f);
  if (verbose) fprintf(stderr, "replay: %s\n", path);
  alarm(limit);
  LLVMFuzzerTestOneInput(buf, (size_t)n);
  alarm(0);
  free(buf);
  return 0;
}

int main(int argc, char **argv) {
  int i, files = 0, bad = 0;
  const char *t = getenv("FUZZ_REPLAY_TIMEOUT");
  if (t) limit = (unsigned)atoi(t);
  verbose = getenv("FUZZ_REPLAY_VERBOSE") != NULL;
  for (i = 1; i < argc; i++) {
    struct stat st;
    if (stat(argv[i], &st) == 0 && S_ISDIR(st.st_mode)) {
      DIR *d = opendir(argv[i]);
      struct dirent *e;
      while (d && (e = readdir(d)) != NULL) {
        char path[4096];
        if (e->d_name[0] == '.') continue;
        snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
        bad += run_file(path);
        files++;
      }
      if (d) closedir(d);
    } else {
      bad += run_file(argv[i]);
      files++;
    }
  }
  printf("replay: %d inputs, %d unreadable\n", files, bad);
  return bad ? 1 : 0;
}
