/* feedthrough: every input is copied to the matching output (direct feedthrough).
 * FMI 2: real/int/bool/string.  FMI 3 additionally: float32, int64, uint8,
 * vec_in/vec_out (Float64[n], n structural parameter 1..8, start 3) and
 * mat_out (Float64[2][3], mat_out[i][j] = real_in*(i+1) + j). */
#include <string.h>
#include "model.h"

#define N_MAX 8

enum {
    VR_TIME = 0, VR_REAL_IN = 1, VR_INT_IN = 2, VR_BOOL_IN = 3, VR_STRING_IN = 4,
    VR_REAL_OUT = 5, VR_INT_OUT = 6, VR_BOOL_OUT = 7, VR_STRING_OUT = 8,
    VR_N = 9, VR_FLOAT32_IN = 10, VR_INT64_IN = 11, VR_UINT8_IN = 12, VR_VEC_IN = 13,
    VR_FLOAT32_OUT = 14, VR_INT64_OUT = 15, VR_UINT8_OUT = 16, VR_VEC_OUT = 17, VR_MAT_OUT = 18
};

struct ModelData {
    Common base;
    double real_in, real_out;
    int32_t int_in, int_out;
    bool bool_in, bool_out;
    char string_in[STR_LEN], string_out[STR_LEN];
#if FMI_VERSION == 3
    uint64_t n;
    float float32_in, float32_out;
    int64_t int64_in, int64_out;
    uint8_t uint8_in, uint8_out;
    double vec_in[N_MAX], vec_out[N_MAX];
    double mat_out[2 * 3];
#endif
};

const VarDef MODEL_VARS[] = {
    VAR(VR_TIME, T_F64, base.time, W_NONE),
    VAR(VR_REAL_IN, T_F64, real_in, W_INPUT),
    VAR(VR_INT_IN, T_I32, int_in, W_INPUT),
    VAR(VR_BOOL_IN, T_BOOL, bool_in, W_INPUT),
    VAR(VR_STRING_IN, T_STR, string_in, W_INPUT),
    VAR(VR_REAL_OUT, T_F64, real_out, W_NONE),
    VAR(VR_INT_OUT, T_I32, int_out, W_NONE),
    VAR(VR_BOOL_OUT, T_BOOL, bool_out, W_NONE),
    VAR(VR_STRING_OUT, T_STR, string_out, W_NONE),
#if FMI_VERSION == 3
    VAR(VR_N, T_U64, n, W_STRUCTURAL),
    VAR(VR_FLOAT32_IN, T_F32, float32_in, W_INPUT),
    VAR(VR_INT64_IN, T_I64, int64_in, W_INPUT),
    VAR(VR_UINT8_IN, T_U8, uint8_in, W_INPUT),
    VARR(VR_VEC_IN, T_F64, vec_in, n, N_MAX, W_INPUT),
    VAR(VR_FLOAT32_OUT, T_F32, float32_out, W_NONE),
    VAR(VR_INT64_OUT, T_I64, int64_out, W_NONE),
    VAR(VR_UINT8_OUT, T_U8, uint8_out, W_NONE),
    VARR(VR_VEC_OUT, T_F64, vec_out, n, N_MAX, W_NONE),
    ARR(VR_MAT_OUT, T_F64, mat_out, 6, W_NONE),
#endif
};
const size_t MODEL_NVARS = sizeof(MODEL_VARS) / sizeof(MODEL_VARS[0]);
const size_t MODEL_DATA_SIZE = sizeof(ModelData);
const size_t MODEL_NX = 0;

void md_calculate_values(Instance *c, ModelData *m, bool initializing) {
    (void)c; (void)initializing;
    m->real_out = m->real_in;
    m->int_out = m->int_in;
    m->bool_out = m->bool_in;
    strcpy(m->string_out, m->string_in);
#if FMI_VERSION == 3
    m->float32_out = m->float32_in;
    m->int64_out = m->int64_in;
    m->uint8_out = m->uint8_in;
    for (size_t i = 0; i < N_MAX; i++) m->vec_out[i] = i < m->n ? m->vec_in[i] : 0.0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 3; j++) m->mat_out[i * 3 + j] = m->real_in * (i + 1) + j;
#endif
}

void md_set_start_values(ModelData *m) {
    m->real_in = 0.0;
    m->int_in = 0;
    m->bool_in = false;
    m->string_in[0] = '\0';
#if FMI_VERSION == 3
    m->n = 3;
    m->float32_in = 0.0f;
    m->int64_in = 0;
    m->uint8_in = 0;
    for (size_t i = 0; i < N_MAX; i++) m->vec_in[i] = 0.0;
#endif
    md_calculate_values(NULL, m, true);
}

Status md_do_step(Instance *c, ModelData *m, double h) { (void)c; (void)m; (void)h; return ST_OK; }
