build-clang/tests/sim/test_sim: tests/c/sim/test_sim.c \
  csrc/sim/bb_sim_internal.h include/biobiped/biobiped.h \
  include/biobiped/result.h include/biobiped/tendon.h \
  include/biobiped/leg.h include/biobiped/preset.h \
  include/biobiped/grad.h include/biobiped/sim.h include/biobiped/opt.h \
  include/biobiped/fit.h include/biobiped/hop.h tests/c/bb_test.h

csrc/sim/bb_sim_internal.h:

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

tests/c/bb_test.h:
