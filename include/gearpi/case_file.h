/* Reading a case file (docs/MODELS.md §7; the keys: gp_case_keys, case.h): an INI file
 * with `--set section.key=value` overrides, validated, with errors that name the file,
 * the line and the key. The I/O layer (libinih); the case itself is case.h. */
#ifndef GEARPI_CASE_FILE_H
#define GEARPI_CASE_FILE_H

#include "gearpi/case.h"
#include "gearpi/error.h"
#include "gearpi/export.h"

GP_BEGIN_DECLS

/* Read, override and validate a case file. set holds n_set strings "section.key=value".
 * On error c is left empty (nothing to free) and err names file:line: key. On success c
 * owns its canonical text: release it with gp_case_free. */
gp_status gp_case_load(const char *path, int n_set, const char *const *set, gp_case *c,
                       gp_error *err);

/* The same from a string in memory; name is used in messages in place of a file name. */
gp_status gp_case_parse(const char *text, const char *name, int n_set, const char *const *set,
                        gp_case *c, gp_error *err);

GP_END_DECLS

#endif
