/* What a case owns (case.h). */
#include <stdlib.h>

#include "gearpi/case.h"

void gp_case_free(gp_case *c) {
    if (!c)
        return;
    free(c->text);
    c->text = NULL;
}
