/* FMI 3.0 API (Co-Simulation; ME/SE entry points exist but return fmi3Error) on top of model.h */
#include "fmi3Functions.h"

#define API_CALLBACK_FIELDS fmi3LogMessageCallback logMessage; fmi3InstanceEnvironment env;
#include "common.c"

static void api_log(Instance *c, Status status, const char *category, const char *msg) {
    (void)c->instanceName;
    if (c->logMessage) c->logMessage(c->env, (fmi3Status)status, category, msg);
}

#define INST(inst) Instance *c = (Instance *)(inst); if (!c) return fmi3Error; if (c->mode == M_ERROR) return fmi3Error
#define UNSUPPORTED(name) do { LOG_ERR(c, name "() is not supported by this FMU."); return fmi3Error; } while (0)

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance inst, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    INST(inst);
    c->loggingOn = loggingOn;
    if (nCategories == 0) {
        c->logEvents = true;
    } else {
        c->logEvents = false;
        for (size_t i = 0; i < nCategories; i++) {
            if (!strcmp(categories[i], "logEvents")) c->logEvents = true;
            else if (strcmp(categories[i], "logStatusError") && strcmp(categories[i], "logStatusWarning") &&
                     strcmp(categories[i], "logStatusDiscard")) {
                LOG_ERR(c, "fmi3SetDebugLogging(): unknown category '%s'.", categories[i]);
                return fmi3Error;
            }
        }
    }
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath; (void)visible;
#ifndef MODEL_EXCHANGE
    (void)instanceName; (void)instantiationToken; (void)loggingOn;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "Model Exchange is not supported by this FMU.");
    return NULL;
#else
    Instance *c = instance_new(instanceName, instantiationToken, IF_ME, loggingOn);
    if (!c) return NULL;
    c->logMessage = logMessage;
    c->env = instanceEnvironment;
    if (!instance_check(c, instantiationToken)) { instance_free(c); return NULL; }
    LOG_CALL(c, "fmi3InstantiateModelExchange(%s)", c->instanceName);
    return c;
#endif
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath; (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    Instance *c = instance_new(instanceName, instantiationToken, IF_CS, loggingOn);
    if (!c) return NULL;
    c->logMessage = logMessage;
    c->env = instanceEnvironment;
    if (!instance_check(c, instantiationToken)) { instance_free(c); return NULL; }
    if (eventModeUsed) {
        LOG_ERR(c, "eventModeUsed=true is not supported (hasEventMode=false).");
        instance_free(c);
        return NULL;
    }
    LOG_CALL(c, "fmi3InstantiateCoSimulation(%s)", c->instanceName);
    return c;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "Scheduled Execution is not supported by this FMU.");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance inst) {
    Instance *c = inst;
    if (!c) return;
    LOG_CALL(c, "fmi3FreeInstance()");
    instance_free(c);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance inst, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    INST(inst);
    (void)toleranceDefined; (void)tolerance;
    if (!mode_in(c, "fmi3EnterInitializationMode", B(M_INSTANTIATED))) return fmi3Error;
    c->startTime = startTime;
    c->stopTimeDefined = stopTimeDefined;
    c->stopTime = stopTime;
    BASE(c->m)->time = startTime;
    c->mode = M_INITIALIZATION;
    LOG_CALL(c, "fmi3EnterInitializationMode(startTime=%g)", startTime);
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance inst) {
    INST(inst);
    if (!mode_in(c, "fmi3ExitInitializationMode", B(M_INITIALIZATION))) return fmi3Error;
    if (md_check_parameters(c, c->m) > ST_WARNING) return fmi3Error;
    update(c);
    c->mode = c->type == IF_ME ? M_EVENT : M_STEP;
    update(c);
    LOG_CALL(c, "fmi3ExitInitializationMode()");
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance inst) {
    INST(inst);
    if (c->type != IF_ME) UNSUPPORTED("fmi3EnterEventMode");
    if (!mode_in(c, "fmi3EnterEventMode", B(M_EVENT) | B(M_CONTINUOUS_TIME))) return fmi3Error;
    c->mode = M_EVENT;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance inst) {
    INST(inst);
    if (!mode_in(c, "fmi3Terminate", B(M_STEP) | B(M_EVENT) | B(M_CONTINUOUS_TIME))) return fmi3Error;
    c->mode = M_TERMINATED;
    LOG_CALL(c, "fmi3Terminate()");
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance inst) {
    Instance *c = inst;
    if (!c) return fmi3Error;
#ifdef FAIL_RESET
    LOG_ERR(c, "fmi3Reset() is not supported by this build (variant no_reset).");
    return fmi3Error;
#endif
    instance_reset(c);
    LOG_CALL(c, "fmi3Reset()");
    return fmi3OK;
}

