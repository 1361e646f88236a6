/* loop_a: y = u + c  (direct feedthrough). With loop_b (y = g*u) connected
 * a.u <- b.y, b.u <- a.y the fixed point is a.y = c / (1 - g). */
#include "model.h"

enum { VR_TIME = 0, VR_C = 1, VR_U = 2, VR_Y = 3 };

struct ModelData { Common base; double c, u, y; };

const VarDef MODEL_VARS[] = {
    VAR(VR_TIME, T_F64, base.time, W_NONE),
    VAR(VR_C, T_F64, c, W_PARAM_TUNABLE),
    VAR(VR_U, T_F64, u, W_INPUT),
    VAR(VR_Y, T_F64, y, W_NONE),
};
const size_t MODEL_NVARS = sizeof(MODEL_VARS) / sizeof(MODEL_VARS[0]);
const size_t MODEL_DATA_SIZE = sizeof(ModelData);
const size_t MODEL_NX = 0;

void md_set_start_values(ModelData *m) { m->c = 1.0; m->u = 0.0; m->y = m->u + m->c; }
void md_calculate_values(Instance *c, ModelData *m, bool initializing) { (void)c; (void)initializing; m->y = m->u + m->c; }
Status md_do_step(Instance *c, ModelData *m, double h) { (void)c; (void)m; (void)h; return ST_OK; }
