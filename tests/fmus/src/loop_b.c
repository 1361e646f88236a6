/* loop_b: y = g*u  (direct feedthrough), see loop_a.c */
#include "model.h"

enum { VR_TIME = 0, VR_G = 1, VR_U = 2, VR_Y = 3 };

struct ModelData { Common base; double g, u, y; };

const VarDef MODEL_VARS[] = {
    VAR(VR_TIME, T_F64, base.time, W_NONE),
    VAR(VR_G, T_F64, g, W_PARAM_TUNABLE),
    VAR(VR_U, T_F64, u, W_INPUT),
    VAR(VR_Y, T_F64, y, W_NONE),
};
const size_t MODEL_NVARS = sizeof(MODEL_VARS) / sizeof(MODEL_VARS[0]);
const size_t MODEL_DATA_SIZE = sizeof(ModelData);
const size_t MODEL_NX = 0;

void md_set_start_values(ModelData *m) { m->g = 0.5; m->u = 0.0; m->y = m->g * m->u; }
void md_calculate_values(Instance *c, ModelData *m, bool initializing) { (void)c; (void)initializing; m->y = m->g * m->u; }
Status md_do_step(Instance *c, ModelData *m, double h) { (void)c; (void)m; (void)h; return ST_OK; }
