/*
 * cycles.c: many instantiate/step/free cycles in one process, watching the
 * resident set size (/proc/self/statm) for leaks.
 *
 *   cc -std=c99 -Wall -Wextra -Werror cycles.c -o cycles -ldl
 *   ./cycles FMU_DIR [CYCLES [STEPS [MAX_GROWTH_KIB]]]
 *
 * Each cycle: fmi2Instantiate, SetupExperiment, Enter/ExitInitializationMode,
 * STEPS steps of 1 ms (with a λ change and a Get/FreeFMUstate), Terminate,
 * FreeInstance. RSS is read after a warm-up of CYCLES/10 cycles and at the
 * end; exit 1 if it grew by more than MAX_GROWTH_KIB (default 1024).
 * -DCYCLES_INJECT_LEAK=N adds a deliberate N-byte leak per cycle (to check the
 * check).
 */
#include "fmi2_loader.h"

#include <unistd.h>

static long rss_kib(void) {
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f) die("cannot read /proc/self/statm");
    long size = 0, resident = 0;
    if (fscanf(f, "%ld %ld", &size, &resident) != 2) die("bad /proc/self/statm");
    fclose(f);
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

static void cycle(Fmu *fmu, const fmi2CallbackFunctions *cb, fmi2ValueReference vr_lambda,
                  fmi2ValueReference vr_x, int steps) {
    fmi2Component c = fmu_instantiate(fmu, "cycle", cb, 0);
    CHECK(fmu->SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(fmu->EnterInitializationMode(c));
    CHECK(fmu->ExitInitializationMode(c));
    fmi2Real lambda;
    CHECK(fmu->GetReal(c, &vr_lambda, 1, &lambda));
    lambda -= 0.005;
    CHECK(fmu->SetReal(c, &vr_lambda, 1, &lambda));
    fmi2FMUstate state = NULL;
    for (int k = 0; k < steps; k++) {
        CHECK(fmu->DoStep(c, k * 0.001, 0.001, fmi2True));
        if (k == steps / 2) CHECK(fmu->GetFMUstate(c, &state));
    }
    fmi2Real x;
    CHECK(fmu->GetReal(c, &vr_x, 1, &x));
    if (state) CHECK(fmu->FreeFMUstate(c, &state));
    CHECK(fmu->Terminate(c));
    fmu->FreeInstance(c);
#ifdef CYCLES_INJECT_LEAK
    /* Test hook: a deliberate leak, to show the RSS check notices one. */
    {
        static char *volatile leaked;
        char *p = (char *)malloc(CYCLES_INJECT_LEAK);
        if (p) memset(p, 1, CYCLES_INJECT_LEAK);
        if (leaked) p[0] = leaked[0];
        leaked = p;
    }
#endif
}

int main(int argc, char **argv) {
    if (argc < 2 || argc > 5) {
        fprintf(stderr, "usage: %s FMU_DIR [CYCLES [STEPS [MAX_GROWTH_KIB]]]\n", argv[0]);
        return 2;
    }
    long cycles = argc > 2 ? atol(argv[2]) : 10000;
    int steps = argc > 3 ? atoi(argv[3]) : 10;
    long max_growth = argc > 4 ? atol(argv[4]) : 1024;
    if (cycles < 10 || steps < 1) die("CYCLES >= 10 and STEPS >= 1");

    Fmu fmu;
    fmu_load(&fmu, argv[1]);
    fmi2ValueReference vr_lambda = xml_vr(fmu.xml, "biceps_long.lambda");
    fmi2ValueReference vr_x = xml_vr(fmu.xml, "hand.x");
    fmi2CallbackFunctions cb = {la_quiet_logger, calloc, free, NULL, NULL};

    long rss0 = rss_kib();
    long warmup = cycles / 10;
    for (long i = 0; i < warmup; i++) cycle(&fmu, &cb, vr_lambda, vr_x, steps);
    long rss1 = rss_kib();
    for (long i = warmup; i < cycles; i++) cycle(&fmu, &cb, vr_lambda, vr_x, steps);
    long rss2 = rss_kib();
    fmu_unload(&fmu);
    long growth = rss2 - rss1;
    printf("RSS: start %ld KiB, after %ld warm-up cycles %ld KiB, after %ld cycles %ld KiB: "
           "growth %ld KiB (limit %ld KiB)\n",
           rss0, warmup, rss1, cycles, rss2, growth, max_growth);
    return growth <= max_growth ? 0 : 1;
}
