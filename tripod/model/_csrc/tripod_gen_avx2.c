/* The generated functions of tripod_gen.c compiled a second time with AVX2 and fused
 * multiply-adds (the target pragma below names exactly the two features plant.c checks with
 * __builtin_cpu_supports), chosen at run time by plant.c when the processor has both.
 *
 * Only where tripod_dispatch.h defines TRIPOD_HAVE_AVX2 (GCC 11 or later on x86-64);
 * elsewhere this file defines nothing and plant.c runs the generic build alone. The generated
 * functions are included with static linkage and internal names prefixed tripod_avx2_, so that
 * they do not clash with the generic ones; its external symbols are the four entry points
 * below (declared in tripod_dispatch.h) and the generated scalar helpers (casadi_sq,
 * casadi_fmin, casadi_fmax, casadi_fabs, here tripod_avx2_sq and so on).
 *
 * The results differ from the generic build's by rounding only (a fused multiply-add rounds
 * once where a multiply and an add round twice); tests/model/test_compiled.py compares the two.
 */
#include "tripod_dispatch.h"

#ifdef TRIPOD_HAVE_AVX2
#pragma GCC target("avx2,fma")
#define CASADI_CODEGEN_PREFIX
#define CODEGEN_PREFIX tripod_avx2_
#define CASADI_SYMBOL_EXPORT static __attribute__((unused))
#include "tripod_gen.c"

int tripod_avx2_plant_accel(const double** arg, double** res, long long* iw, double* w,
                            int mem) {
    return tripod_plant_accel(arg, res, iw, w, mem);
}
int tripod_avx2_residual(const double** arg, double** res, long long* iw, double* w, int mem) {
    return tripod_residual(arg, res, iw, w, mem);
}
int tripod_avx2_reduced_id(const double** arg, double** res, long long* iw, double* w,
                           int mem) {
    return tripod_reduced_id(arg, res, iw, w, mem);
}
int tripod_avx2_compensating(const double** arg, double** res, long long* iw, double* w,
                             int mem) {
    return tripod_compensating(arg, res, iw, w, mem);
}
#else
/* ISO C wants a translation unit to declare something */
typedef int tripod_avx2_unavailable;
#endif
