/* Generic instance handling shared by fmi2.c and fmi3.c (#included, not compiled alone). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "model.h"

typedef enum {
    M_INSTANTIATED, M_CONFIGURATION, M_INITIALIZATION, M_STEP, M_EVENT,
    M_CONTINUOUS_TIME, M_RECONFIGURATION, M_TERMINATED, M_ERROR
} Mode;

static const char *MODE_NAMES[] = {
    "Instantiated", "ConfigurationMode", "InitializationMode", "StepMode", "EventMode",
    "ContinuousTimeMode", "ReconfigurationMode", "Terminated", "Error"
};

typedef enum { IF_ME = 0, IF_CS = 1 } InterfaceType;

struct Instance {
    char *instanceName;
    InterfaceType type;
    Mode mode;
    Mode modeBeforeConfig;
    bool loggingOn;
    bool logEvents;          /* category "logEvents" enabled (debug messages) */
    API_CALLBACK_FIELDS      /* defined by fmi2.c / fmi3.c */
    ModelData *m;
    double startTime, stopTime;
    bool stopTimeDefined;
    Status lastStepStatus;
    bool isNewEventIteration;
};

/* the model data is malloc'd with MODEL_DATA_SIZE; base is its first member */
#define BASE(m) ((Common *)(m))

static void api_log(Instance *c, Status status, const char *category, const char *msg);

void fmu_log(Instance *c, Status status, const char *category, const char *fmt, ...) {
    if (!c) return;
    /* debug (OK-level) messages only when logging is on and logEvents is enabled;
       warnings/discards/errors are always reported */
    if (status == ST_OK && !(c->loggingOn && c->logEvents)) return;
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    api_log(c, status, category, buf);
}

#define LOG_CALL(c, fmt, ...) fmu_log(c, ST_OK, "logEvents", fmt, ##__VA_ARGS__)
#define LOG_ERR(c, fmt, ...) fmu_log(c, ST_ERROR, "logStatusError", fmt, ##__VA_ARGS__)

/* ---- weak defaults for optional hooks ---- */
__attribute__((weak)) void md_get_x(ModelData *m, double x[]) { (void)m; (void)x; }
__attribute__((weak)) void md_set_x(ModelData *m, const double x[]) { (void)m; (void)x; }
__attribute__((weak)) void md_get_dx(ModelData *m, double dx[]) { (void)m; (void)dx; }
__attribute__((weak)) Status md_check_structural(Instance *c, ModelData *m) { (void)c; (void)m; return ST_OK; }
__attribute__((weak)) Status md_check_parameters(Instance *c, ModelData *m) { (void)c; (void)m; return ST_OK; }

static bool mode_in(Instance *c, const char *fname, unsigned mask) {
    if (mask & (1u << c->mode)) return true;
    LOG_ERR(c, "%s() must not be called in %s.", fname, MODE_NAMES[c->mode]);
    return false;
}
#define B(x) (1u << (x))
#define ANY_BUT_ERROR (~B(M_ERROR))

static Instance *instance_new(const char *instanceName, const char *token, InterfaceType type,
                              bool loggingOn) {
    Instance *c = calloc(1, sizeof(Instance));
    if (!c) return NULL;
    c->instanceName = strdup(instanceName ? instanceName : "");
    c->type = type;
    c->mode = M_INSTANTIATED;
    c->loggingOn = loggingOn;
    c->logEvents = true;
    c->m = calloc(1, MODEL_DATA_SIZE);
    md_set_start_values(c->m);
    c->lastStepStatus = ST_OK;
    (void)token;
    return c;
}

/* checks done after the callbacks are stored (so that errors can be logged) */
static bool instance_check(Instance *c, const char *token) {
#ifdef FAIL_INSTANTIATE
    (void)token;
    LOG_ERR(c, "Instantiation of '%s' failed on purpose (variant fail_instantiate).", c->instanceName);
    return false;
#else
    if (!token || strcmp(token, MODEL_GUID) != 0) {
        LOG_ERR(c, "Wrong GUID/instantiationToken '%s', expected '%s'.", token ? token : "(null)", MODEL_GUID);
        return false;
    }
    return true;
#endif
}

