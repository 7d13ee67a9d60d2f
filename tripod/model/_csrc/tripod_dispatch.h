/* The AVX2+FMA copy of the generated functions: whether this compiler builds it and what it
 * exports. One definition for tripod_gen_avx2.c (which builds it) and plant.c (which dispatches
 * to it), so that the two always agree.
 *
 * TRIPOD_HAVE_AVX2: GCC 11 or later (its target pragma and __builtin_cpu_supports) on x86-64,
 * not clang, icc or MSVC; elsewhere only the generic build exists. */
#ifndef TRIPOD_DISPATCH_H
#define TRIPOD_DISPATCH_H

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__INTEL_COMPILER) && __GNUC__ >= 11 && !defined(_WIN32)
#define TRIPOD_HAVE_AVX2 1
int tripod_avx2_plant_accel(const double** arg, double** res, long long* iw, double* w, int mem);
int tripod_avx2_residual(const double** arg, double** res, long long* iw, double* w, int mem);
int tripod_avx2_reduced_id(const double** arg, double** res, long long* iw, double* w, int mem);
int tripod_avx2_compensating(const double** arg, double** res, long long* iw, double* w,
                             int mem);
#endif

#endif
