/* Shared model interface for the astrobaby test FMUs.
 *
 * A model (ode.c, feedthrough.c, ...) defines `struct ModelData` (plain data,
 * no pointers, first member `Common base`), a variable table and a few hooks.
 * fmi2.c / fmi3.c implement the FMI API generically on top of it, so the same
 * model logic is used for FMI 2.0 and FMI 3.0.  The FMU state is a malloc'd
 * copy of the ModelData (memcpy-able by construction).
 */
#ifndef ASTROBABY_MODEL_H
#define ASTROBABY_MODEL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifndef FMI_VERSION
#error "compile with -DFMI_VERSION=2 or -DFMI_VERSION=3"
#endif
#ifndef MODEL_GUID
#error "compile with -DMODEL_GUID=\"{...}\""
#endif

#define STR_LEN 1024

/* numeric values identical to fmi2Status / fmi3Status */
typedef enum { ST_OK = 0, ST_WARNING = 1, ST_DISCARD = 2, ST_ERROR = 3, ST_FATAL = 4 } Status;

typedef enum { T_F64, T_F32, T_I32, T_I64, T_U8, T_U64, T_BOOL, T_STR } VarType;

/* who may write a variable */
typedef enum {
    W_NONE = 0,       /* outputs, locals, time                               */
    W_PARAM_FIXED,    /* before/during initialization only                  */
    W_PARAM_TUNABLE,  /* any time before terminate                          */
    W_INPUT,          /* any time before terminate                          */
    W_STRUCTURAL      /* FMI 3 (Re)ConfigurationMode only (or FMI 3 init)   */
} Writable;

typedef struct {
    unsigned vr;
    VarType type;
    size_t offset;       /* offset of the first element in ModelData        */
    size_t count;        /* fixed number of elements (scalars: 1)           */
    long dim_offset;     /* >= 0: offset of a uint64_t holding the count    */
    Writable writable;
    size_t max_count;    /* capacity for variable-size arrays               */
} VarDef;

#define VAR(vr, type, field, w) { vr, type, offsetof(ModelData, field), 1, -1, w, 1 }
#define ARR(vr, type, field, n, w) { vr, type, offsetof(ModelData, field), n, -1, w, n }
#define VARR(vr, type, field, dimfield, maxn, w) \
    { vr, type, offsetof(ModelData, field), 0, (long)offsetof(ModelData, dimfield), w, maxn }

typedef struct {
    double time;
    bool terminated;     /* model requested termination (only the `terminate` variant sets it) */
    unsigned long steps; /* doSteps completed since the start */
} Common;

typedef struct ModelData ModelData;
typedef struct Instance Instance;

/* ---- provided by the model file ---- */
extern const VarDef MODEL_VARS[];
extern const size_t MODEL_NVARS;
extern const size_t MODEL_DATA_SIZE;
extern const size_t MODEL_NX;  /* number of continuous states (Model Exchange) */

void   md_set_start_values(ModelData *m);
/* compute outputs/locals from inputs, parameters and states (called lazily
   before every get); initializing=true while in initialization mode */
void   md_calculate_values(Instance *c, ModelData *m, bool initializing);
/* advance from m->base.time by h; must leave m untouched unless it returns ST_OK */
Status md_do_step(Instance *c, ModelData *m, double h);
/* Model Exchange (only needed when MODEL_NX > 0) */
void   md_get_x(ModelData *m, double x[]);
void   md_set_x(ModelData *m, const double x[]);
void   md_get_dx(ModelData *m, double dx[]);
/* optional: validate a structural parameter change; default accepts */
Status md_check_structural(Instance *c, ModelData *m);
/* optional: validate the parameters when initialization ends; default accepts */
Status md_check_parameters(Instance *c, ModelData *m);

/* ---- provided by fmi2.c / fmi3.c ---- */
void fmu_log(Instance *c, Status status, const char *category, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#endif
