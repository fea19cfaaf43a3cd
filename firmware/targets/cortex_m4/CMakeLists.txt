# Shared Cortex-M4F runtime: reset (FPU first), .data/.bss, constructors, C++ ABI stubs.
add_library(fuelpump_cortex_m4 OBJECT cortex_m4_startup.c cortex_m4_no_heap.cpp)
target_include_directories(fuelpump_cortex_m4 PUBLIC include)
target_link_libraries(fuelpump_cortex_m4 PRIVATE fuelpump_warnings)

# No heap, no exceptions, enforced at link time: every allocation entry point and the
# exception machinery is renamed to an undefined __wrap_<name>, so the link fails with
#   undefined reference to `__wrap_malloc'
# (the linker names the function that called it). Nothing is wrapped unless used.
set(FUELPUMP_FORBIDDEN_ON_TARGET
  malloc free calloc realloc memalign aligned_alloc posix_memalign valloc pvalloc
  _malloc_r _free_r _calloc_r _realloc_r _memalign_r _sbrk _sbrk_r
  __cxa_allocate_exception __cxa_throw __cxa_begin_catch __cxa_rethrow)
list(TRANSFORM FUELPUMP_FORBIDDEN_ON_TARGET PREPEND "-Wl,--wrap=" OUTPUT_VARIABLE _wraps)
# -nostartfiles: our Reset_Handler replaces crt0 and crti/crtbegin.
target_link_options(fuelpump_cortex_m4 INTERFACE -nostartfiles ${_wraps})
