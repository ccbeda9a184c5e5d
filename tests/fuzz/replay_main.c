/**
 * @file replay_main.c
 * @brief Runs a fuzz target without libFuzzer: each argument is an input file (or a
 *        folder of them) passed once to LLVMFuzzerTestOneInput. For builds with any
 *        compiler and flags (gcc -O2, gcc + ASan/UBSan) of the same target sources:
 *        the regression tests replay the committed corpus and the reproducers with it.
 *        Prints "replayed N inputs" and exits 0 when no invariant aborted.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static unsigned char replay_buf[1 << 20];

static int replay_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        return -1;
    }
    n = fread(replay_buf, 1, sizeof replay_buf, f);
    fclose(f);
    fprintf(stderr, "input %s (%lu bytes)\n", path, (unsigned long)n);
    LLVMFuzzerTestOneInput(replay_buf, n);
    return 1;
}

static int replay_path(const char *path)
{
    DIR *d = opendir(path);
    struct dirent *e;
    int count = 0;
    if (!d) {
        return replay_file(path);
    }
    while ((e = readdir(d)) != NULL) {
        char full[4096];
        int got;
        if (e->d_name[0] == '.') continue;
        snprintf(full, sizeof full, "%s/%s", path, e->d_name);
        got = replay_file(full);
        if (got < 0) {
            closedir(d);
            return -1;
        }
        count += got;
    }
    closedir(d);
    return count;
}

int main(int argc, char **argv)
{
    int i, total = 0;
    for (i = 1; i < argc; ++i) {
        const int got = replay_path(argv[i]);
        if (got < 0) return 2;
        total += got;
    }
    printf("replayed %d inputs\n", total);
    return 0;
}
