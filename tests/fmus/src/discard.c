/* discard: x' = u with ONE explicit Euler step per doStep (x += u*h).
 * A doStep with h > h_max + 1e-12 returns Discard and leaves the state untouched,
 * so a master can roll back / retry with a smaller step. */
#include "model.h"

enum { VR_TIME = 0, VR_H_MAX = 1, VR_X0 = 2, VR_U = 3, VR_X = 4 };

struct ModelData {
    Common base;
    double h_max, x0, u, x;
};

const VarDef MODEL_VARS[] = {
    VAR(VR_TIME, T_F64, base.time, W_NONE),
    VAR(VR_H_MAX, T_F64, h_max, W_PARAM_TUNABLE),
    VAR(VR_X0, T_F64, x0, W_PARAM_FIXED),
    VAR(VR_U, T_F64, u, W_INPUT),
    VAR(VR_X, T_F64, x, W_NONE),
};
const size_t MODEL_NVARS = sizeof(MODEL_VARS) / sizeof(MODEL_VARS[0]);
const size_t MODEL_DATA_SIZE = sizeof(ModelData);
const size_t MODEL_NX = 0;

void md_set_start_values(ModelData *m) {
    m->h_max = 0.05;
    m->x0 = 0.0;
    m->u = 1.0;
    m->x = m->x0;
}

void md_calculate_values(Instance *c, ModelData *m, bool initializing) {
    (void)c;
    if (initializing) m->x = m->x0;
}

Status md_do_step(Instance *c, ModelData *m, double h) {
    if (h > m->h_max + 1e-12) {
        fmu_log(c, ST_DISCARD, "logStatusDiscard",
                "Step size h=%.17g at t=%.17g exceeds h_max=%.17g: step discarded, state unchanged.",
                h, m->base.time, m->h_max);
        return ST_DISCARD;
    }
    m->x += m->u * h;
    return ST_OK;
}
