/* Private to the case reader (src/io/case_*.c): the raw entries of a case file and its
 * overrides, collected before interpretation, and the canonical text writer. */
#ifndef GEARPI_IO_CASE_IMPL_H
#define GEARPI_IO_CASE_IMPL_H

#include <stddef.h>

#include "gearpi/case_file.h"

/* One "key = value" of the file (set < 0) or of the override set[k] (set = k). */
typedef struct gp_case_entry {
    char *section; /* lower case */
    char *key;     /* lower case */
    char *spelled; /* the key as the user wrote it */
    char *value;   /* trimmed */
    int line;      /* 1-based line in the file; 0 for an override */
    int set;       /* index of the override, or -1 */
    int used;      /* touched by the interpretation */
} gp_case_entry;

typedef struct gp_case_entries {
    gp_case_entry *e;
    int n, cap;
    const char *file;          /* name used in messages */
    const char *const *set;    /* the override strings */
} gp_case_entries;

/* Parse INI text with libinih into entries (keys lower-cased, duplicates rejected).
 * Errors name file:line. */
gp_status gp_case_collect(const char *text, gp_case_entries *es, gp_error *err);

/* Apply the overrides "section.key=value" (replace or add; an empty value removes the key;
 * noise.D and noise.S0 exclude each other). */
gp_status gp_case_apply_sets(gp_case_entries *es, int n_set, const char *const *set,
                             gp_error *err);

/* Where an entry comes from, for messages: "file:line" or "--set 'text'". */
void gp_case_where(const gp_case_entries *es, const gp_case_entry *e, char *buf, size_t n);

void gp_case_entries_free(gp_case_entries *es);

/* The canonical text of c: comment lines (may be NULL, each ending in '\n') followed by
 * every section and key with its effective value, sorted. *out is malloc'ed. */
gp_status gp_case_format(const gp_case *c, const char *comments, char **out, gp_error *err);

#endif
