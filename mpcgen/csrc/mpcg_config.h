/**
 * @file mpcg_config.h
 * @brief Scalar type and size limits shared by the mpcgen solver sources.
 *
 * In the source tree this header carries defaults (overridable with -D) so the
 * solver sources can be compiled and unit tested on their own. Each generated
 * problem folder gets its own copy with the problem's prefix and sizes.
 */
#ifndef MPCG_CONFIG_H
#define MPCG_CONFIG_H

#ifdef MPCG_USE_FLOAT
typedef float mpcg_real;          /**< Scalar type of every array (float build). */
#define MPCG_EPS 1.1920929e-07f   /**< Machine epsilon of mpcg_real. */
#else
typedef double mpcg_real;         /**< Scalar type of every array (double build). */
#define MPCG_EPS 2.220446049250313e-16 /**< Machine epsilon of mpcg_real. */
#endif

#ifndef MPCG_NV_MAX
#define MPCG_NV_MAX 120           /**< Most QP variables a workspace holds (12 N). */
#endif

/** Placed before a loop whose trip count is a compile-time size of the model (12 states, the
 *  6 x 6 blocks of F, the structure tables): asks GCC and Clang to unroll it completely, so
 *  its index loads fold to constants. The order of every sum stays the loop's order, so the
 *  results are the same bits. Empty under -Os (__OPTIMIZE_SIZE__: code size first) and for
 *  other compilers. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define MPCG_UNROLL _Pragma("GCC unroll 32")
#else
#define MPCG_UNROLL
#endif

/** Keeps a static function out of line (GCC, Clang): for a body with two callers, so that
 *  its own helpers keep a single call site each and stay inlined into it. */
#if defined(__GNUC__)
#define MPCG_NOINLINE __attribute__((noinline))
#else
#define MPCG_NOINLINE
#endif

#endif /* MPCG_CONFIG_H */
