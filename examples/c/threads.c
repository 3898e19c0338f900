/*
 * threads.c: many instances stepped concurrently on several threads must give
 * the same results as the same instances stepped one at a time.
 *
 *   cc -std=c99 -Wall -Wextra -Werror threads.c -o threads -ldl -lpthread
 *   ./threads FMU_DIR [THREADS [INSTANCES_PER_THREAD [STEPS]]]
 *
 * Instance j gets its own λ ramp on biceps_long (depth 2 mm + 1 mm·j) and is
 * stepped STEPS × 1 ms. First every instance runs alone, one after the other
 * (the reference); then THREADS threads each step INSTANCES_PER_THREAD
 * instances interleaved (step all, then the next step), all threads started
 * together at a barrier. The hand trajectories must agree bit for bit.
 */
#include "fmi2_loader.h"

#include <pthread.h>

typedef struct {
    Fmu *fmu;
    fmi2ValueReference vr_lambda, vr_out[2];
    int first, count, steps;
    double *result; /* [instance][step][2] */
    pthread_barrier_t *barrier;
} Job;

static void run_job(Job *job) {
    Fmu *fmu = job->fmu;
    fmi2CallbackFunctions cb = {la_quiet_logger, calloc, free, NULL, NULL};
    fmi2Component c[64];
    double lambda0[64];
    char name[64];
    for (int i = 0; i < job->count; i++) {
        snprintf(name, sizeof name, "arm%d", job->first + i);
        c[i] = fmu_instantiate(fmu, name, &cb, 0);
        CHECK(fmu->SetupExperiment(c[i], fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK(fmu->EnterInitializationMode(c[i]));
        CHECK(fmu->ExitInitializationMode(c[i]));
        CHECK(fmu->GetReal(c[i], &job->vr_lambda, 1, &lambda0[i]));
    }
    if (job->barrier) pthread_barrier_wait(job->barrier);
    for (int k = 0; k < job->steps; k++) {
        double t = k * 0.001;
        for (int i = 0; i < job->count; i++) {
            int j = job->first + i;
            double depth = 0.002 + 0.001 * j;
            double ramp = t < 1.0 ? t : 1.0;
            double lambda = lambda0[i] - depth * ramp;
            CHECK(fmu->SetReal(c[i], &job->vr_lambda, 1, &lambda));
            CHECK(fmu->DoStep(c[i], t, 0.001, fmi2True));
            CHECK(fmu->GetReal(c[i], job->vr_out, 2, &job->result[((size_t)j * job->steps + k) * 2]));
        }
    }
    for (int i = 0; i < job->count; i++) {
        CHECK(fmu->Terminate(c[i]));
        fmu->FreeInstance(c[i]);
    }
}

static void *thread_main(void *arg) {
    run_job((Job *)arg);
    return NULL;
}

int main(int argc, char **argv) {
    if (argc < 2 || argc > 5) {
        fprintf(stderr, "usage: %s FMU_DIR [THREADS [INSTANCES_PER_THREAD [STEPS]]]\n", argv[0]);
        return 2;
    }
    int threads = argc > 2 ? atoi(argv[2]) : 4;
    int per = argc > 3 ? atoi(argv[3]) : 4;
    int steps = argc > 4 ? atoi(argv[4]) : 2000;
    if (threads < 1 || threads > 64 || per < 1 || per > 64 || steps < 1) die("bad arguments");
    int n = threads * per;

    Fmu fmu;
    fmu_load(&fmu, argv[1]);
    fmi2ValueReference vr_lambda = xml_vr(fmu.xml, "biceps_long.lambda");
    fmi2ValueReference vr_x = xml_vr(fmu.xml, "hand.x"), vr_y = xml_vr(fmu.xml, "hand.y");

    size_t len = (size_t)n * steps * 2;
    double *alone = calloc(len, sizeof(double));
    double *together = calloc(len, sizeof(double));
    if (!alone || !together) die("out of memory");

    /* One at a time. */
    for (int j = 0; j < n; j++) {
        Job job = {&fmu, vr_lambda, {vr_x, vr_y}, j, 1, steps, alone, NULL};
        run_job(&job);
    }
    /* Concurrently. */
    pthread_barrier_t barrier;
    if (pthread_barrier_init(&barrier, NULL, (unsigned)threads) != 0) die("barrier");
    pthread_t tid[64];
    Job jobs[64];
    for (int i = 0; i < threads; i++) {
        Job job = {&fmu, vr_lambda, {vr_x, vr_y}, i * per, per, steps, together, &barrier};
        jobs[i] = job;
        if (pthread_create(&tid[i], NULL, thread_main, &jobs[i]) != 0) die("pthread_create");
    }
    for (int i = 0; i < threads; i++) pthread_join(tid[i], NULL);
    pthread_barrier_destroy(&barrier);

    size_t differ = 0;
    double worst = 0.0;
    for (size_t i = 0; i < len; i++) {
        double d = alone[i] > together[i] ? alone[i] - together[i] : together[i] - alone[i];
        if (alone[i] != together[i]) differ++;
        if (d > worst) worst = d;
    }
    /* The instances must also differ from each other (their inputs do). */
    double spread = 0.0;
    for (int j = 1; j < n; j++) {
        size_t a = ((size_t)j * steps + steps - 1) * 2, b = ((size_t)(j - 1) * steps + steps - 1) * 2;
        double d = alone[a] - alone[b];
        spread += d > 0 ? d : -d;
    }
    printf("threads: %d threads x %d instances x %d steps: %zu of %zu values differ "
           "(max |diff| %.3g m); final hand.x spread between instances %.3g m\n",
           threads, per, steps, differ, len, worst, spread);
    free(alone);
    free(together);
    fmu_unload(&fmu);
    return differ == 0 && spread > 0.0 ? 0 : 1;
}
