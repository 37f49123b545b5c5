/* Private to the case reader (src/io/case_*.c): the interpretation context, its messages
 * ("where: section.key: message") and the reading of one key by its row of the key table
 * (gp_case_keys, case.h). */
#ifndef GEARPI_IO_CASE_READER_H
#define GEARPI_IO_CASE_READER_H

#include "io/case_impl.h"

typedef struct gp_case_reader {
    gp_case_entries es;
    gp_error *err;
    gp_model_type type;
    int physical; /* a [physical] section is present */
} gp_case_reader;

/* "where: section.key: message" (GP_ERR_CASE). */
gp_status gp_case_bad(gp_case_reader *r, const gp_case_entry *e, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* "file: section.key: missing (why)" (GP_ERR_CASE). */
gp_status gp_case_missing(gp_case_reader *r, const char *section, const char *key,
                          const char *why);

/* The entry of section.key (case-insensitive), marked used; NULL if absent. */
gp_case_entry *gp_case_find(gp_case_reader *r, const char *section, const char *key);

/* Plain values of an entry: a finite number, a whole number in [lo, hi], a time. */
gp_status gp_case_value_number(gp_case_reader *r, const gp_case_entry *e, const char *text,
                               double *x);
gp_status gp_case_value_int(gp_case_reader *r, const gp_case_entry *e, const char *text,
                            long lo, long hi, long *out);
gp_status gp_case_value_time(gp_case_reader *r, const gp_case_entry *e, const char *text,
                             double period, double *t);

/* Split a comma list into at most max items (copies into buf); the count, or -1 if there
 * are more than max. */
int gp_case_split_list(const char *value, char *buf, size_t bufsize, char **items, int max);

/* Read key k into its field of c by its type and check its range: absent, the default
 * def (a required key: "missing (why)", why NULL: the row's range text). period is T for
 * times. */
gp_status gp_case_read_key(gp_case_reader *r, const gp_case_key *k, gp_case *c,
                           double period, double def, const char *why);

/* Every key of section that applies to the model type and has no hand-written reader,
 * with its row's default. */
gp_status gp_case_read_plain(gp_case_reader *r, const char *section, gp_case *c,
                             double period);

#endif
