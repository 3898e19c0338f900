/* LambdaArm.h on its own: its type section must define everything its
 * prototypes use, and the constants must have the standard's values. */
#include "LambdaArm.h"

static void log_nothing(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)status; (void)category; (void)message;
}

typedef char assert_true_is_1[fmi2True == 1 ? 1 : -1];
typedef char assert_cs_is_1[fmi2CoSimulation == 1 ? 1 : -1];
typedef char assert_terminated_is_3[fmi2Terminated == 3 ? 1 : -1];
typedef char assert_error_is_3[fmi2Error == 3 ? 1 : -1];

int main(void) {
    fmi2CallbackFunctions cb = {log_nothing, 0, 0, 0, 0};
    fmi2Status (*step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) = fmi2DoStep;
    return (cb.logger == 0) + (step == 0);
}
