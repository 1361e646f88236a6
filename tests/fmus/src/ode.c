/* ode: x' = -a*x + b*u, x(0) = x0, y = x.
 * doStep uses the exact solution for an input held over the step, so the
 * result does not depend on the communication step size:
 *   x(t+h) = x_ss + (x - x_ss) * exp(-a*h),  x_ss = b*u/a   (a != 0)
 *   x(t+h) = x + b*u*h                                    (a == 0)
 */
#include <math.h>
#include "model.h"

enum { VR_TIME = 0, VR_X0 = 1, VR_A = 2, VR_B = 3, VR_U = 4, VR_X = 5, VR_DER_X = 6, VR_Y = 7 };

struct ModelData {
    Common base;
    double x0, a, b, u, x, der_x, y;
};

const VarDef MODEL_VARS[] = {
    VAR(VR_TIME, T_F64, base.time, W_NONE),
    VAR(VR_X0, T_F64, x0, W_PARAM_FIXED),
    VAR(VR_A, T_F64, a, W_PARAM_TUNABLE),
    VAR(VR_B, T_F64, b, W_PARAM_TUNABLE),
    VAR(VR_U, T_F64, u, W_INPUT),
    VAR(VR_X, T_F64, x, W_NONE),
    VAR(VR_DER_X, T_F64, der_x, W_NONE),
    VAR(VR_Y, T_F64, y, W_NONE),
};
const size_t MODEL_NVARS = sizeof(MODEL_VARS) / sizeof(MODEL_VARS[0]);
const size_t MODEL_DATA_SIZE = sizeof(ModelData);
const size_t MODEL_NX = 1;

void md_set_start_values(ModelData *m) {
    m->x0 = 1.0;
    m->a = 1.0;
    m->b = 1.0;
    m->u = 0.0;
    m->x = m->x0;
}

void md_calculate_values(Instance *c, ModelData *m, bool initializing) {
    (void)c;
    if (initializing) m->x = m->x0;
    m->der_x = -m->a * m->x + m->b * m->u;
    m->y = m->x;
}

Status md_do_step(Instance *c, ModelData *m, double h) {
    (void)c;
    if (m->a != 0.0) {
        double xss = m->b * m->u / m->a;
        m->x = xss + (m->x - xss) * exp(-m->a * h);
    } else {
        m->x += m->b * m->u * h;
    }
    return ST_OK;
}

void md_get_x(ModelData *m, double x[]) { x[0] = m->x; }
void md_set_x(ModelData *m, const double x[]) { m->x = x[0]; }
void md_get_dx(ModelData *m, double dx[]) { dx[0] = -m->a * m->x + m->b * m->u; }
