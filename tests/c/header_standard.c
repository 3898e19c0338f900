/* The standard fmi2Functions.h first, then ours, in one translation unit:
 * compiles only if LambdaArm.h's guarded type section gives way to the
 * standard's types and every prototype agrees with the standard's. Each
 * function is also assigned to the standard's function-pointer type, so a
 * mismatch is a hard error (-Werror) even where C would only warn. */
#include "fmi2Functions.h"
#include "LambdaArm.h"

#define CHECK(name) name##TYPE *const check_##name = name;

CHECK(fmi2GetTypesPlatform)
CHECK(fmi2GetVersion)
CHECK(fmi2SetDebugLogging)
CHECK(fmi2Instantiate)
CHECK(fmi2FreeInstance)
CHECK(fmi2SetupExperiment)
CHECK(fmi2EnterInitializationMode)
CHECK(fmi2ExitInitializationMode)
CHECK(fmi2Terminate)
CHECK(fmi2Reset)
CHECK(fmi2GetReal)
CHECK(fmi2GetInteger)
CHECK(fmi2GetBoolean)
CHECK(fmi2GetString)
CHECK(fmi2SetReal)
CHECK(fmi2SetInteger)
CHECK(fmi2SetBoolean)
CHECK(fmi2SetString)
CHECK(fmi2GetFMUstate)
CHECK(fmi2SetFMUstate)
CHECK(fmi2FreeFMUstate)
CHECK(fmi2SerializedFMUstateSize)
CHECK(fmi2SerializeFMUstate)
CHECK(fmi2DeSerializeFMUstate)
CHECK(fmi2GetDirectionalDerivative)
CHECK(fmi2SetRealInputDerivatives)
CHECK(fmi2GetRealOutputDerivatives)
CHECK(fmi2DoStep)
CHECK(fmi2CancelStep)
CHECK(fmi2GetStatus)
CHECK(fmi2GetRealStatus)
CHECK(fmi2GetIntegerStatus)
CHECK(fmi2GetBooleanStatus)
CHECK(fmi2GetStringStatus)

int main(void) {
    fmi2DoStepTYPE *volatile p = check_fmi2DoStep;
    return p == 0;
}
