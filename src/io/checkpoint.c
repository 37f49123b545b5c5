/* Checkpoints (checkpoint.h): the case fingerprint, the refusal of a checkpoint of another
 * kind, version or case, and freeing. The fingerprint is FNV-1a with 64 bits (Fowler, Noll,
 * Vo; offset basis 14695981039346656037, prime 1099511628211): a check against mistakes,
 * not against forgery; the whole text is compared as well. */
#include <stdlib.h>
#include <string.h>

#include "io/checkpoint_impl.h"

unsigned long long gp_checkpoint_hash(const char *text) {
    unsigned long long h = 14695981039346656037ULL;
    for (const unsigned char *p = (const unsigned char *)(text ? text : ""); *p; p++) {
        h ^= *p;
        h *= 1099511628211ULL;
    }
    return h;
}

void gp_checkpoint_frame_put(const gp_frame *f, double *row) {
    const double v[GP_CHECKPOINT_FRAME_SCALARS] = {f->t,      f->mass,   f->mean[0], f->mean[1],
                                                   f->cov[0], f->cov[1], f->cov[2],  f->region[0],
                                                   f->region[1], f->region[2]};
    memcpy(row, v, sizeof v);
}

void gp_checkpoint_frame_get(const double *row, gp_frame *f) {
    f->t = row[0], f->mass = row[1];
    f->mean[0] = row[2], f->mean[1] = row[3];
    f->cov[0] = row[4], f->cov[1] = row[5], f->cov[2] = row[6];
    f->region[0] = row[7], f->region[1] = row[8], f->region[2] = row[9];
}

void gp_checkpoint_free(gp_checkpoint *ck) {
    if (!ck)
        return;
    free(ck->case_text);
    free(ck->pi.density);
    gp_result_free(&ck->pi.result);
    free(ck->mc.next_block);
    free(ck->mc.hist);
    free(ck->mc.sums);
    free(ck->mc.tally_sums);
    free(ck->mc.tally_counts);
    memset(ck, 0, sizeof *ck);
}

/* Copy line `line` (1-based) of text into buf (at most n - 1 characters, "" past the end). */
static void line_of(const char *text, int line, char *buf, size_t n) {
    const char *p = text;
    for (int i = 1; i < line && p; i++) {
        p = strchr(p, '\n');
        if (p)
            p++;
    }
    size_t len = p ? strcspn(p, "\n") : 0;
    if (len >= n)
        len = n - 1;
    memcpy(buf, p ? p : "", len);
    buf[len] = '\0';
}

/* First line (1-based) where a and b differ, preferring a key line to a comment line
 * (';', a value derived from a key, e.g. D from S0). */
static int first_difference(const char *a, const char *b) {
    int line = 1, comment = 0;
    while (*a || *b) {
        size_t la = strcspn(a, "\n"), lb = strcspn(b, "\n");
        if (la != lb || memcmp(a, b, la)) {
            if (!(a[0] == ';' && b[0] == ';'))
                return line;
            if (!comment)
                comment = line;
        }
        a += la + (a[la] == '\n');
        b += lb + (b[lb] == '\n');
        line++;
    }
    return comment ? comment : line;
}

static const char *kind_name(const char *kind) {
    return !strcmp(kind, "pi") ? "path integration (gearpi pi)"
                               : !strcmp(kind, "mc") ? "Monte Carlo (gearpi mc)" : "unknown";
}

gp_status gp_checkpoint_check(const gp_checkpoint *ck, const char *path, const char *kind,
                              const char *version, const char *case_text, gp_error *err) {
    if (strcmp(ck->kind, kind))
        return gp_error_set(err, GP_ERR_INVALID,
                            "checkpoint '%s' is of a %s run, not of %s", path,
                            kind_name(ck->kind), kind_name(kind));
    if (strcmp(ck->version, version))
        return gp_error_set(err, GP_ERR_INVALID,
                            "checkpoint '%s' was written by gearpi %s, this is gearpi %s: a "
                            "checkpoint continues only with the version that wrote it (start the "
                            "run again, or finish it with gearpi %s)",
                            path, ck->version, version, ck->version);
    const char *mine = case_text ? case_text : "", *theirs = ck->case_text ? ck->case_text : "";
    unsigned long long hm = gp_checkpoint_hash(mine), ht = gp_checkpoint_hash(theirs);
    if (hm != ht || strcmp(mine, theirs)) {
        int line = first_difference(theirs, mine);
        char a[96], b[96];
        line_of(theirs, line, a, sizeof a);
        line_of(mine, line, b, sizeof b);
        return gp_error_set(err, GP_ERR_INVALID,
                            "checkpoint '%s' is of another case (case hash %016llx, this case "
                            "%016llx): the canonical case texts differ first at line %d, '%s' "
                            "there and '%s' here; resume with the case file and --set options of "
                            "the run that wrote it",
                            path, ht, hm, line, a, b);
    }
    return GP_OK;
}
