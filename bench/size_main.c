/* Smallest program that runs one MPC update of a generated problem: linked with
 * -ffunction-sections -fdata-sections -Wl,--gc-sections, its size minus that of the
 * same file built with -DBASELINE is what an MPC update brings into a firmware image
 * (code, constants and the static workspace).
 * Compile with -DPROBLEM_HEADER='"name.h"' -DPFX(x)=name_##x -DPROBLEM_UPPER=NAME. */
#ifdef BASELINE
#include <stdio.h>

int main(int argc, char **argv)
{
    (void)argv;
    return argc > 99 ? puts("x") : 0;
}
#else
#include PROBLEM_HEADER

#include <stdio.h>

#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
#define UP(x) CAT(PROBLEM_UPPER, x)

static PFX(workspace) ws;

int main(int argc, char **argv)
{
    static double p[UP(_NP)], u[UP(_NU)];
    (void)argv;
    p[0] = (double)argc; /* not a compile-time constant */
    PFX(init)(&ws);
    return argc > 99 ? puts("x") : PFX(solve)(&ws, p, NULL, u, NULL);
}
#endif
