/*
 * Internal helpers shared by the library's source files; not installed.
 */
#ifndef BIOBIPED_INTERNAL_H
#define BIOBIPED_INTERNAL_H

#include <math.h>
#include <stddef.h>

#if defined(__GNUC__)
#define BB_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define BB_PRINTF(f, a)
#endif

/* Write a formatted, NUL-terminated message into errbuf (if not NULL) and return code. */
int bbu_error(int code, char *errbuf, size_t errlen, const char *fmt, ...) BB_PRINTF(4, 5);

/* Prepend "prefix" to the message already in errbuf (used to name the enclosing structure). */
void bbu_error_prefix(char *errbuf, size_t errlen, const char *prefix);

/* 1 if x is finite. */
static inline int bbu_finite(double x) { return isfinite(x) != 0; }

/* -1, 0 or +1. */
static inline double bbu_sign(double x) { return (double)((x > 0.0) - (x < 0.0)); }

/* Planar cross product a x b (z component). */
static inline double bbu_cross(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

/* Force inlining of the helpers of vectorised kernels, so that every CPU-specific clone of a
 * kernel (BB_CLONES) inlines them at its own vector width. */
#if defined(__GNUC__)
#define BB_INLINE static inline __attribute__((always_inline))
#else
#define BB_INLINE static inline
#endif

/* Compile a kernel for several instruction sets and pick one at load time (GCC/clang on
 * x86-64 with ifunc support). Only the vector width differs: the build turns FMA
 * contraction off (-ffp-contract=off), so every clone gives the same bits. Define
 * BB_NO_CLONES to build one generic version. */
/* AddressSanitizer, as GCC (__SANITIZE_ADDRESS__) and clang (__has_feature) announce it. */
#if defined(__SANITIZE_ADDRESS__)
#define BB_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BB_ASAN 1
#endif
#endif
/* Clang 14 emits only the ifunc of a target_clones function, not its clones (undefined
 * references at link time), so clang builds one generic version. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(BB_NO_CLONES) && !defined(BB_ASAN)
#define BB_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define BB_CLONES
#endif

/* Sine and cosine of one argument (bb_math.c); arrays: bbu_sincos_n in bb_math.h. */
void bbu_sincos(double x, double *s, double *c);

/* The point evaluations of bb_tendon.c with the joint angles given by their cosine and sine,
 * for callers that have them already (the leg in the simulator): bbu_mono_point and
 * bbu_biart_point, inline, in core/bb_tendon_point.h. */
struct bb_leg;
struct bb_leg_out;
/* bb_leg_eval with cos q and sin q of the three joint angles given. */
void bbu_leg_eval_cs(const struct bb_leg *leg, const double q[3], const double cq[3],
                     const double sq[3], const double theta[3], const double qdot[3],
                     const double thetadot[3], struct bb_leg_out *out);
/* The same without the Jacobians: dtau_joint, dtau_motor and stiffness_sum are left 0, every
 * other output is bit for bit bbu_leg_eval_cs's (the simulator's inner stages). */
void bbu_leg_eval_forces(const struct bb_leg *leg, const double q[3], const double cq[3],
                         const double sq[3], const double theta[3], const double qdot[3],
                         const double thetadot[3], struct bb_leg_out *out);

/* The elastic torque of each motor's own structure on it (tau_motor[j]: bb_leg_out's
 * tau_struct_motor of structure bbu_motor_structure(j), bit for bit; 0 where that structure is
 * disabled), evaluating those structures only (the energy budget's gear terms). */
void bbu_leg_motor_torques(const struct bb_leg *leg, const double q[3], const double cq[3],
                           const double sq[3], const double theta[3], const double qdot[3],
                           const double thetadot[3], double tau_motor[3]);

/* The structure that motor j drives (BB_GLIL, BB_VAS, BB_SOL; the same as the public
 * bb_motor_structure) and the name of joint j ("hip", "knee", "ankle"), for j in 0..2; -1 and
 * NULL otherwise (bb_leg.c). */
int bbu_motor_structure(int j);
const char *bbu_joint_name(int j);

/* Structure s (bbtStructure) of a leg as a monoarticular tendon (VAS, SOL, PL, TA) or a
 * biarticular one (GAS, RF, BF); NULL when s is not one of those (bb_leg.c). The public
 * bb_leg_mono and bb_leg_biart (leg.h) do the same; these add const variants. */
struct bb_mono *bbu_leg_mono(struct bb_leg *leg, int s);
const struct bb_mono *bbu_leg_mono_const(const struct bb_leg *leg, int s);
struct bb_biart *bbu_leg_biart(struct bb_leg *leg, int s);
const struct bb_biart *bbu_leg_biart_const(const struct bb_leg *leg, int s);

#endif /* BIOBIPED_INTERNAL_H */