/* ---- getters / setters ---- */
#define GETSET(Name, TT, CT)                                                                                 \
    fmi3Status fmi3Get##Name(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, CT values[],     \
                             size_t nValues) {                                                               \
        return (fmi3Status)get_values(inst, "fmi3Get" #Name, vr, nvr, TT, (void *)values, nValues,          \
                                      sizeof(fmi3Boolean));                                                  \
    }                                                                                                        \
    fmi3Status fmi3Set##Name(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const CT values[],\
                             size_t nValues) {                                                               \
        return (fmi3Status)set_values(inst, "fmi3Set" #Name, vr, nvr, TT, values, nValues,                  \
                                      sizeof(fmi3Boolean));                                                  \
    }

GETSET(Float64, T_F64, fmi3Float64)
GETSET(Float32, T_F32, fmi3Float32)
GETSET(Int32, T_I32, fmi3Int32)
GETSET(Int64, T_I64, fmi3Int64)
GETSET(UInt8, T_U8, fmi3UInt8)
GETSET(UInt64, T_U64, fmi3UInt64)
GETSET(Boolean, T_BOOL, fmi3Boolean)
GETSET(String, T_STR, fmi3String)

/* types without variables in these models: any value reference is unknown */
#define NOVARS(Name, CT)                                                                                     \
    fmi3Status fmi3Get##Name(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, CT values[],     \
                             size_t nValues) {                                                               \
        INST(inst); (void)values;                                                                            \
        if (nvr == 0 && nValues == 0) return fmi3OK;                                                         \
        LOG_ERR(c, "fmi3Get" #Name "(): no variable of this type (value reference %u).", vr ? vr[0] : 0u);  \
        return fmi3Error;                                                                                    \
    }                                                                                                        \
    fmi3Status fmi3Set##Name(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const CT values[],\
                             size_t nValues) {                                                               \
        INST(inst); (void)values;                                                                            \
        if (nvr == 0 && nValues == 0) return fmi3OK;                                                         \
        LOG_ERR(c, "fmi3Set" #Name "(): no variable of this type (value reference %u).", vr ? vr[0] : 0u);  \
        return fmi3Error;                                                                                    \
    }

NOVARS(Int8, fmi3Int8)
NOVARS(Int16, fmi3Int16)
NOVARS(UInt16, fmi3UInt16)
NOVARS(UInt32, fmi3UInt32)

fmi3Status fmi3GetBinary(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    INST(inst); (void)vr; (void)nvr; (void)valueSizes; (void)values; (void)nValues;
    UNSUPPORTED("fmi3GetBinary");
}
fmi3Status fmi3SetBinary(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    INST(inst); (void)vr; (void)nvr; (void)valueSizes; (void)values; (void)nValues;
    UNSUPPORTED("fmi3SetBinary");
}
fmi3Status fmi3GetClock(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    INST(inst); (void)vr; (void)nvr; (void)values; UNSUPPORTED("fmi3GetClock");
}
fmi3Status fmi3SetClock(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    INST(inst); (void)vr; (void)nvr; (void)values; UNSUPPORTED("fmi3SetClock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance inst, fmi3ValueReference vr, size_t *n) {
    INST(inst); (void)vr; (void)n; UNSUPPORTED("fmi3GetNumberOfVariableDependencies");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance inst, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    INST(inst); (void)dependent; (void)elementIndicesOfDependent; (void)independents;
    (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies;
    UNSUPPORTED("fmi3GetVariableDependencies");
}

/* ---- FMU state ---- */
fmi3Status fmi3GetFMUState(fmi3Instance inst, fmi3FMUState *FMUState) {
    INST(inst);
    return (fmi3Status)get_state(c, FMUState);
}
fmi3Status fmi3SetFMUState(fmi3Instance inst, fmi3FMUState FMUState) {
    INST(inst);
    Status s = state_restore(c, FMUState);
    LOG_CALL(c, "fmi3SetFMUState(t=%g)", BASE(c->m)->time);
    return (fmi3Status)s;
}
fmi3Status fmi3FreeFMUState(fmi3Instance inst, fmi3FMUState *FMUState) {
    INST(inst);
    if (FMUState) { free(*FMUState); *FMUState = NULL; }
    return fmi3OK;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance inst, fmi3FMUState FMUState, size_t *size) {
    INST(inst);
    (void)FMUState;
    *size = STATE_SIZE;
    return fmi3OK;
}
fmi3Status fmi3SerializeFMUState(fmi3Instance inst, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size) {
    INST(inst);
    if (!FMUState || size < STATE_SIZE) { LOG_ERR(c, "fmi3SerializeFMUState(): bad arguments."); return fmi3Error; }
    memcpy(serializedState, FMUState, STATE_SIZE);
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance inst, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    INST(inst);
    const StateHeader *h = (const StateHeader *)serializedState;
    if (size != STATE_SIZE || h->magic != STATE_MAGIC) { LOG_ERR(c, "fmi3DeserializeFMUState(): invalid data."); return fmi3Error; }
    if (!*FMUState) *FMUState = malloc(STATE_SIZE);
    memcpy(*FMUState, serializedState, STATE_SIZE);
    return fmi3OK;
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance inst, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    INST(inst); (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    UNSUPPORTED("fmi3GetDirectionalDerivative");
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance inst, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    INST(inst); (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    UNSUPPORTED("fmi3GetAdjointDerivative");
}

/* ---- configuration mode ---- */
fmi3Status fmi3EnterConfigurationMode(fmi3Instance inst) {
    INST(inst);
    if (!mode_in(c, "fmi3EnterConfigurationMode", B(M_INSTANTIATED) | B(M_STEP))) return fmi3Error;
    c->modeBeforeConfig = c->mode;
    c->mode = c->mode == M_INSTANTIATED ? M_CONFIGURATION : M_RECONFIGURATION;
    LOG_CALL(c, "fmi3EnterConfigurationMode() -> %s", MODE_NAMES[c->mode]);
    return fmi3OK;
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance inst) {
    INST(inst);
    if (!mode_in(c, "fmi3ExitConfigurationMode", B(M_CONFIGURATION) | B(M_RECONFIGURATION))) return fmi3Error;
    c->mode = c->modeBeforeConfig;
    if (c->mode == M_STEP) update(c);
    LOG_CALL(c, "fmi3ExitConfigurationMode() -> %s", MODE_NAMES[c->mode]);
    return fmi3OK;
}

/* ---- clocks (none) ---- */
fmi3Status fmi3GetIntervalDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    INST(inst); (void)vr; (void)nvr; (void)intervals; (void)qualifiers; UNSUPPORTED("fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    INST(inst); (void)vr; (void)nvr; (void)counters; (void)resolutions; (void)qualifiers;
    UNSUPPORTED("fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]) {
    INST(inst); (void)vr; (void)nvr; (void)shifts; UNSUPPORTED("fmi3GetShiftDecimal");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
    INST(inst); (void)vr; (void)nvr; (void)counters; (void)resolutions; UNSUPPORTED("fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    INST(inst); (void)vr; (void)nvr; (void)intervals; UNSUPPORTED("fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    INST(inst); (void)vr; (void)nvr; (void)counters; (void)resolutions; UNSUPPORTED("fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[]) {
    INST(inst); (void)vr; (void)nvr; (void)shifts; UNSUPPORTED("fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    INST(inst); (void)vr; (void)nvr; (void)counters; (void)resolutions; UNSUPPORTED("fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance inst) { INST(inst); UNSUPPORTED("fmi3EvaluateDiscreteStates"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance inst, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    INST(inst);
    if (c->type != IF_ME) UNSUPPORTED("fmi3UpdateDiscreteStates");
    if (!mode_in(c, "fmi3UpdateDiscreteStates", B(M_EVENT))) return fmi3Error;
    *discreteStatesNeedUpdate = fmi3False;
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = fmi3False;
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0;
#ifdef TERMINATE_AT_EVENT
    /* variant me_terminate_event: a time event at TERMINATE_AT_EVENT s, where the FMU asks to end */
    if (BASE(c->m)->time >= TERMINATE_AT_EVENT - 1e-9) {
        *terminateSimulation = fmi3True;
        BASE(c->m)->terminated = true;
    } else {
        *nextEventTimeDefined = fmi3True;
        *nextEventTime = TERMINATE_AT_EVENT;
    }
#endif
    return fmi3OK;
}

/* ---- Model Exchange (the model_exchange variants, -DMODEL_EXCHANGE) ---- */
#define ME_ONLY(name) do { if (c->type != IF_ME) UNSUPPORTED(name); } while (0)
#define NX_IS(name, n) do { if ((n) != MODEL_NX) { \
    LOG_ERR(c, name "(): nx=%zu, expected %zu.", (size_t)(n), (size_t)MODEL_NX); return fmi3Error; } } while (0)
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance inst) {
    INST(inst);
    ME_ONLY("fmi3EnterContinuousTimeMode");
    if (!mode_in(c, "fmi3EnterContinuousTimeMode", B(M_EVENT))) return fmi3Error;
    c->mode = M_CONTINUOUS_TIME;
    return fmi3OK;
}
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance inst, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    INST(inst);
    (void)noSetFMUStatePriorToCurrentPoint;
    ME_ONLY("fmi3CompletedIntegratorStep");
    if (!mode_in(c, "fmi3CompletedIntegratorStep", B(M_CONTINUOUS_TIME))) return fmi3Error;
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
#ifdef TERMINATE_AT_STEP
    /* variant me_terminate_step: the first integrator step completed at t >= TERMINATE_AT_STEP s asks to end */
    if (BASE(c->m)->time >= TERMINATE_AT_STEP - 1e-9) {
        *terminateSimulation = fmi3True;
        BASE(c->m)->terminated = true;
    }
#endif
    return fmi3OK;
}
fmi3Status fmi3SetTime(fmi3Instance inst, fmi3Float64 time) {
    INST(inst);
    ME_ONLY("fmi3SetTime");
    if (!mode_in(c, "fmi3SetTime", B(M_EVENT) | B(M_CONTINUOUS_TIME))) return fmi3Error;
    BASE(c->m)->time = time;
    return fmi3OK;
}
fmi3Status fmi3SetContinuousStates(fmi3Instance inst, const fmi3Float64 x[], size_t nx) {
    INST(inst);
    ME_ONLY("fmi3SetContinuousStates");
    if (!mode_in(c, "fmi3SetContinuousStates", B(M_CONTINUOUS_TIME))) return fmi3Error;
    NX_IS("fmi3SetContinuousStates", nx);
    md_set_x(c->m, x);
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance inst, fmi3Float64 d[], size_t nx) {
    INST(inst);
    ME_ONLY("fmi3GetContinuousStateDerivatives");
    NX_IS("fmi3GetContinuousStateDerivatives", nx);
    update(c);
    md_get_dx(c->m, d);
    return fmi3OK;
}
fmi3Status fmi3GetEventIndicators(fmi3Instance inst, fmi3Float64 z[], size_t nz) {
    INST(inst);
    (void)z;
    ME_ONLY("fmi3GetEventIndicators");
    if (nz != 0) { LOG_ERR(c, "fmi3GetEventIndicators(): nz=%zu, expected 0.", nz); return fmi3Error; }
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStates(fmi3Instance inst, fmi3Float64 x[], size_t nx) {
    INST(inst);
    ME_ONLY("fmi3GetContinuousStates");
    NX_IS("fmi3GetContinuousStates", nx);
    update(c);
    md_get_x(c->m, x);
    return fmi3OK;
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance inst, fmi3Float64 n[], size_t nx) {
    INST(inst);
    ME_ONLY("fmi3GetNominalsOfContinuousStates");
    NX_IS("fmi3GetNominalsOfContinuousStates", nx);
    for (size_t i = 0; i < nx; i++) n[i] = 1.0;
    return fmi3OK;
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance inst, size_t *nz) {
    INST(inst); *nz = 0; return fmi3OK;
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance inst, size_t *nx) {
    INST(inst); *nx = c->type == IF_ME ? MODEL_NX : 0; return fmi3OK;
}

/* ---- Co-Simulation ---- */
fmi3Status fmi3EnterStepMode(fmi3Instance inst) {
    INST(inst);
    if (!mode_in(c, "fmi3EnterStepMode", B(M_STEP))) return fmi3Error;
    return fmi3OK;
}
fmi3Status fmi3GetOutputDerivatives(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    INST(inst); (void)vr; (void)nvr; (void)orders; (void)values; (void)nValues;
    UNSUPPORTED("fmi3GetOutputDerivatives");
}
fmi3Status fmi3DoStep(fmi3Instance inst, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    INST(inst);
    (void)noSetFMUStatePriorToCurrentPoint;
    Status s = do_step(c, currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = BASE(c->m)->terminated;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = BASE(c->m)->time;
    return (fmi3Status)s;
}

/* ---- Scheduled Execution (not supported) ---- */
fmi3Status fmi3ActivateModelPartition(fmi3Instance inst, fmi3ValueReference clockReference, fmi3Float64 activationTime) {
    INST(inst); (void)clockReference; (void)activationTime; UNSUPPORTED("fmi3ActivateModelPartition");
}
