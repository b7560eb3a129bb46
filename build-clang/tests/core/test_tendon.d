build-clang/tests/core/test_tendon: tests/c/core/test_tendon.c \
  tests/c/bb_test.h include/biobiped/biobiped.h \
  include/biobiped/result.h include/biobiped/tendon.h \
  include/biobiped/leg.h include/biobiped/preset.h \
  include/biobiped/grad.h include/biobiped/sim.h include/biobiped/opt.h \
  include/biobiped/fit.h include/biobiped/hop.h tests/c/bb_random.h

tests/c/bb_test.h:

include/biobiped/biobiped.h:

include/biobiped/result.h:

include/biobiped/tendon.h:

include/biobiped/leg.h:

include/biobiped/preset.h:

include/biobiped/grad.h:

include/biobiped/sim.h:

include/biobiped/opt.h:

include/biobiped/fit.h:

include/biobiped/hop.h:

tests/c/bb_random.h:
