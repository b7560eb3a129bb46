build-clang/obj/core/bb_math.o: csrc/core/bb_math.c csrc/core/bb_math.h \
  csrc/core/bb_internal.h

csrc/core/bb_math.h:

csrc/core/bb_internal.h:
