/* Seed corpus of the fuzzers (scripts/fuzz.sh): small result files for fuzz_h5 and
 * case inputs for fuzz_case.
 *
 *   make_seeds H5DIR CASEDIR EXAMPLE.ini...
 *
 * H5DIR gets valid results written by gp_result_write_h5 in every shape the layout has
 * (docs/FORMAT.md): path integration with native points, Monte Carlo with standard
 * errors, no frames, a case text long enough to be stored as a dataset, one display bin;
 * and a few recipes for the layout mode of fuzz_h5.c (bytes that do not start with the
 * HDF5 signature).
 * CASEDIR gets each example as it is, the same with NUL-separated --set overrides (the
 * input layout of fuzz_case.c), and its canonical text; and cases for the sections no
 * example has: [fit] and [physical] of the smooth and the rattle model. Values are arbitrary but
 * spread over magnitudes; nothing here is a reference result. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case_file.h"
#include "gearpi/h5.h"
#include "gearpi/result.h"

/* A linear congruential sequence in [-0.5, 0.5), scaled by 10^(-3..3). */
static double next(uint64_t *s) {
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    double u = (double)(*s >> 11) / 9007199254740992.0 - 0.5;
    static const double scale[7] = {1e-3, 1e-2, 1e-1, 1, 10, 100, 1000};
    return u * scale[(*s >> 5) % 7];
}

static void fill(double *p, size_t n, uint64_t *s) {
    for (size_t i = 0; p && i < n; i++)
        p[i] = next(s);
}

typedef struct {
    const char *name;
    int nx, nv, frames, native, se, history;
    size_t case_len;
} shape;

static int write_result(const char *dir, const shape *sh) {
    gp_display d = {sh->nx, sh->nv, -1.8, 3.2, -1.5, 1.5};
    gp_result r;
    gp_error err;
    if (gp_result_alloc(&r, &d, sh->frames, sh->native, sh->se, &err) != GP_OK)
        goto fail;
    uint64_t s = 0x9e3779b97f4a7c15ULL ^ (uint64_t)sh->nx;
    strcpy(r.method, sh->se ? "mc" : "pi");
    strcpy(r.scheme, sh->se ? "euler-maruyama" : "spline");
    strcpy(r.noise_given, "D");
    r.noise_given_value = r.D = 0.0036;
    r.period = 7.391982714328925;
    r.dt = r.period / 12;
    r.samples = sh->se ? 1000 : 0;
    r.seed = 1;
    strcpy(r.version, "0.1.0");
    fill(r.native_x, (size_t)sh->native, &s);
    fill(r.native_v, (size_t)sh->native, &s);
    fill(r.native_w, (size_t)sh->native, &s);
    for (int i = 0; i < r.n_frames; i++) {
        gp_frame *f = &r.frames[i];
        size_t nj = (size_t)sh->nx * (size_t)sh->nv;
        f->t = r.period * (i + 1);
        f->mass = 1 - 1e-3 * i;
        fill(f->mean, 2, &s);
        fill(f->cov, 3, &s);
        fill(f->region, GP_N_REGIONS, &s);
        fill(f->joint, nj, &s);
        fill(f->marginal_x, (size_t)sh->nx, &s);
        fill(f->marginal_v, (size_t)sh->nv, &s);
        fill(f->native, (size_t)sh->native, &s);
        fill(f->joint_se, nj, &s);
        fill(f->marginal_x_se, (size_t)sh->nx, &s);
        fill(f->marginal_v_se, (size_t)sh->nv, &s);
    }
    for (int k = 0; k < sh->history; k++)
        if (gp_result_push_history(&r, k * r.dt, 1 - 1e-5 * k, &err) != GP_OK)
            goto fail;
    if (sh->case_len) {
        r.case_text = malloc(sh->case_len + 1);
        if (!r.case_text)
            goto fail;
        for (size_t i = 0; i < sh->case_len; i++)
            r.case_text[i] = i % 40 == 39 ? '\n' : (char)('a' + i % 26);
        r.case_text[sh->case_len] = '\0';
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.h5", dir, sh->name);
    if (gp_result_write_h5(&r, path, &err) != GP_OK)
        goto fail;
    gp_result_free(&r);
    return 0;
fail:
    fprintf(stderr, "make_seeds: %s: %s\n", sh->name, err.message);
    gp_result_free(&r);
    return 1;
}

/* Recipes for fuzz_h5's layout mode: byte strings from the same sequence. */
static int write_recipes(const char *dir) {
    uint64_t s = 7;
    for (int k = 0; k < 8; k++) {
        unsigned char b[512];
        size_t n = 64 + 56 * (size_t)k;
        for (size_t i = 0; i < n; i++) {
            s = s * 6364136223846793005ULL + 1442695040888963407ULL;
            b[i] = (unsigned char)(s >> 56);
        }
        b[0] = (unsigned char)k; /* never the 0x89 of the HDF5 signature */
        char path[1024];
        snprintf(path, sizeof path, "%s/recipe-%d", dir, k);
        FILE *f = fopen(path, "wb");
        if (!f || fwrite(b, 1, n, f) != n || fclose(f) != 0) {
            fprintf(stderr, "make_seeds: cannot write %s\n", path);
            return 1;
        }
    }
    return 0;
}

static char *slurp(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16;
    char *s = malloc(cap + 1);
    *n = s ? fread(s, 1, cap, f) : 0;
    fclose(f);
    if (s)
        s[*n] = '\0';
    return s;
}

static int write_bytes(const char *dir, const char *base, const char *suffix, const char *p,
                       size_t n) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s%s", dir, base, suffix);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(p, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "make_seeds: cannot write %s\n", path);
        return 1;
    }
    return 0;
}

static int write_case(const char *dir, const char *example) {
    size_t n;
    char *text = slurp(example, &n);
    if (!text) {
        fprintf(stderr, "make_seeds: cannot read %s\n", example);
        return 1;
    }
    const char *b = strrchr(example, '/');
    b = b ? b + 1 : example;
    int rc = write_bytes(dir, b, "", text, n);
    /* with overrides: case, NUL, override, NUL, override */
    static const char sets[] = "\0time.output=T, 2T/3\0mc.seed=18446744073709551615"
                               "\0grid.points=3\0noise.D=";
    size_t m = n + sizeof sets - 1;
    char *with = malloc(m);
    if (with) {
        memcpy(with, text, n);
        memcpy(with + n, sets, sizeof sets - 1);
        rc |= write_bytes(dir, b, ".set", with, m);
        free(with);
    }
    gp_case c;
    gp_error err;
    if (gp_case_parse(text, b, 0, NULL, &c, &err) == GP_OK) {
        rc |= write_bytes(dir, b, ".canonical", c.text, strlen(c.text));
        gp_case_free(&c);
    } else {
        fprintf(stderr, "make_seeds: %s: %s\n", example, err.message);
        rc = 1;
    }
    free(text);
    return rc;
}

/* Sections the examples do not have (values as in tests/test_case.c, test_physical.c). */
static const char *const extra_cases[][2] = {
    {"smooth-fit.ini",
     "[model]\ntype = smooth\nzeta = 0.05\neps = 0.065\nomega = 1.1\nf0 = 0.15\nf1 = 0.1\n"
     "[fit]\nlo = -1.7\nhi = 0.9\ncontact = -0.9\npoints = 50\n"
     "[noise]\nD = 0.0036\n[initial]\nmean = -0.9, 0\nvar = 0.02, 0.02\n"
     "[grid]\nx = -1.8, 0.29, 32\nv = -1.2, 1.4, 35\n[time]\ndt = T/4\nend = 26T\n"},
    {"smooth-physical.ini",
     "[model]\ntype = smooth\neps = 0.065\na0 = 0.9\na1 = 1.1\na3 = -0.2\n"
     "[physical]\nJ1 = 1\nJ2 = 4\nr1 = 1\nr2 = 2\nk0 = 2\nc = 0.2\nb = 0.5\nT1 = 1\n"
     "T2 = 2\nwm = 3\nF1 = 0.25\n"
     "[noise]\nD = 0.001\n[initial]\nmean = 0, 0\nvar = 0.01, 0.01\n"
     "[grid]\nx = -2, 2, 10\nv = -2, 2, 10\n[time]\ndt = T/10\nend = 2T\n"},
    {"rattle-physical.ini",
     "[model]\ntype = rattle\nrestitution = 0.8\n"
     "[physical]\nI1 = 2\nd1 = 0.4\nT1 = 1\nr1 = 0.5\nb = 0.25\na = 0.1\nw = 2\n"
     "[noise]\nS0 = 0.001\n[initial]\nmean = 0, 0\nvar = 0.01, 0.01\n"
     "[grid]\nx = -1, 1, 20\nv = -2, 2, 20\n[time]\ndt = T/100\nend = 30T\n"
     "output = 10T, 20T,\n   30T\n[pi]\nscheme = degenerate\n"},
};

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: make_seeds H5DIR CASEDIR EXAMPLE.ini...\n");
        return 2;
    }
    static const shape shapes[] = {
        {"pi-native", 6, 4, 2, 9, 0, 5, 200},
        {"mc-se", 5, 3, 3, 0, 1, 3, 120},
        {"no-frames", 2, 2, 0, 0, 0, 0, 0},
        {"long-case", 3, 2, 1, 0, 0, 1, 40000},
        {"one-bin", 1, 1, 1, 1, 0, 2, 10},
        {"compressed", 70, 60, 1, 0, 0, 0, 30},
    };
    int rc = 0;
    for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++)
        rc |= write_result(argv[1], &shapes[i]);
    rc |= write_recipes(argv[1]);
    for (size_t i = 0; i < sizeof extra_cases / sizeof extra_cases[0]; i++) {
        gp_case c;
        gp_error err;
        if (gp_case_parse(extra_cases[i][1], extra_cases[i][0], 0, NULL, &c, &err) != GP_OK) {
            fprintf(stderr, "make_seeds: %s: %s\n", extra_cases[i][0], err.message);
            rc = 1;
            continue;
        }
        gp_case_free(&c);
        rc |= write_bytes(argv[2], extra_cases[i][0], "", extra_cases[i][1],
                          strlen(extra_cases[i][1]));
    }
    for (int i = 3; i < argc; i++)
        rc |= write_case(argv[2], argv[i]);
    return rc;
}