static void instance_free(Instance *c) {
    if (!c) return;
    free(c->m);
    free(c->instanceName);
    free(c);
}

static void instance_reset(Instance *c) {
    memset(c->m, 0, MODEL_DATA_SIZE);
    md_set_start_values(c->m);
    c->mode = M_INSTANTIATED;
    c->lastStepStatus = ST_OK;
    c->startTime = 0;
    c->stopTime = 0;
    c->stopTimeDefined = false;
}

static void update(Instance *c) {
    md_calculate_values(c, c->m, c->mode == M_INITIALIZATION);
}

/* ---- variable access ---- */

static const VarDef *find_var(Instance *c, unsigned vr) {
    for (size_t i = 0; i < MODEL_NVARS; i++)
        if (MODEL_VARS[i].vr == vr) return &MODEL_VARS[i];
    LOG_ERR(c, "Unknown value reference %u.", vr);
    return NULL;
}

static size_t var_count(const ModelData *m, const VarDef *v) {
    if (v->dim_offset < 0) return v->count;
    return (size_t)*(const uint64_t *)((const char *)m + v->dim_offset);
}

static size_t type_size(VarType t) {
    switch (t) {
    case T_F64: return sizeof(double);
    case T_F32: return sizeof(float);
    case T_I32: return sizeof(int32_t);
    case T_I64: return sizeof(int64_t);
    case T_U8: return sizeof(uint8_t);
    case T_U64: return sizeof(uint64_t);
    case T_BOOL: return sizeof(bool);
    case T_STR: return STR_LEN;
    }
    return 0;
}

static const char *TYPE_NAMES[] = {"Float64", "Float32", "Int32", "Int64", "UInt8", "UInt64", "Boolean", "String"};

/* api_bool_size: sizeof the API's boolean type (fmi2Boolean=int, fmi3Boolean=bool) */
static Status get_values(Instance *c, const char *fname, const unsigned vr[], size_t nvr, VarType t,
                         void *values, size_t nValues, size_t api_bool_size) {
    if (!c) return ST_ERROR;
    if (c->mode == M_ERROR) return ST_ERROR;
    if (nvr > 0 && (!vr || !values)) { LOG_ERR(c, "%s(): NULL argument.", fname); return ST_ERROR; }
    if (c->mode != M_INSTANTIATED && c->mode != M_CONFIGURATION) update(c);
    size_t k = 0;
    for (size_t i = 0; i < nvr; i++) {
        const VarDef *v = find_var(c, vr[i]);
        if (!v) return ST_ERROR;
        if (v->type != t) {
            LOG_ERR(c, "%s(): variable %u is of type %s.", fname, vr[i], TYPE_NAMES[v->type]);
            return ST_ERROR;
        }
        size_t n = var_count(c->m, v);
        if (k + n > nValues) { LOG_ERR(c, "%s(): nValues=%zu is too small.", fname, nValues); return ST_ERROR; }
        const char *src = (const char *)c->m + v->offset;
        for (size_t j = 0; j < n; j++, k++) {
            if (t == T_STR) {
                ((const char **)values)[k] = src + j * STR_LEN;
            } else if (t == T_BOOL) {
                bool b = ((const bool *)src)[j];
                if (api_bool_size == sizeof(int)) ((int *)values)[k] = b; else ((bool *)values)[k] = b;
            } else {
                size_t s = type_size(t);
                memcpy((char *)values + k * s, src + j * s, s);
            }
        }
    }
    if (k != nValues) { LOG_ERR(c, "%s(): expected nValues=%zu but got %zu.", fname, k, nValues); return ST_ERROR; }
    return ST_OK;
}

static bool can_write(Instance *c, const char *fname, const VarDef *v) {
    Mode md = c->mode;
    bool ok = false;
    switch (v->writable) {
    case W_NONE: ok = false; break;
    case W_PARAM_FIXED: ok = md == M_INSTANTIATED || md == M_INITIALIZATION; break;
    case W_PARAM_TUNABLE:
    case W_INPUT:
        ok = md == M_INSTANTIATED || md == M_INITIALIZATION || md == M_STEP || md == M_EVENT ||
             (md == M_CONTINUOUS_TIME && v->writable == W_INPUT);
        break;
    case W_STRUCTURAL: ok = md == M_CONFIGURATION || md == M_RECONFIGURATION; break;
    }
    if (!ok) LOG_ERR(c, "%s(): variable %u cannot be set in %s.", fname, v->vr, MODE_NAMES[md]);
    return ok;
}

static Status set_values(Instance *c, const char *fname, const unsigned vr[], size_t nvr, VarType t,
                         const void *values, size_t nValues, size_t api_bool_size) {
    if (!c) return ST_ERROR;
    if (c->mode == M_ERROR) return ST_ERROR;
    if (nvr > 0 && (!vr || !values)) { LOG_ERR(c, "%s(): NULL argument.", fname); return ST_ERROR; }
    /* validate everything first so that a failing call changes nothing */
    size_t k = 0;
    for (size_t i = 0; i < nvr; i++) {
        const VarDef *v = find_var(c, vr[i]);
        if (!v) return ST_ERROR;
        if (v->type != t) {
            LOG_ERR(c, "%s(): variable %u is of type %s.", fname, vr[i], TYPE_NAMES[v->type]);
            return ST_ERROR;
        }
        if (!can_write(c, fname, v)) return ST_ERROR;
        size_t n = var_count(c->m, v);
        if (t == T_STR) {
            for (size_t j = 0; j < n; j++) {
                const char *s = ((const char *const *)values)[k + j];
                if (!s || strlen(s) >= STR_LEN) {
                    LOG_ERR(c, "%s(): string for variable %u is NULL or too long.", fname, vr[i]);
                    return ST_ERROR;
                }
            }
        }
        k += n;
    }
    if (k != nValues) { LOG_ERR(c, "%s(): expected nValues=%zu but got %zu.", fname, k, nValues); return ST_ERROR; }

    /* for structural parameters: apply to a copy and let the model check it */
    ModelData *backup = malloc(MODEL_DATA_SIZE);
    memcpy(backup, c->m, MODEL_DATA_SIZE);
    k = 0;
    bool structural = false;
    for (size_t i = 0; i < nvr; i++) {
        const VarDef *v = find_var(c, vr[i]);
        if (v->writable == W_STRUCTURAL) structural = true;
        size_t n = var_count(c->m, v);
        char *dst = (char *)c->m + v->offset;
        for (size_t j = 0; j < n; j++, k++) {
            if (t == T_STR) {
                strcpy(dst + j * STR_LEN, ((const char *const *)values)[k]);
            } else if (t == T_BOOL) {
                ((bool *)dst)[j] = api_bool_size == sizeof(int) ? ((const int *)values)[k] != 0
                                                                 : ((const bool *)values)[k];
            } else {
                size_t s = type_size(t);
                memcpy(dst + j * s, (const char *)values + k * s, s);
            }
        }
    }
    for (size_t i = 0; i < MODEL_NVARS; i++) {  /* array sizes must stay within capacity */
        const VarDef *v = &MODEL_VARS[i];
        if (v->dim_offset >= 0 && (var_count(c->m, v) < 1 || var_count(c->m, v) > v->max_count)) {
            LOG_ERR(c, "%s(): size of variable %u would be %zu, must be in [1, %zu].", fname, v->vr,
                    var_count(c->m, v), v->max_count);
            memcpy(c->m, backup, MODEL_DATA_SIZE);
            free(backup);
            return ST_ERROR;
        }
    }
    if (structural && md_check_structural(c, c->m) > ST_WARNING) {
        memcpy(c->m, backup, MODEL_DATA_SIZE);
        free(backup);
        return ST_ERROR;
    }
    free(backup);
    return ST_OK;
}

/* ---- FMU state ---- */

typedef struct {
    uint32_t magic;
    uint32_t size;
    Mode mode;
    Status lastStepStatus;
    double startTime, stopTime;
    bool stopTimeDefined, isNewEventIteration;
    /* followed by MODEL_DATA_SIZE bytes of ModelData */
} StateHeader;

#define STATE_MAGIC 0xA57B0B1Eu
#define STATE_SIZE (sizeof(StateHeader) + MODEL_DATA_SIZE)

static void state_store(Instance *c, void *state) {
    StateHeader *h = state;
    h->magic = STATE_MAGIC;
    h->size = (uint32_t)STATE_SIZE;
    h->mode = c->mode;
    h->lastStepStatus = c->lastStepStatus;
    h->startTime = c->startTime;
    h->stopTime = c->stopTime;
    h->stopTimeDefined = c->stopTimeDefined;
    h->isNewEventIteration = c->isNewEventIteration;
    memcpy((char *)state + sizeof(StateHeader), c->m, MODEL_DATA_SIZE);
}

static Status state_restore(Instance *c, const void *state) {
    const StateHeader *h = state;
    if (!h || h->magic != STATE_MAGIC || h->size != STATE_SIZE) {
        LOG_ERR(c, "Invalid FMU state.");
        return ST_ERROR;
    }
    c->mode = h->mode;
    c->lastStepStatus = h->lastStepStatus;
    c->startTime = h->startTime;
    c->stopTime = h->stopTime;
    c->stopTimeDefined = h->stopTimeDefined;
    c->isNewEventIteration = h->isNewEventIteration;
    memcpy(c->m, (const char *)state + sizeof(StateHeader), MODEL_DATA_SIZE);
    return ST_OK;
}

static Status get_state(Instance *c, void **state) {
    if (!c || !state) return ST_ERROR;
    if (!*state) *state = malloc(STATE_SIZE);
    if (!*state) { LOG_ERR(c, "Out of memory."); return ST_ERROR; }
    state_store(c, *state);
    LOG_CALL(c, "GetFMUState(t=%g)", BASE(c->m)->time);
    return ST_OK;
}

/* ---- co-simulation step ---- */

#ifdef CRASH_AFTER
/* How the crash variants end: a real invalid write, abort(), exit(3), or sleep for ever. */
static void crash(void) {
#if defined(CRASH_SEGFAULT)
    volatile int *volatile nowhere = NULL; /* volatile twice: the store is neither dropped nor a trap */
    *nowhere = 1;
#elif defined(CRASH_ABORT)
    abort();
#elif defined(CRASH_EXIT)
    exit(3);
#elif defined(CRASH_HANG)
    for (;;) sleep(3600);
#else
#error "CRASH_AFTER needs one of CRASH_SEGFAULT, CRASH_ABORT, CRASH_EXIT, CRASH_HANG"
#endif
}
#endif

static Status do_step(Instance *c, double t, double h) {
    if (!mode_in(c, "DoStep", B(M_STEP))) return ST_ERROR;
    Common *base = BASE(c->m);
    if (h <= 0) { LOG_ERR(c, "DoStep(): communicationStepSize=%g must be > 0.", h); return ST_ERROR; }
    if (fabs(t - base->time) > 1e-9 * (1.0 + fabs(t))) {
        LOG_ERR(c, "DoStep(): currentCommunicationPoint=%.17g does not match the FMU time %.17g.", t, base->time);
        return ST_ERROR;
    }
    if (base->terminated) {
        LOG_ERR(c, "DoStep(): the FMU asked to terminate at t=%g; no more steps.", base->time);
        return ST_ERROR;
    }
#ifdef CRASH_AFTER
    /* variants segfault, abort, exit, hang: the doStep after CRASH_AFTER completed steps never returns */
    if (base->steps >= CRASH_AFTER) crash();
#endif
    update(c);
    Status s = md_do_step(c, c->m, h);
    c->lastStepStatus = s;
    if (s == ST_OK || s == ST_WARNING) {
        base->time = t + h;
        update(c);
        base->steps++;
#ifdef TERMINATE_AFTER
        /* variant terminate: the step is complete, then the FMU asks to end the simulation */
        if (base->steps >= TERMINATE_AFTER) {
            base->terminated = true;
            LOG_CALL(c, "DoStep(): %lu steps done, asking to terminate at t=%g", base->steps, base->time);
        }
#endif
    }
    LOG_CALL(c, "DoStep(t=%g, h=%g) -> status %d", t, h, (int)s);
    return s;
}
