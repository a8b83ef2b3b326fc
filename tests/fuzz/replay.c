/* Replay inputs through a fuzz harness without libFuzzer's engine (built with gcc and
 * -fsanitize=address,undefined by make test): every file of every folder given, or with
 * no argument of tests/fuzz/corpus/NAME/ where the program is fuzz_NAME. Prints how many
 * inputs it ran; a sanitizer report or a harness's abort ends the program non-zero. */
#include <dirent.h>
#include <sys/stat.h>

#include "fuzz.h"

/* Feed file `path` to the harness; returns 1 if it was a file. */
static int replay_file(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) return 0;
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    uint8_t *buf = malloc((size_t)st.st_size + 1);
    const size_t n = buf ? fread(buf, 1, (size_t)st.st_size, f) : 0;
    fclose(f);
    if (buf) LLVMFuzzerTestOneInput(buf, n);
    free(buf);
    return buf != NULL;
}

/* Every file of folder (or file) `dir`, in name order (the same order on every machine). */
static int replay_dir(const char *dir)
{
    struct dirent **list;
    const int n = scandir(dir, &list, NULL, alphasort);
    if (n < 0) return replay_file(dir);
    int count = 0;
    for (int i = 0; i < n; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, list[i]->d_name);
        if (list[i]->d_name[0] != '.') count += replay_file(path);
        free(list[i]);
    }
    free(list);
    return count;
}

int main(int argc, char **argv)
{
    LLVMFuzzerInitialize(&argc, &argv);
    int count = 0;
    if (argc > 1) {
        for (int i = 1; i < argc; i++) count += replay_dir(argv[i]);
    } else {
        const char *base = strrchr(argv[0], '/');
        base = base ? base + 1 : argv[0];
        char dir[512];
        snprintf(dir, sizeof dir, "tests/fuzz/corpus/%s", strncmp(base, "fuzz_", 5) ? base : base + 5);
        count = replay_dir(dir);
        if (count == 0) {
            fprintf(stderr, "%s: no input in %s (run from the repository root)\n", argv[0], dir);
            return 1;
        }
    }
    printf("%s: %d inputs replayed\n", argv[0], count);
    return 0;
}
