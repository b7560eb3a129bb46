# biobiped - build, test and install the C library, the Python extension and the examples.
#
#   make               libbiobiped.a, libbiobiped.so and the C programs in build/
#   make test          every test: C unit tests, sanitizer and valgrind runs, pytest (+ notebooks)
#   make demo          the main job on the built-in BioBiped1 defaults
#   make install PREFIX=/usr/local    headers, libraries and biobiped.pc
#   make examples      the C examples, built against an installed copy through pkg-config
#   make bench         the benchmarks in benchmarks/ (bench-curves, bench-hop)

PREFIX ?= /usr/local
CC ?= cc
BUILD := build

# Python: by default a virtual environment .venv made from requirements-dev.txt on first use;
# `make test PYTHON=/path/to/python` uses an environment of your own instead.
VENV ?= .venv
ifdef PYTHON
PY := $(PYTHON)
PYDEPS :=
else
PY := $(VENV)/bin/python
PYDEPS := $(VENV)/.installed
endif

WARN := -Wall -Wextra -Wshadow -Wconversion -Wstrict-prototypes -Wmissing-prototypes -pedantic
CFLAGS ?= -O3 -g
# No errno from sqrt and no FP traps let loops vectorise; no FMA contraction keeps every
# CPU-specific clone of a kernel bit-identical. Results are unchanged (no fast-math).
MATHFLAGS := -fno-math-errno -fno-trapping-math -ffp-contract=off
# NLopt (design optimization, csrc/opt/bb_opt.c) is found with pkg-config.
NLOPT_CFLAGS := $(shell pkg-config --cflags nlopt 2>/dev/null)
NLOPT_LIBS := $(shell pkg-config --libs nlopt 2>/dev/null || echo -lnlopt)
# POSIX threads, for the batch runner only (csrc/sim/bb_sim_batch.c; -DBB_NO_THREADS: none).
THREADFLAGS ?= -pthread
# Position-independent code for the shared library, but calls within the library bound to
# its own functions (-fno-semantic-interposition: GCC may then inline them as without -fPIC;
# 1.6 % fewer instructions per hop, the same results).
PICFLAGS := -fPIC -fno-semantic-interposition
BB_CFLAGS := -std=c99 $(WARN) -Werror $(PICFLAGS) -Iinclude -Icsrc -Ithird_party $(NLOPT_CFLAGS) $(MATHFLAGS) $(THREADFLAGS) $(CFLAGS)
LDLIBS := $(NLOPT_LIBS) -lm $(THREADFLAGS)

# The C layers are folders: core (kernel) <- sim (simulator) <- opt (optimizers), and model
# (the model file, on sim); pyext and tools use them all. Header dependencies come from the
# compiler (-MMD), so any edit rebuilds.
LAYERS := core sim opt model
LIB_SRC := $(sort $(foreach d,$(LAYERS),$(wildcard csrc/$(d)/*.c)))
LIB_HDR := $(wildcard include/biobiped/*.h) $(foreach d,$(LAYERS),$(wildcard csrc/$(d)/*.h))
# Vendored third-party code (third_party/README.md): compiled with its own flags, not held to
# our warnings (its symbols hidden in the shared library); setup.py does the same.
CJSON_SRC := third_party/cjson/cJSON.c
CJSON_FLAGS := -std=c99 -Wall -Wextra -fvisibility=hidden
LIB_OBJ := $(patsubst csrc/%.c,$(BUILD)/obj/%.o,$(LIB_SRC)) $(BUILD)/obj/cjson.o
DEPFLAGS = -MMD -MP -MF $@.d
# C programs (csrc/tools/NAME.c -> build/NAME), linking only libbiobiped.
PROG_SRC := $(sort $(wildcard csrc/tools/*.c))
PROG_BIN := $(patsubst csrc/tools/%.c,$(BUILD)/%,$(PROG_SRC))
# Tests mirror the layers: tests/c/LAYER/test_NAME.c -> build/tests/LAYER/test_NAME.
TEST_SRC := $(sort $(foreach d,$(LAYERS),$(wildcard tests/c/$(d)/test_*.c)))
TEST_BIN := $(patsubst tests/c/%.c,$(BUILD)/tests/%,$(TEST_SRC))
ASAN_BIN := $(patsubst tests/c/%.c,$(BUILD)/asan/%,$(TEST_SRC))
TEST_CFLAGS := -Wno-missing-prototypes -Itests/c
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer

.PHONY: all lib programs test test-c test-asan test-valgrind test-python python demo install examples \
        bench bench-curves bench-hop bench-batch clean

all: lib programs

lib: $(BUILD)/libbiobiped.a $(BUILD)/libbiobiped.so

programs: $(PROG_BIN)

$(BUILD)/%: csrc/tools/%.c $(BUILD)/libbiobiped.a
	$(CC) $(BB_CFLAGS) $(DEPFLAGS) $< -o $@ $(BUILD)/libbiobiped.a $(LDLIBS)

$(BUILD)/obj/%.o: csrc/%.c
	@mkdir -p $(dir $@)
	$(CC) $(BB_CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/obj/cjson.o: $(CJSON_SRC)
	@mkdir -p $(dir $@)
	$(CC) $(CJSON_FLAGS) $(PICFLAGS) $(CFLAGS) $(DEPFLAGS) -c $< -o $@

$(BUILD)/libbiobiped.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/libbiobiped.so: $(LIB_OBJ)
	$(CC) -shared -Wl,-soname,libbiobiped.so.0 -o $@ $^ $(LDLIBS)

# C unit tests link the static library; the sanitizer build compiles everything afresh.
$(BUILD)/tests/%: tests/c/%.c $(BUILD)/libbiobiped.a
	@mkdir -p $(dir $@)
	$(CC) $(BB_CFLAGS) $(TEST_CFLAGS) $(DEPFLAGS) $< -o $@ $(BUILD)/libbiobiped.a $(LDLIBS)

$(BUILD)/asan/cjson.o: $(CJSON_SRC)
	@mkdir -p $(dir $@)
	$(CC) $(CJSON_FLAGS) -g -O1 $(SAN) -c $< -o $@

$(BUILD)/asan/%: tests/c/%.c $(LIB_SRC) $(BUILD)/asan/cjson.o
	@mkdir -p $(dir $@)
	$(CC) $(BB_CFLAGS) $(TEST_CFLAGS) -O1 $(SAN) $(DEPFLAGS) $< $(LIB_SRC) $(BUILD)/asan/cjson.o -o $@ $(LDLIBS)

# The batch runner's test once more with the library built without threads (BB_NO_THREADS).
NOTHREADS_BIN := $(BUILD)/nothreads/sim/test_sim_batch
$(NOTHREADS_BIN): tests/c/sim/test_sim_batch.c $(LIB_SRC) $(BUILD)/obj/cjson.o
	@mkdir -p $(dir $@)
	$(CC) $(BB_CFLAGS) $(TEST_CFLAGS) -O1 -DBB_NO_THREADS $(DEPFLAGS) $< $(LIB_SRC) $(BUILD)/obj/cjson.o -o $@ $(LDLIBS)

# Every C test binary has a time bound, so that a bug fails fast instead of slowing the suite
# down (natively each takes at most 4 s; under ASan about 5x that, under valgrind 50x the
# short runs): `timeout` ends a binary that runs over and the loop fails.
TEST_TIMEOUT ?= 60
ASAN_TIMEOUT ?= 300
VALGRIND_TIMEOUT ?= 600
TIMEOUT = timeout -k 5

test-c: $(TEST_BIN) $(NOTHREADS_BIN)
	@for t in $(TEST_BIN) $(NOTHREADS_BIN); do echo "== $$t"; \
	  $(TIMEOUT) $(TEST_TIMEOUT) $$t || { echo "$$t FAILED (exit $$?; 124: over $(TEST_TIMEOUT) s)"; exit 1; }; done

test-asan: $(ASAN_BIN)
	@for t in $(ASAN_BIN); do echo "== $$t (ASan+UBSan)"; \
	  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  $(TIMEOUT) $(ASAN_TIMEOUT) $$t || { echo "$$t FAILED (exit $$?; 124: over $(ASAN_TIMEOUT) s)"; exit 1; }; done

test-valgrind: $(TEST_BIN)
	@for t in $(TEST_BIN); do echo "== $$t (valgrind)"; \
	  BB_TEST_SHORT=1 $(TIMEOUT) $(VALGRIND_TIMEOUT) valgrind -q --error-exitcode=3 --leak-check=full --errors-for-leak-kinds=all $$t > /dev/null || \
	    { echo "$$t FAILED (exit $$?; 124: over $(VALGRIND_TIMEOUT) s)"; exit 1; }; \
	  echo "valgrind: no errors, no leaks"; done

$(VENV)/.installed: requirements-dev.txt
	python3 -m venv $(VENV)
	$(VENV)/bin/python -m pip install -q --disable-pip-version-check -r requirements-dev.txt
	@touch $@

# The extension compiles the library sources itself; rebuilt when any of them changes.
PYEXT_SRC := setup.py pyproject.toml $(LIB_SRC) $(LIB_HDR) $(CJSON_SRC) $(wildcard csrc/pyext/*.[ch])
$(BUILD)/.pyext: $(PYDEPS) $(PYEXT_SRC)
	$(PY) -m pip install --no-build-isolation --no-deps -q -e .
	@mkdir -p $(BUILD) && touch $@

python: $(BUILD)/.pyext

test-python: python
	$(PY) -m pytest -q tests/python

test: test-c test-asan test-valgrind test-python

demo: python
	$(PY) -m biobiped demo --out $(BUILD)/demo

install: lib programs
	install -d $(DESTDIR)$(PREFIX)/include/biobiped $(DESTDIR)$(PREFIX)/lib/pkgconfig \
	  $(DESTDIR)$(PREFIX)/bin
	$(if $(PROG_BIN),install -m 755 $(PROG_BIN) $(DESTDIR)$(PREFIX)/bin/)
	install -m 644 include/biobiped/*.h $(DESTDIR)$(PREFIX)/include/biobiped/
	install -m 644 $(BUILD)/libbiobiped.a $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(BUILD)/libbiobiped.so $(DESTDIR)$(PREFIX)/lib/libbiobiped.so.0
	ln -sf libbiobiped.so.0 $(DESTDIR)$(PREFIX)/lib/libbiobiped.so
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|0.1.0|g' biobiped.pc.in \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/biobiped.pc

# The examples build the way a user's program would: against an installed copy, via pkg-config.
STAGE := $(abspath $(BUILD)/stage)
examples: lib
	$(MAKE) --no-print-directory install PREFIX=$(STAGE) > /dev/null
	@mkdir -p $(BUILD)/examples
	for f in examples/*.c; do \
	  $(CC) -std=c99 -Wall -Wextra -O2 $$f -o $(BUILD)/examples/$$(basename $$f .c) \
	    $$(PKG_CONFIG_PATH=$(STAGE)/lib/pkgconfig pkg-config --cflags --libs biobiped) \
	    -Wl,-rpath,$(STAGE)/lib || exit 1; \
	done

bench: bench-curves bench-hop

bench-curves: python
	$(PY) benchmarks/bench_curves.py

bench-hop: python
	$(PY) benchmarks/bench_hop.py

# Batches: serial vs C threads vs a Dask LocalCluster (docs/batch.md; needs dask[distributed]).
bench-batch: python
	$(PY) benchmarks/bench_batch.py

# ---- Fuzzing (issue 10; fuzzing/README.md) --------------------------------------------------
#   make fuzz                   the libFuzzer harnesses fuzzing/fuzz_NAME.c -> build/fuzz/fuzz_NAME,
#                               clang with ASan + UBSan (the library compiled afresh with them)
#   make fuzz-run SECONDS=60    each harness in turn for SECONDS, seeded from fuzzing/corpus/NAME
#                               (new inputs go to build/fuzz/corpus/NAME); a crash, a sanitizer
#                               report or an input that runs over FUZZ_TIMEOUT seconds fails
#   make fuzz-replay            the seed corpus through the harnesses built with $(CC) and no
#                               libFuzzer (fuzzing/replay.c), for machines without clang
#   make fuzz-seeds             rewrite the seed corpus fuzzing/corpus/NAME/seed-* (fuzzing/seeds.c)
FUZZ_CC ?= clang
FUZZ_NAMES := structures leg sim fit step model
FUZZ_BIN := $(patsubst %,$(BUILD)/fuzz/fuzz_%,$(FUZZ_NAMES))
FUZZ_OBJ := $(patsubst csrc/%.c,$(BUILD)/fuzz/obj/%.o,$(LIB_SRC)) $(BUILD)/fuzz/obj/cjson.o
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_DEFS ?=
FUZZ_CFLAGS := -std=c99 $(WARN) -Werror -Iinclude -Icsrc -Ithird_party -Ifuzzing $(NLOPT_CFLAGS) $(MATHFLAGS) \
               -g -O1 $(FUZZ_DEFS)
SECONDS ?= 60
FUZZ_TIMEOUT ?= 10
FUZZ_OPTS ?=

.PHONY: fuzz fuzz-run fuzz-replay fuzz-seeds
# The instrumented objects are kept (not removed as intermediates), so a harness rebuilds alone.
.SECONDARY: $(FUZZ_OBJ)

fuzz: $(FUZZ_BIN)

$(BUILD)/fuzz/obj/%.o: csrc/%.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_SAN) -fsanitize=fuzzer-no-link $(DEPFLAGS) -c $< -o $@

$(BUILD)/fuzz/obj/cjson.o: $(CJSON_SRC)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CJSON_FLAGS) -g -O1 $(FUZZ_SAN) -fsanitize=fuzzer-no-link -c $< -o $@

$(BUILD)/fuzz/fuzz_%: fuzzing/fuzz_%.c $(FUZZ_OBJ)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_SAN) -fsanitize=fuzzer $(DEPFLAGS) $< $(FUZZ_OBJ) -o $@ \
	  $(LDLIBS)

# One harness at a time (the machine is shared); the summary lines of each log are printed.
fuzz-run: fuzz
	@mkdir -p $(BUILD)/fuzz/artifacts
	@for n in $(FUZZ_NAMES); do \
	  mkdir -p $(BUILD)/fuzz/corpus/$$n; \
	  echo "== fuzz_$$n for $(SECONDS) s (log: $(BUILD)/fuzz/$$n.log)"; \
	  if ! $(BUILD)/fuzz/fuzz_$$n -max_total_time=$(SECONDS) -timeout=$(FUZZ_TIMEOUT) \
	      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=$(BUILD)/fuzz/artifacts/$$n- \
	      $(FUZZ_OPTS) $(BUILD)/fuzz/corpus/$$n fuzzing/corpus/$$n > $(BUILD)/fuzz/$$n.log 2>&1; \
	  then tail -60 $(BUILD)/fuzz/$$n.log; echo "fuzz_$$n FAILED (input in $(BUILD)/fuzz/artifacts/)"; \
	    exit 1; fi; \
	  grep -E "^stat::number_of_executed_units|^stat::new_units_added|INFO: seed corpus|Done " \
	    $(BUILD)/fuzz/$$n.log; \
	done; \
	echo "fuzz: $(words $(FUZZ_NAMES)) passed, 0 failed"

$(BUILD)/fuzz/replay_%: fuzzing/fuzz_%.c fuzzing/replay.c $(LIB_SRC) $(BUILD)/asan/cjson.o
	@mkdir -p $(dir $@)
	$(CC) $(BB_CFLAGS) -Ifuzzing -O1 $(SAN) $(DEPFLAGS) $< fuzzing/replay.c $(LIB_SRC) $(BUILD)/asan/cjson.o -o $@ \
	  $(LDLIBS)

fuzz-seeds: $(BUILD)/libbiobiped.a
	@mkdir -p $(BUILD)/fuzz $(foreach n,$(FUZZ_NAMES),fuzzing/corpus/$(n))
	$(CC) $(BB_CFLAGS) fuzzing/seeds.c -o $(BUILD)/fuzz/seeds $(BUILD)/libbiobiped.a $(LDLIBS)
	$(BUILD)/fuzz/seeds fuzzing/corpus

fuzz-replay: $(patsubst %,$(BUILD)/fuzz/replay_%,$(FUZZ_NAMES))
	@for n in $(FUZZ_NAMES); do echo "== replay_$$n"; \
	  timeout 600 $(BUILD)/fuzz/replay_$$n fuzzing/corpus/$$n || exit 1; done

# Header dependencies written by -MMD (absent on a clean tree).
-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

clean:
	rm -rf $(BUILD) python/biobiped/*.so *.egg-info python/*.egg-info
