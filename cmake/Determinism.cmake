# Bit-identical float results between host and Cortex-M4F:
# - no FMA contraction (GCC contracts by default, even in ISO mode);
# - Eigen's SSE/AVX packet path sums in another order, so it is off on the host;
# - sqrt inlined as the IEEE instruction on both sides (no errno path through libm).
add_compile_options(-ffp-contract=off -fno-math-errno)
add_compile_definitions(EIGEN_DONT_VECTORIZE EIGEN_MPL2_ONLY)
