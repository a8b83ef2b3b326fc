/* Fuzz the scene loader: the input is a scene's text, then optionally a line "%%" and one
 * -P override per line after it (scene_load_string, as ./inletsph SCENE -P ... loads it).
 * Text after a NUL byte is dropped (a string cannot hold one; files with one are refused
 * by scene_load). The name fuzz.ini puts a base or an STL path relative to the working
 * folder. */
#include "fuzz.h"
#include "scene.h"

#define FUZZ_MAX_OVERRIDES 32

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fuzz_mpi_init();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct scene sc;
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    const char *ov[FUZZ_MAX_OVERRIDES];
    int nov = 0;
    char *sep = strstr(text, "\n%%\n");
    if (sep) {
        *sep = '\0';
        for (char *p = sep + 4; *p && nov < FUZZ_MAX_OVERRIDES;) {
            char *nl = strchr(p, '\n');
            if (nl) *nl = '\0';
            ov[nov++] = p;
            if (!nl) break;
            p = nl + 1;
        }
    }
    struct err_msg e = {{0}};
    if (scene_load_string(&sc, "fuzz.ini", text, ov, nov, &e) == ISPH_OK) {
        char path[512];
        const char *t = getenv("TMPDIR");
        snprintf(path, sizeof path, "%s/isph_fuzz_%ld_params.ini", t && *t ? t : "/tmp", (long)getpid());
        /* what loads must write and load back */
        if (scene_write_resolved(&sc, path, &e) == ISPH_OK && scene_load(&sc, path, NULL, 0, &e) != ISPH_OK) {
            fprintf(stderr, "resolved scene does not load back: %s\n", e.text);
            abort();
        }
        remove(path);
    }
    free(text);
    return 0;
}
