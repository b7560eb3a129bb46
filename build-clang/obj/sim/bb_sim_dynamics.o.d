build-clang/obj/sim/bb_sim_dynamics.o: csrc/sim/bb_sim_dynamics.c \
  csrc/core/bb_internal.h csrc/core/bb_math.h csrc/sim/bb_sim_internal.h \
  include/biobiped/biobiped.h include/biobiped/result.h \
  include/biobiped/tendon.h include/biobiped/leg.h \
  include/biobiped/preset.h include/biobiped/grad.h \
  include/biobiped/sim.h include/biobiped/opt.h include/biobiped/fit.h \
  include/biobiped/hop.h

csrc/core/bb_internal.h:

csrc/core/bb_math.h:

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
