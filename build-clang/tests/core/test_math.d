build-clang/tests/core/test_math: tests/c/core/test_math.c \
  csrc/core/bb_math.h csrc/core/bb_internal.h tests/c/bb_test.h

csrc/core/bb_math.h:

csrc/core/bb_internal.h:

tests/c/bb_test.h:
