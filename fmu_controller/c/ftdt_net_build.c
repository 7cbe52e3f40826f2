/*
 * Compilation unit of the generated network (ftdt_net.c, emx-onnx-cgen) inside the FMU.
 *
 * - Temporaries: the generated code mallocs its large temporaries on every call and frees them
 *   at the end. Here malloc/free are routed to ftdt_scratch_alloc/ftdt_scratch_release
 *   (ftdt_fmi2.c), a per-instance bump arena, so a model step makes no system call and takes no
 *   page fault. Outside an FMU step they fall through to the C library.
 * - Kernels: on x86-64 with GCC, every node function is compiled for the baseline (the binary's
 *   -march, x86-64-v2), for x86-64-v3 (AVX2, FMA) and for x86-64-v4 (AVX-512); the C library's
 *   ifunc resolver picks the clone once, at load time, from the CPU it runs on. Other compilers
 *   and platforms get the baseline version only (or define FTDT_NO_CLONES).
 */

#include <stdlib.h>
#include <string.h>

void *ftdt_scratch_alloc(size_t size);
void ftdt_scratch_release(void *p);

#define malloc(size) ftdt_scratch_alloc(size)
#define free(p) ftdt_scratch_release(p)

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(FTDT_NO_CLONES) && (__GNUC__ >= 12)
#define EMX_NODE_FN static __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif

#include "ftdt_net.c"
