/* FMI 2.0 API (Co-Simulation + Model Exchange) on top of model.h */
#include "fmi2Functions.h"

#define API_CALLBACK_FIELDS fmi2CallbackFunctions cb;
#include "common.c"

static void api_log(Instance *c, Status status, const char *category, const char *msg) {
    if (c->cb.logger)
        c->cb.logger(c->cb.componentEnvironment, c->instanceName, (fmi2Status)status, category, "%s", msg);
}

#define INST(comp) Instance *c = (Instance *)(comp); if (!c) return fmi2Error; if (c->mode == M_ERROR) return fmi2Error

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    INST(comp);
    c->loggingOn = loggingOn;
    if (nCategories == 0) {
        c->logEvents = true;
    } else {
        c->logEvents = false;
        for (size_t i = 0; i < nCategories; i++) {
            if (!strcmp(categories[i], "logEvents")) c->logEvents = true;
            else if (strcmp(categories[i], "logStatusError") && strcmp(categories[i], "logStatusWarning") &&
                     strcmp(categories[i], "logStatusDiscard")) {
                LOG_ERR(c, "fmi2SetDebugLogging(): unknown category '%s'.", categories[i]);
                return fmi2Error;
            }
        }
    }
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation; (void)visible;
    if (!functions) return NULL;
    Instance *c = instance_new(instanceName, fmuGUID, fmuType == fmi2CoSimulation ? IF_CS : IF_ME, loggingOn);
    if (!c) return NULL;
    c->cb = *functions;
    if (!instance_check(c, fmuGUID)) { instance_free(c); return NULL; }
    LOG_CALL(c, "fmi2Instantiate(%s, type=%d)", c->instanceName, (int)fmuType);
    return c;
}

void fmi2FreeInstance(fmi2Component comp) {
    Instance *c = comp;
    if (!c) return;
    LOG_CALL(c, "fmi2FreeInstance()");
    instance_free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    INST(comp);
    (void)toleranceDefined; (void)tolerance;
    if (!mode_in(c, "fmi2SetupExperiment", B(M_INSTANTIATED))) return fmi2Error;
    c->startTime = startTime;
    c->stopTimeDefined = stopTimeDefined;
    c->stopTime = stopTime;
    BASE(c->m)->time = startTime;
    LOG_CALL(c, "fmi2SetupExperiment(startTime=%g)", startTime);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp) {
    INST(comp);
    if (!mode_in(c, "fmi2EnterInitializationMode", B(M_INSTANTIATED))) return fmi2Error;
    c->mode = M_INITIALIZATION;
    LOG_CALL(c, "fmi2EnterInitializationMode()");
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
    INST(comp);
    if (!mode_in(c, "fmi2ExitInitializationMode", B(M_INITIALIZATION))) return fmi2Error;
    if (md_check_parameters(c, c->m) > ST_WARNING) return fmi2Error;
    update(c); /* still initializing: computes initial values */
    c->mode = c->type == IF_CS ? M_STEP : M_EVENT;
    update(c);
    LOG_CALL(c, "fmi2ExitInitializationMode()");
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component comp) {
    INST(comp);
    if (!mode_in(c, "fmi2Terminate", B(M_STEP) | B(M_EVENT) | B(M_CONTINUOUS_TIME))) return fmi2Error;
    c->mode = M_TERMINATED;
    LOG_CALL(c, "fmi2Terminate()");
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component comp) {
    Instance *c = comp;
    if (!c) return fmi2Error;
#ifdef FAIL_RESET
    LOG_ERR(c, "fmi2Reset() is not supported by this build (variant no_reset).");
    return fmi2Error;
#endif
    instance_reset(c);
    LOG_CALL(c, "fmi2Reset()");
    return fmi2OK;
}

/* ---- getters / setters ---- */
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return (fmi2Status)get_values(c, "fmi2GetReal", vr, nvr, T_F64, value, nvr, sizeof(fmi2Boolean));
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return (fmi2Status)get_values(c, "fmi2GetInteger", vr, nvr, T_I32, value, nvr, sizeof(fmi2Boolean));
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    return (fmi2Status)get_values(c, "fmi2GetBoolean", vr, nvr, T_BOOL, value, nvr, sizeof(fmi2Boolean));
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    return (fmi2Status)get_values(c, "fmi2GetString", vr, nvr, T_STR, (void *)value, nvr, sizeof(fmi2Boolean));
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return (fmi2Status)set_values(c, "fmi2SetReal", vr, nvr, T_F64, value, nvr, sizeof(fmi2Boolean));
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    return (fmi2Status)set_values(c, "fmi2SetInteger", vr, nvr, T_I32, value, nvr, sizeof(fmi2Boolean));
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    return (fmi2Status)set_values(c, "fmi2SetBoolean", vr, nvr, T_BOOL, value, nvr, sizeof(fmi2Boolean));
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    return (fmi2Status)set_values(c, "fmi2SetString", vr, nvr, T_STR, value, nvr, sizeof(fmi2Boolean));
}

/* ---- FMU state ---- */
fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate) {
    INST(comp);
    return (fmi2Status)get_state(c, FMUstate);
}
fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate FMUstate) {
    INST(comp);
    Status s = state_restore(c, FMUstate);
    LOG_CALL(c, "fmi2SetFMUstate(t=%g)", BASE(c->m)->time);
    return (fmi2Status)s;
}
fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate) {
    INST(comp);
    if (FMUstate) { free(*FMUstate); *FMUstate = NULL; }
    return fmi2OK;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate FMUstate, size_t *size) {
    INST(comp);
    (void)FMUstate;
    *size = STATE_SIZE;
    return fmi2OK;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    INST(comp);
    if (!FMUstate || size < STATE_SIZE) { LOG_ERR(c, "fmi2SerializeFMUstate(): bad arguments."); return fmi2Error; }
    memcpy(serializedState, FMUstate, STATE_SIZE);
    return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    INST(comp);
    const StateHeader *h = (const StateHeader *)serializedState;
    if (size != STATE_SIZE || h->magic != STATE_MAGIC) { LOG_ERR(c, "fmi2DeSerializeFMUstate(): invalid data."); return fmi2Error; }
    if (!*FMUstate) *FMUstate = malloc(STATE_SIZE);
    memcpy(*FMUstate, serializedState, STATE_SIZE);
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component comp, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    INST(comp);
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    LOG_ERR(c, "fmi2GetDirectionalDerivative() is not supported.");
    return fmi2Error;
}

/* ---- Model Exchange ---- */
fmi2Status fmi2EnterEventMode(fmi2Component comp) {
    INST(comp);
    if (!mode_in(c, "fmi2EnterEventMode", B(M_EVENT) | B(M_CONTINUOUS_TIME))) return fmi2Error;
    c->mode = M_EVENT;
    c->isNewEventIteration = true;
    return fmi2OK;
}
fmi2Status fmi2NewDiscreteStates(fmi2Component comp, fmi2EventInfo *info) {
    INST(comp);
    if (!mode_in(c, "fmi2NewDiscreteStates", B(M_EVENT))) return fmi2Error;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0;
#ifdef TERMINATE_AT_EVENT
    /* variant me_terminate_event: a time event at TERMINATE_AT_EVENT s, where the FMU asks to end */
    if (BASE(c->m)->time >= TERMINATE_AT_EVENT - 1e-9) {
        info->terminateSimulation = fmi2True;
        BASE(c->m)->terminated = true;
    } else {
        info->nextEventTimeDefined = fmi2True;
        info->nextEventTime = TERMINATE_AT_EVENT;
    }
#endif
    c->isNewEventIteration = false;
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component comp) {
    INST(comp);
    if (!mode_in(c, "fmi2EnterContinuousTimeMode", B(M_EVENT))) return fmi2Error;
    c->mode = M_CONTINUOUS_TIME;
    return fmi2OK;
}
fmi2Status fmi2CompletedIntegratorStep(fmi2Component comp, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    INST(comp);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!mode_in(c, "fmi2CompletedIntegratorStep", B(M_CONTINUOUS_TIME))) return fmi2Error;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
#ifdef TERMINATE_AT_STEP
    /* variant me_terminate_step: the first integrator step completed at t >= TERMINATE_AT_STEP s asks to end */
    if (BASE(c->m)->time >= TERMINATE_AT_STEP - 1e-9) {
        *terminateSimulation = fmi2True;
        BASE(c->m)->terminated = true;
    }
#endif
    return fmi2OK;
}
fmi2Status fmi2SetTime(fmi2Component comp, fmi2Real time) {
    INST(comp);
    if (!mode_in(c, "fmi2SetTime", B(M_EVENT) | B(M_CONTINUOUS_TIME))) return fmi2Error;
    BASE(c->m)->time = time;
    return fmi2OK;
}
fmi2Status fmi2SetContinuousStates(fmi2Component comp, const fmi2Real x[], size_t nx) {
    INST(comp);
    if (!mode_in(c, "fmi2SetContinuousStates", B(M_CONTINUOUS_TIME))) return fmi2Error;
    if (nx != MODEL_NX) { LOG_ERR(c, "fmi2SetContinuousStates(): nx=%zu, expected %zu.", nx, MODEL_NX); return fmi2Error; }
    md_set_x(c->m, x);
    return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component comp, fmi2Real derivatives[], size_t nx) {
    INST(comp);
    if (nx != MODEL_NX) { LOG_ERR(c, "fmi2GetDerivatives(): nx=%zu, expected %zu.", nx, MODEL_NX); return fmi2Error; }
    update(c);
    md_get_dx(c->m, derivatives);
    return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component comp, fmi2Real eventIndicators[], size_t ni) {
    INST(comp);
    (void)eventIndicators;
    if (ni != 0) { LOG_ERR(c, "fmi2GetEventIndicators(): ni=%zu, expected 0.", ni); return fmi2Error; }
    return fmi2OK;
}
fmi2Status fmi2GetContinuousStates(fmi2Component comp, fmi2Real x[], size_t nx) {
    INST(comp);
    if (nx != MODEL_NX) { LOG_ERR(c, "fmi2GetContinuousStates(): nx=%zu, expected %zu.", nx, MODEL_NX); return fmi2Error; }
    update(c);
    md_get_x(c->m, x);
    return fmi2OK;
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component comp, fmi2Real x_nominal[], size_t nx) {
    INST(comp);
    if (nx != MODEL_NX) { LOG_ERR(c, "fmi2GetNominalsOfContinuousStates(): nx=%zu, expected %zu.", nx, MODEL_NX); return fmi2Error; }
    for (size_t i = 0; i < nx; i++) x_nominal[i] = 1.0;
    return fmi2OK;
}

/* ---- Co-Simulation ---- */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    INST(comp);
    (void)vr; (void)nvr; (void)order; (void)value;
    LOG_ERR(c, "fmi2SetRealInputDerivatives() is not supported (canInterpolateInputs=false).");
    return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    INST(comp);
    (void)vr; (void)nvr; (void)order; (void)value;
    LOG_ERR(c, "fmi2GetRealOutputDerivatives() is not supported (maxOutputDerivativeOrder=0).");
    return fmi2Error;
}
fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentCommunicationPoint) {
    INST(comp);
    (void)noSetFMUStatePriorToCurrentCommunicationPoint;
    Status s = do_step(c, currentCommunicationPoint, communicationStepSize);
    /* asking to terminate: fmi2Discard, then fmi2Terminated = true and fmi2LastSuccessfulTime = t + h */
    if (s <= ST_WARNING && BASE(c->m)->terminated) return fmi2Discard;
    return (fmi2Status)s;
}
fmi2Status fmi2CancelStep(fmi2Component comp) {
    INST(comp);
    LOG_ERR(c, "fmi2CancelStep() is not supported (no asynchronous steps).");
    return fmi2Error;
}
fmi2Status fmi2GetStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Status *value) {
    INST(comp);
    if (s != fmi2DoStepStatus) { LOG_ERR(c, "fmi2GetStatus(): unsupported status kind %d.", (int)s); return fmi2Discard; }
    *value = (fmi2Status)c->lastStepStatus;
    return fmi2OK;
}
fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value) {
    INST(comp);
    if (s != fmi2LastSuccessfulTime) { LOG_ERR(c, "fmi2GetRealStatus(): unsupported status kind %d.", (int)s); return fmi2Discard; }
    *value = BASE(c->m)->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Integer *value) {
    INST(comp);
    (void)value;
    LOG_ERR(c, "fmi2GetIntegerStatus(): unsupported status kind %d.", (int)s);
    return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Boolean *value) {
    INST(comp);
    if (s != fmi2Terminated) { LOG_ERR(c, "fmi2GetBooleanStatus(): unsupported status kind %d.", (int)s); return fmi2Discard; }
    /* after a discarded step the slave is NOT terminated: the master may retry with a smaller step */
    *value = BASE(c->m)->terminated ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component comp, const fmi2StatusKind s, fmi2String *value) {
    INST(comp);
    (void)value;
    LOG_ERR(c, "fmi2GetStringStatus(): unsupported status kind %d.", (int)s);
    return fmi2Discard;
}
