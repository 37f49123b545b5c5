/* The model registry (model.h): the entries listed in src/model/models.def, or in the list
 * named by GP_MODEL_LIST at compile time (a test builds the standard list plus a toy). */
#include <string.h>

#include "gearpi/model.h"

#ifndef GP_MODEL_LIST
#define GP_MODEL_LIST "model/models.def"
#endif

#define GP_MODEL_ENTRY(entry) extern const gp_model_info entry;
#include GP_MODEL_LIST
#undef GP_MODEL_ENTRY

static const gp_model_info *const models[] = {
#define GP_MODEL_ENTRY(entry) &entry,
#include GP_MODEL_LIST
#undef GP_MODEL_ENTRY
};

#define N_MODELS ((int)(sizeof models / sizeof models[0]))

int gp_model_count(void) { return N_MODELS; }

const gp_model_info *gp_model_info_at(int type) {
    return type >= 0 && type < N_MODELS ? models[type] : NULL;
}

const gp_model_info *gp_model_info_find(const char *name, int *type) {
    for (int i = 0; name && i < N_MODELS; i++)
        if (strcmp(name, models[i]->name) == 0) {
            if (type)
                *type = i;
            return models[i];
        }
    return NULL;
}

const char *gp_model_type_name(gp_model_type type) {
    const gp_model_info *m = gp_model_info_at((int)type);
    return m ? m->name : NULL;
}

int gp_model_type_parse(const char *name, gp_model_type *type) {
    int t;
    if (!gp_model_info_find(name, &t))
        return -1;
    if (type)
        *type = (gp_model_type)t;
    return 0;
}

int gp_model_is_nd(const gp_model *m) {
    const gp_model_info *i = m ? gp_model_info_at((int)m->type) : NULL;
    return i && i->dim != 0;
}
