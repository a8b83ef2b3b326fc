/* asan_keep_dso.c - linked into the sanitizer build's tests only (make asan): dlclose leaves
 * every library mapped. Open MPI unloads its plugins in MPI_Finalize, and LeakSanitizer,
 * which reports at exit, could then name neither their frames nor their files, so that
 * tests/lsan.supp could not match the plugins' own allocations. */
#include <dlfcn.h>

int dlclose(void *handle)
{
    (void)handle;
    return 0;
}
