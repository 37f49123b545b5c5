/* Tests of the case reader (MODELS.md §7): time parsing, defaults, case-insensitive keys,
 * --set overrides, S0 -> D = 2 pi S0, [fit] and [physical], the canonical text (read back
 * it gives the same case), and one test per class of bad input: status GP_ERR_CASE and a
 * message that names the file and line (or the override) and the key. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearpi/case_file.h"
#include "gearpi/fit.h"
#include "gearpi/physical.h"
#include "gearpi/pi.h"
#include "testutil.h"

#define TWO_PI 6.283185307179586476925286766559

static const char *smooth_case =
    "; a smooth case\n"
    "[model]\n"
    "type = smooth\n"
    "zeta = 0.05\n"
    "eps = 0.065\n"
    "omega = 1.1\n"
    "f0 = 0.15\n"
    "f1 = 0.1\n"
    "a0 = 0.9076\n"
    "a1 = 1.096\n"
    "a3 = -0.2035\n"
    "[noise]\n"
    "D = 0.0036\n"
    "[initial]\n"
    "mean = -0.9, 0\n"
    "var = 0.02, 0.02\n"
    "[grid]\n"
    "x = -1.8, 0.29, 32\n"
    "v = -1.2, 1.4, 35\n"
    "[time]\n"
    "dt = T/4\n"
    "end = 26T\n"
    "output = 0, 5T, 25.25T, 26T\n"
    "[pi]\n"
    "scheme = closure\n";

static const char *piecewise_case =
    "[model]\n"
    "type = piecewise\n"
    "alpha = 0.1\n"
    "f0 = 0.4\n"
    "f1 = 0.1\n"
    "omega = 0.85\n"
    "kappa1 = 1.2\n"
    "kappa2 = 0.8\n"
    "[noise]\n"
    "S0 = 0.0009\n"
    "[initial]\n"
    "mean = 1.1, 0\n"
    "var = 0.04, 0.04\n"
    "[grid]\n"
    "x = -1.8, 3.2, 50\n"
    "v = -1.8, 1.8, 36\n"
    "[time]\n"
    "dt = T/12\n"
    "end = 40T\n";

static const char *rattle_case =
    "[model]\n"
    "type = rattle\n"
    "alpha = 0.05\n"
    "f0 = 0.1\n"
    "f1 = 0.3\n"
    "restitution = 0.9\n"
    "[noise]\n"
    "D = 0.005\n"
    "[initial]\n"
    "mean = 0, 0.5\n"
    "var = 0.01, 0.01\n"
    "[grid]\n"
    "x = -1, 1, 40\n"
    "v = -1.5, 1.5, 60\n"
    "[time]\n"
    "dt = T/100\n"
    "end = 40T\n"
    "output = 30T, 40T\n";

/* Copy base into buf with the line that starts with `key` (followed by blanks or '=')
 * in section `section` replaced by `line` (or removed if line is NULL, or appended to the
 * section if the key is absent). Returns the 1-based line number of the new line, counted
 * here by scanning for newlines. */
static int edit(char *buf, size_t n, const char *base, const char *section, const char *key,
                const char *line) {
    char head[64];
    snprintf(head, sizeof head, "[%s]", section);
    const char *sec = strstr(base, head);
    if (!sec) { /* new section at the end: the new line follows the header */
        snprintf(buf, n, "%s%s\n%s\n", base, head, line ? line : "");
        int l = 2;
        for (const char *p = base; *p; p++)
            l += *p == '\n';
        return l;
    }
    const char *end = strstr(sec + 1, "\n[");
    if (!end)
        end = sec + strlen(sec);
    const char *at = NULL;
    size_t kl = strlen(key);
    for (const char *p = strchr(sec, '\n') + 1; p && p < end; p = strchr(p, '\n') + 1) {
        if (!strncmp(p, key, kl) && (p[kl] == ' ' || p[kl] == '=')) {
            at = p;
            break;
        }
        if (!strchr(p, '\n'))
            break;
    }
    const char *after;
    if (at) {
        after = strchr(at, '\n') + 1;
    } else { /* append at the end of the section */
        at = end[0] ? end + 1 : end;
        after = at;
    }
    int lineno = 1;
    for (const char *p = base; p < at; p++)
        lineno += *p == '\n';
    snprintf(buf, n, "%.*s%s%s%s", (int)(at - base), base, line ? line : "", line ? "\n" : "",
             after);
    return lineno;
}

static int contains(const char *s, const char *part) { return strstr(s, part) != NULL; }

/* Parse text expecting failure; the message must contain every part given. */
static void expect_error(const char *what, const char *text, int n_set, const char *const *set,
                         const char *part1, const char *part2) {
    gp_case c;
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_case_parse(text, "t.ini", n_set, set, &c, &err);
    CHECK(st == GP_ERR_CASE);
    CHECK(c.text == NULL);
    int ok = st == GP_ERR_CASE && (!part1 || contains(err.message, part1)) &&
             (!part2 || contains(err.message, part2));
    CHECK(ok);
    if (!ok)
        fprintf(stderr, "  %s: status %d, message '%s' (expected '%s' and '%s')\n", what, st,
                err.message, part1 ? part1 : "", part2 ? part2 : "");
    if (st == GP_OK)
        gp_case_free(&c);
}

/* Replace the line of section.key in base by `line` (one or more lines): the message must
 * name t.ini:L: with L the new line's number plus offset, and the key `name`. */
static void expect_bad_at(const char *what, const char *base, const char *section,
                          const char *key, const char *line, int offset, const char *name) {
    char buf[8192], where[64];
    int l = edit(buf, sizeof buf, base, section, key, line);
    snprintf(where, sizeof where, "t.ini:%d: %s", l + offset, name);
    expect_error(what, buf, 0, NULL, where, NULL);
}

/* A bad value of one key in base: the message names t.ini:LINE: section.key. */
static void expect_bad_line(const char *what, const char *base, const char *section,
                            const char *key, const char *line) {
    char name[64];
    snprintf(name, sizeof name, "%s.%s", section, key);
    expect_bad_at(what, base, section, key, line, 0, name);
}

static gp_status parse(const char *text, int n_set, const char *const *set, gp_case *c) {
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_case_parse(text, "t.ini", n_set, set, c, &err);
    if (st != GP_OK)
        fprintf(stderr, "  unexpected error: %s\n", err.message);
    return st;
}

static void test_parse_time(void) {
    double T = TWO_PI / 1.1, t = -1;
    gp_error err;
    struct { const char *text; double want; } ok[] = {
        {"0.5", 0.5},        {"T", T},           {"T/12", T / 12},     {"25.25T", 25.25 * T},
        {"3T/4", 3 * T / 4}, {" 40 T ", 40 * T}, {"2*T", 2 * T},       {"-T/4", -T / 4},
        {"1e-3", 1e-3},      {"T / 4", T / 4},   {"0", 0},             {"-2.5", -2.5},
        {"39.25t", 39.25 * T}, {"1/4", 0.25}};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        gp_status st = gp_parse_time(ok[i].text, T, &t, &err);
        CHECK(st == GP_OK);
        /* the value is one multiplication and one division away from exact */
        CHECK_CLOSE(t, ok[i].want, 4e-16 * fabs(ok[i].want));
    }
    const char *bad[] = {"", "abc", "T/", "T/0", "TT", "3T4", "nan", "inf", "-inf T", "1e400",
                         "T/x", "5T 3", "1,5", "2e"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        gp_error_clear(&err);
        gp_status st = gp_parse_time(bad[i], T, &t, &err);
        CHECK(st == GP_ERR_INVALID);
        CHECK(err.message[0] != '\0');
        if (st == GP_OK)
            fprintf(stderr, "  '%s' parsed as %g\n", bad[i], t);
    }
    /* a multiple of T needs a period */
    CHECK(gp_parse_time("T/2", NAN, &t, &err) == GP_ERR_INVALID);
    CHECK(gp_parse_time("0.25", NAN, &t, &err) == GP_OK && t == 0.25);
}

static void test_scheme_names(void) {
    /* the registry: every entry found by its own name, case-insensitively; the default first */
    CHECK(gp_pi_scheme_count() >= 4);
    for (int i = 0; i < gp_pi_scheme_count(); i++) {
        const gp_pi_scheme_info *s = gp_pi_scheme_at(i);
        CHECK(s != NULL && s->name != NULL && s->summary != NULL && s->models != 0);
        CHECK(gp_pi_scheme_find(s->name) == s);
    }
    CHECK(strcmp(gp_pi_scheme_at(0)->name, "spline") == 0);
    CHECK(gp_pi_scheme_find("Closed-Form") == gp_pi_scheme_find("closed-form"));
    CHECK(gp_pi_scheme_find("splines") == NULL && gp_pi_scheme_find(NULL) == NULL);
    CHECK(gp_pi_scheme_at(gp_pi_scheme_count()) == NULL && gp_pi_scheme_at(-1) == NULL);
    char names[256];
    CHECK(strcmp(gp_pi_scheme_names(names, sizeof names, ", "),
                 "spline, closed-form, closure, degenerate, split") == 0);
    CHECK(strcmp(gp_pi_scheme_names(names, 9, " "), "spline c") == 0); /* truncated */
}

static void test_values_and_defaults(void) {
    gp_case c;
    CHECK(parse(smooth_case, 0, NULL, &c) == GP_OK);
    double T = TWO_PI / 1.1;
    CHECK(c.model.type == GP_MODEL_SMOOTH);
    CHECK(c.model.zeta == 0.05 && c.model.eps == 0.065 && c.model.omega == 1.1);
    CHECK(c.model.f0 == 0.15 && c.model.f1 == 0.1);
    CHECK(c.model.a0 == 0.9076 && c.model.a1 == 1.096 && c.model.a3 == -0.2035);
    CHECK(c.noise.given == GP_NOISE_GIVEN_D && c.noise.given_value == 0.0036 &&
          c.noise.D == 0.0036);
    CHECK(c.initial.mean_x == -0.9 && c.initial.mean_v == 0);
    CHECK(c.initial.var_x == 0.02 && c.initial.var_v == 0.02);
    CHECK(c.grid.x.lo == -1.8 && c.grid.x.hi == 0.29 && c.grid.x.cells == 32);
    CHECK(c.grid.v.lo == -1.2 && c.grid.v.hi == 1.4 && c.grid.v.cells == 35);
    CHECK_CLOSE(c.time.dt, T / 4, 1e-15);
    CHECK_CLOSE(c.time.end, 26 * T, 1e-13);
    CHECK(c.time.n_output == 4);
    CHECK(c.time.output[0] == 0);
    CHECK_CLOSE(c.time.output[2], 25.25 * T, 1e-13);
    CHECK(strcmp(c.pi.scheme, "closure") == 0);
    /* defaults */
    CHECK(c.grid.points == 2);
    CHECK(c.time.start == 0);
    CHECK(c.pi.normalize == 1); /* on for the source schemes */
    CHECK(c.pi.renormalize == 0);
    CHECK(c.pi.truncation == 6);
    CHECK(c.mc.samples == 1000000 && c.mc.seed == 1);
    CHECK_CLOSE(c.mc.dt, T / 1000, 1e-17);
    CHECK(c.basin.nx == 100 && c.basin.nv == 72 && c.basin.max_periods == 300);
    CHECK(c.basin.tol == 1e-6);
    CHECK(c.display.nx == 64 && c.display.nv == 70);
    CHECK(c.fit.given == 0);
    CHECK(!strcmp(c.name, "t"));
    CHECK(c.text != NULL);
    gp_case_free(&c);

    /* piecewise: duty 0.5, spline with normalize off, S0 -> D = 2 pi S0, output = end */
    CHECK(parse(piecewise_case, 0, NULL, &c) == GP_OK);
    CHECK(c.model.duty == 0.5);
    CHECK(strcmp(c.pi.scheme, "spline") == 0 && c.pi.normalize == 0);
    CHECK(c.noise.given == GP_NOISE_GIVEN_S0 && c.noise.given_value == 0.0009);
    CHECK_CLOSE(c.noise.D, TWO_PI * 0.0009, 1e-18);
    CHECK(c.time.n_output == 1 && c.time.output[0] == c.time.end);
    CHECK_CLOSE(c.time.end, 40 * TWO_PI / 0.85, 1e-12);
    gp_case_free(&c);

    /* rattle: omega = 1, T = 2 pi */
    CHECK(parse(rattle_case, 0, NULL, &c) == GP_OK);
    CHECK(c.model.omega == 1 && c.model.restitution == 0.9);
    CHECK_CLOSE(c.time.dt, TWO_PI / 100, 1e-16);
    CHECK_CLOSE(c.time.output[0], 188.49555921538757, 1e-12); /* 30T, MODELS.md §2.3: 188.496 */
    gp_case_free(&c);

    /* every default can be set */
    const char *set[] = {"grid.points=3", "model.duty=0.25", "model.kappa1=1.6",
                         "model.kappa2=0.8", "mc.samples=2e5", "mc.dt=T/500", "mc.seed=18446744073709551615",
                         "basin.nx=10", "basin.nv=12", "basin.max_periods=50", "basin.tol=1e-8",
                         "time.start=T", "time.output=T, 2T, 40T", "pi.normalize=on",
                         "pi.renormalize=yes", "pi.truncation=4.5", "display.nx=7",
                         "display.nv=9", "pi.scheme=closed-form"};
    int n = (int)(sizeof set / sizeof set[0]);
    CHECK(parse(piecewise_case, n, set, &c) == GP_OK);
    double Tp = TWO_PI / 0.85;
    CHECK(c.grid.points == 3 && c.model.duty == 0.25 && c.mc.samples == 200000);
    CHECK_CLOSE(c.mc.dt, Tp / 500, 1e-16);
    CHECK(c.mc.seed == 18446744073709551615ULL);
    CHECK(c.basin.nx == 10 && c.basin.nv == 12 && c.basin.max_periods == 50);
    CHECK(c.basin.tol == 1e-8);
    CHECK_CLOSE(c.time.start, Tp, 1e-14);
    CHECK(c.time.n_output == 3 && c.time.output[0] == c.time.start);
    CHECK(c.pi.normalize == 1 && c.pi.renormalize == 1 && c.pi.truncation == 4.5);
    CHECK(c.display.nx == 7 && c.display.nv == 9);
    CHECK(strcmp(c.pi.scheme, "closed-form") == 0);
    gp_case_free(&c);

    /* normalize may be switched off for a source scheme */
    const char *off[] = {"pi.normalize=off"};
    CHECK(parse(smooth_case, 1, off, &c) == GP_OK);
    CHECK(c.pi.normalize == 0);
    gp_case_free(&c);

    /* output times are sorted */
    const char *unsorted[] = {"time.output=26T, 0, 5T"};
    CHECK(parse(smooth_case, 1, unsorted, &c) == GP_OK);
    CHECK(c.time.n_output == 3 && c.time.output[0] == 0 && c.time.output[1] < c.time.output[2]);
    gp_case_free(&c);
}

static void test_case_insensitive(void) {
    char buf[8192], buf2[8192];
    edit(buf, sizeof buf, smooth_case, "model", "omega", "Omega = 1.3");
    edit(buf2, sizeof buf2, buf, "model", "zeta", "ZETA = 0.07");
    /* section names too */
    char *p = strstr(buf2, "[noise]");
    memcpy(p, "[NOISE]", 7);
    gp_case c;
    CHECK(parse(buf2, 0, NULL, &c) == GP_OK);
    CHECK(c.model.omega == 1.3 && c.model.zeta == 0.07 && c.noise.D == 0.0036);
    gp_case_free(&c);
    /* an override in another spelling replaces the key, it does not duplicate it */
    const char *set[] = {"MODEL.omega=1.2", "Noise.d = 0.01"};
    CHECK(parse(buf2, 2, set, &c) == GP_OK);
    CHECK(c.model.omega == 1.2 && c.noise.D == 0.01);
    gp_case_free(&c);
    /* the same key twice in another spelling is a duplicate */
    edit(buf2, sizeof buf2, buf, "model", "zeta", "zeta = 0.05\nZeta = 0.06");
    expect_error("duplicate", buf2, 0, NULL, "model.Zeta", "given twice");
}

static void test_overrides(void) {
    gp_case c;
    /* replace a value, add a key the file lacks */
    const char *set1[] = {"model.zeta=0.2", "grid.points=4", "time.end = 30T",
                          "time.output=30T"};
    CHECK(parse(smooth_case, 4, set1, &c) == GP_OK);
    CHECK(c.model.zeta == 0.2 && c.grid.points == 4);
    CHECK_CLOSE(c.time.end, 30 * TWO_PI / 1.1, 1e-13);
    CHECK(c.display.nx == 32 * 4); /* the display default follows the overridden points */
    gp_case_free(&c);
    /* the later of two overrides of one key wins */
    const char *set2[] = {"model.zeta=0.2", "model.zeta=0.3"};
    CHECK(parse(smooth_case, 2, set2, &c) == GP_OK);
    CHECK(c.model.zeta == 0.3);
    gp_case_free(&c);
    /* noise.S0 replaces the file's D, and noise.D replaces a file's S0 */
    const char *set3[] = {"noise.S0=0.001"};
    CHECK(parse(smooth_case, 1, set3, &c) == GP_OK);
    CHECK(c.noise.given == GP_NOISE_GIVEN_S0 && c.noise.given_value == 0.001);
    CHECK_CLOSE(c.noise.D, 0.001 * TWO_PI, 1e-18);
    gp_case_free(&c);
    const char *set4[] = {"noise.D=0.002"};
    CHECK(parse(piecewise_case, 1, set4, &c) == GP_OK);
    CHECK(c.noise.given == GP_NOISE_GIVEN_D && c.noise.D == 0.002);
    gp_case_free(&c);
    /* an empty value removes the key: a required key is then missing */
    const char *set5[] = {"model.zeta="};
    expect_error("removed", smooth_case, 1, set5, "model.zeta", "missing");
    /* an override error names the override */
    const char *set6[] = {"model.zeta=abc"};
    expect_error("override", smooth_case, 1, set6, "--set 'model.zeta=abc'", "not a number");
    const char *set7[] = {"model.zeta"};
    expect_error("no =", smooth_case, 1, set7, "--set 'model.zeta'", "section.key=value");
    const char *set8[] = {"zeta=1"};
    expect_error("no section", smooth_case, 1, set8, "--set 'zeta=1'", "section.key=value");
    const char *set9[] = {"model.zetta=1"};
    expect_error("unknown key", smooth_case, 1, set9, "--set 'model.zetta=1'", "unknown key");
    const char *set10[] = {"noise.D=-1"};
    expect_error("bad noise", piecewise_case, 1, set10, "--set 'noise.D=-1'", "noise.D");
    /* the file's line stays in messages for keys not overridden */
    char buf[8192];
    int l = edit(buf, sizeof buf, smooth_case, "model", "eps", "eps = 1.5");
    char where[32];
    snprintf(where, sizeof where, "t.ini:%d:", l);
    expect_error("eps", buf, 1, set1, where, "model.eps");
}

/* One test per class of bad input (docs/CASEFILE.md, "Errors"). */
static void test_bad_input(void) {
    char buf[8192];
    /* unknown section and key */
    int l = edit(buf, sizeof buf, smooth_case, "model", "f1", "f1 = 0.1\n[modle]\nzeta = 1");
    char where[32];
    snprintf(where, sizeof where, "t.ini:%d:", l + 2);
    expect_error("unknown section", buf, 0, NULL, where, "[modle]");
    expect_bad_at("unknown key", smooth_case, "model", "f1", "f3 = 0.1", 0, "model.f3: unknown key");
    /* missing required keys: the message names the file and the key */
    edit(buf, sizeof buf, smooth_case, "model", "zeta", NULL);
    expect_error("missing zeta", buf, 0, NULL, "t.ini", "model.zeta: missing");
    edit(buf, sizeof buf, smooth_case, "model", "type", NULL);
    expect_error("missing type", buf, 0, NULL, "t.ini", "model.type: missing");
    edit(buf, sizeof buf, smooth_case, "noise", "D", NULL);
    expect_error("missing noise", buf, 0, NULL, "t.ini", "noise.D: missing");
    edit(buf, sizeof buf, piecewise_case, "time", "dt", NULL);
    expect_error("missing dt", buf, 0, NULL, "t.ini", "time.dt: missing");
    edit(buf, sizeof buf, rattle_case, "grid", "v", NULL);
    expect_error("missing v", buf, 0, NULL, "t.ini", "grid.v: missing");
    edit(buf, sizeof buf, rattle_case, "initial", "var", NULL);
    expect_error("missing var", buf, 0, NULL, "t.ini", "initial.var: missing");
    edit(buf, sizeof buf, smooth_case, "model", "a1", NULL);
    expect_error("missing a1", buf, 0, NULL, "t.ini", "model.a1: missing");
    /* not a number, NaN, Inf */
    expect_bad_line("not a number", smooth_case, "model", "zeta", "zeta = 0.05x");
    expect_bad_line("not a number", smooth_case, "model", "f0", "f0 = abc");
    expect_bad_line("empty", smooth_case, "model", "f0", "f0 =");
    expect_bad_line("NaN", smooth_case, "model", "eps", "eps = nan");
    expect_bad_line("Inf", smooth_case, "model", "omega", "omega = inf");
    expect_bad_line("-Inf", piecewise_case, "model", "f0", "f0 = -Infinity");
    expect_bad_line("NaN in a list", smooth_case, "initial", "mean", "mean = -0.9, nan");
    expect_bad_line("Inf in a box", smooth_case, "grid", "x", "x = -inf, 0.29, 32");
    expect_bad_line("overflow", smooth_case, "model", "f1", "f1 = 1e999");
    expect_bad_line("bad time", smooth_case, "time", "dt", "dt = T/x");
    expect_bad_line("bad output", smooth_case, "time", "output", "output = 0, 5Q");
    expect_bad_at("bad flag", smooth_case, "pi", "scheme", "scheme = closure\nnormalize = maybe", 1,
                  "pi.normalize");
    /* damping that must be positive */
    expect_bad_line("zeta 0", smooth_case, "model", "zeta", "zeta = 0");
    expect_bad_line("zeta < 0", smooth_case, "model", "zeta", "zeta = -0.05");
    expect_bad_line("alpha < 0", piecewise_case, "model", "alpha", "alpha = -0.1");
    expect_bad_line("alpha 0", rattle_case, "model", "alpha", "alpha = 0");
    /* box lo >= hi, zero cells */
    expect_bad_line("lo > hi", smooth_case, "grid", "x", "x = 0.29, -1.8, 32");
    expect_bad_line("lo = hi", piecewise_case, "grid", "v", "v = 1, 1, 36");
    expect_bad_line("zero cells", smooth_case, "grid", "v", "v = -1.2, 1.4, 0");
    expect_bad_line("fraction cells", smooth_case, "grid", "v", "v = -1.2, 1.4, 3.5");
    expect_bad_line("two numbers", smooth_case, "grid", "v", "v = -1.2, 1.4");
    /* restitution outside (0, 1] */
    expect_bad_line("s = 0", rattle_case, "model", "restitution", "restitution = 0");
    expect_bad_line("s > 1", rattle_case, "model", "restitution", "restitution = 1.01");
    expect_bad_line("s < 0", rattle_case, "model", "restitution", "restitution = -0.5");
    gp_case c;
    const char *s1[] = {"model.restitution=1"}; /* 1 itself is allowed */
    CHECK(parse(rattle_case, 1, s1, &c) == GP_OK);
    gp_case_free(&c);
    /* time step <= 0 */
    expect_bad_line("dt 0", smooth_case, "time", "dt", "dt = 0");
    expect_bad_line("dt < 0", smooth_case, "time", "dt", "dt = -T/4");
    expect_bad_line("mc dt 0", smooth_case, "mc", "dt", "dt = 0");
    /* end before start */
    expect_bad_line("end < start", smooth_case, "time", "end", "end = -1");
    expect_bad_line("end = start", smooth_case, "time", "end", "end = 0");
    const char *s2[] = {"time.start=30T"};
    expect_error("start after end", smooth_case, 1, s2, "time.end", "after start");
    /* output time outside [start, end] */
    expect_bad_line("output > end", smooth_case, "time", "output", "output = 5T, 27T");
    expect_bad_line("output < start", smooth_case, "time", "output", "output = -T, 5T");
    expect_bad_line("output twice", smooth_case, "time", "output", "output = 5T, 5T");
    /* unknown model type, unknown scheme */
    expect_bad_line("type", smooth_case, "model", "type", "type = smoth");
    expect_bad_line("scheme", smooth_case, "pi", "scheme", "scheme = splin");
    /* a scheme of another model, a key of another model */
    expect_bad_line("scheme/model", smooth_case, "pi", "scheme", "scheme = degenerate");
    expect_bad_at("key/model", smooth_case, "model", "zeta", "alpha = 0.05", 0,
                  "model.alpha: does not apply to model type smooth");
    expect_bad_at("restitution/smooth", smooth_case, "model", "zeta",
                  "zeta = 0.05\nrestitution = 0.9", 1, "model.restitution: does not apply");
    /* both D and S0 in the file */
    expect_bad_at("D and S0", smooth_case, "noise", "D", "D = 0.0036\nS0 = 0.001", 1, "noise.S0");
    /* more checks: eps, omega, kappa, duty, variances, mean stiffness */
    expect_bad_line("eps", smooth_case, "model", "eps", "eps = 1");
    expect_bad_line("omega", smooth_case, "model", "omega", "omega = 0");
    expect_bad_line("kappa1", piecewise_case, "model", "kappa1", "kappa1 = -1.2");
    expect_bad_line("mean kappa", piecewise_case, "model", "kappa2", "kappa2 = 0.9");
    expect_bad_at("duty", piecewise_case, "model", "kappa2", "kappa2 = 0.8\nduty = 1", 1,
                  "model.duty");
    expect_bad_line("variance", smooth_case, "initial", "var", "var = 0.02, 0");
    expect_bad_at("points", smooth_case, "grid", "v", "v = -1.2, 1.4, 35\npoints = 0", 1,
                  "grid.points");
    expect_bad_line("points 9", smooth_case, "grid", "points", "points = 9");
    expect_bad_line("samples", smooth_case, "mc", "samples", "samples = 0");
    expect_bad_line("seed", smooth_case, "mc", "seed", "seed = -1");
    expect_bad_line("truncation", smooth_case, "pi", "truncation", "truncation = 0");
    /* syntax: a line without '=', a key outside a section, a key twice, a long line */
    l = edit(buf, sizeof buf, smooth_case, "model", "zeta", "zeta");
    snprintf(where, sizeof where, "t.ini:%d:", l);
    expect_error("syntax", buf, 0, NULL, where, "syntax error");
    expect_error("outside", "zeta = 1\n[model]\ntype = smooth\n", 0, NULL, "t.ini:1:", "zeta");
    expect_bad_at("twice", smooth_case, "model", "zeta", "zeta = 0.05\nzeta = 0.06", 1,
                  "model.zeta: given twice");
    char longline[400];
    memset(longline, 'x', sizeof longline);
    memcpy(longline, "f0 = 1", 6);
    longline[sizeof longline - 1] = '\0';
    l = edit(buf, sizeof buf, smooth_case, "model", "f0", longline);
    snprintf(where, sizeof where, "t.ini:%d:", l);
    expect_error("long line", buf, 0, NULL, where, "too long");
    /* [fit] with a0 given too, [fit] for another model, [physical] with zeta given */
    /* (smooth_case gives a0 on line 9 and zeta on line 4) */
    edit(buf, sizeof buf, smooth_case, "fit", "lo", "lo = -1.7\nhi = 0.9\ncontact = -0.9");
    expect_error("fit and a0", buf, 0, NULL, "t.ini:9: model.a0", "[fit]");
    const char *nofit[] = {"model.a0=", "model.a1=", "model.a3="};
    int lhi = edit(buf, sizeof buf, smooth_case, "fit", "lo", "lo = -1.7\nhi = -2\ncontact = -0.9");
    snprintf(where, sizeof where, "t.ini:%d: fit.hi", lhi + 1);
    expect_error("fit lo >= hi", buf, 3, nofit, where, "below");
    edit(buf, sizeof buf, smooth_case, "fit", "lo", "lo = -1.7\ncontact = -0.9");
    expect_error("fit without hi", buf, 3, nofit, "t.ini: fit.hi: missing", NULL);
    expect_bad_at("fit piecewise", piecewise_case, "fit", "lo", "lo = -1.7", 0,
                  "fit.lo: does not apply to model type piecewise");
    edit(buf, sizeof buf, smooth_case, "physical", "J1", "J1 = 1");
    expect_error("physical + zeta", buf, 0, NULL, "t.ini:4: model.zeta", "[physical]");
}

/* The canonical text, read back, is the same case. */
static void same_case(const gp_case *a, const gp_case *b) {
    CHECK(memcmp(&a->model, &b->model, sizeof a->model) == 0);
    CHECK(memcmp(&a->noise, &b->noise, sizeof a->noise) == 0);
    CHECK(memcmp(&a->initial, &b->initial, sizeof a->initial) == 0);
    CHECK(memcmp(&a->grid, &b->grid, sizeof a->grid) == 0);
    CHECK(memcmp(&a->time, &b->time, sizeof a->time) == 0);
    CHECK(memcmp(&a->pi, &b->pi, sizeof a->pi) == 0);
    CHECK(memcmp(&a->mc, &b->mc, sizeof a->mc) == 0);
    CHECK(memcmp(&a->basin, &b->basin, sizeof a->basin) == 0);
    CHECK(memcmp(&a->display, &b->display, sizeof a->display) == 0);
}

static void test_canonical_text(void) {
    const char *bases[] = {smooth_case, piecewise_case, rattle_case};
    const char *set[] = {"mc.seed=123456789012345", "time.output=T/3, 2T/3, 7T"};
    for (int i = 0; i < 3; i++) {
        gp_case a, b;
        CHECK(parse(bases[i], i == 2 ? 0 : 2, set, &a) == GP_OK);
        CHECK(parse(a.text, 0, NULL, &b) == GP_OK);
        same_case(&a, &b);
        CHECK(b.text && !strcmp(strchr(a.text, '['), strchr(b.text, '[')));
        /* sections in sorted order */
        const char *order[] = {"[basin]", "[display]", "[grid]", "[initial]", "[mc]",
                               "[model]", "[noise]", "[pi]", "[time]"};
        const char *prev = a.text;
        for (int k = 0; k < 9; k++) {
            const char *p = strstr(a.text, order[k]);
            CHECK(p != NULL && p > prev);
            if (p)
                prev = p;
        }
        gp_case_free(&a);
        gp_case_free(&b);
    }
    /* many output times: lines stay short enough for the INI reader */
    char list[4096] = "time.output=";
    for (int k = 1; k <= 100; k++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%d.123456789T/4",
                 k > 1 ? "," : "", k);
    const char *many[] = {list, "time.end=40T"};
    gp_case a, b;
    CHECK(parse(smooth_case, 2, many, &a) == GP_OK);
    CHECK(a.time.n_output == 100);
    CHECK(parse(a.text, 0, NULL, &b) == GP_OK);
    same_case(&a, &b);
    gp_case_free(&a);
    gp_case_free(&b);
}

static void test_continuation(void) {
    char buf[8192];
    edit(buf, sizeof buf, smooth_case, "time", "output", "output = 0, 5T,\n    25.25T,\n  26T");
    gp_case c;
    CHECK(parse(buf, 0, NULL, &c) == GP_OK);
    CHECK(c.time.n_output == 4);
    CHECK_CLOSE(c.time.output[3], 26 * TWO_PI / 1.1, 1e-12);
    gp_case_free(&c);
}

static void test_fit_section(void) {
    char buf[8192], buf2[8192];
    edit(buf, sizeof buf, smooth_case, "model", "a0", NULL);
    edit(buf2, sizeof buf2, buf, "model", "a1", NULL);
    edit(buf, sizeof buf, buf2, "model", "a3", NULL);
    edit(buf2, sizeof buf2, buf, "fit", "lo", "lo = -1.7\nhi = 0.9\ncontact = -0.9");
    gp_case c;
    CHECK(parse(buf2, 0, NULL, &c) == GP_OK);
    gp_fit f;
    CHECK(gp_fit_backlash(-1.7, 0.9, -0.9, 261, &f, NULL) == GP_OK);
    CHECK(c.fit.given == 1 && c.fit.points == 261); /* the source's point count by default */
    CHECK(c.model.a0 == f.a0 && c.model.a1 == f.a1 && c.model.a3 == f.a3);
    CHECK(c.fit.residual == f.residual);
    CHECK(c.fit.lo == -1.7 && c.fit.hi == 0.9 && c.fit.contact == -0.9);
    /* the canonical text records the fitted coefficients and loads without [fit] */
    gp_case d;
    CHECK(parse(c.text, 0, NULL, &d) == GP_OK);
    CHECK(d.model.a0 == f.a0 && d.model.a3 == f.a3 && d.fit.given == 0);
    gp_case_free(&d);
    gp_case_free(&c);
    const char *set[] = {"fit.points=50"};
    CHECK(parse(buf2, 1, set, &c) == GP_OK);
    CHECK(gp_fit_backlash(-1.7, 0.9, -0.9, 50, &f, NULL) == GP_OK);
    CHECK(c.fit.points == 50 && c.model.a1 == f.a1);
    gp_case_free(&c);
}

static void test_physical_section(void) {
    /* The hand-worked gear pair of test_physical.c: J1 = 1, J2 = 4, r1 = 1, r2 = 2 give
     * m = 0.5; k0 = 2 gives w0 = 2; c = 0.2 gives zeta = 0.1; T1 = 1, T2 = 2 give F = 1,
     * b = 0.5 gives f0 = 1; wm = 3 gives omega = 1.5; F1 = 0.25 gives f1 = 0.25. */
    const char *text =
        "[model]\ntype = smooth\neps = 0.065\na0 = 0.9\na1 = 1.1\na3 = -0.2\n"
        "[physical]\nJ1 = 1\nJ2 = 4\nr1 = 1\nr2 = 2\nk0 = 2\nc = 0.2\nb = 0.5\nT1 = 1\nT2 = 2\n"
        "wm = 3\nF1 = 0.25\n"
        "[noise]\nD = 0.001\n[initial]\nmean = 0, 0\nvar = 0.01, 0.01\n"
        "[grid]\nx = -2, 2, 10\nv = -2, 2, 10\n[time]\ndt = T/10\nend = 2T\n";
    gp_case c;
    CHECK(parse(text, 0, NULL, &c) == GP_OK);
    CHECK_CLOSE(c.model.zeta, 0.1, 1e-15);
    CHECK_CLOSE(c.model.f0, 1.0, 1e-15);
    CHECK_CLOSE(c.model.f1, 0.25, 1e-15);
    CHECK_CLOSE(c.model.omega, 1.5, 1e-15);
    CHECK(c.model.eps == 0.065);
    CHECK_CLOSE(c.time.dt, TWO_PI / 1.5 / 10, 1e-15); /* times use the converted omega */
    gp_case d; /* the canonical text is dimensionless and loads as the same model */
    CHECK(parse(c.text, 0, NULL, &d) == GP_OK);
    CHECK(memcmp(&c.model, &d.model, sizeof c.model) == 0);
    gp_case_free(&d);
    gp_case_free(&c);
    /* a bad physical value names its key; a missing one too */
    const char *set[] = {"physical.c=-1"};
    expect_error("physical c", text, 1, set, "--set 'physical.c=-1'", "must be positive");
    const char *set2[] = {"physical.k0="};
    expect_error("physical k0", text, 1, set2, "physical.k0", "missing");
    const char *set3[] = {"physical.k1=2"};
    expect_error("physical k1", text, 1, set3, "physical.k1", "does not apply");
}

/* [pi] steady_anderson_depth and steady_anderson_max: read, written back (round trip), depth
 * 0 the same case as steady_method = arnoldi, contradictions and bad values refused. */
static void test_steady_keys(void) {
    const char *set[] = {"pi.steady_anderson_depth=7", "pi.steady_anderson_max=55"};
    gp_case a, b;
    CHECK(parse(piecewise_case, 2, set, &a) == GP_OK);
    CHECK(a.pi.steady_anderson_depth == 7 && a.pi.steady_anderson_max == 55 &&
          !a.pi.steady_arnoldi);
    CHECK(parse(a.text, 0, NULL, &b) == GP_OK);
    same_case(&a, &b);
    gp_case_free(&a);
    gp_case_free(&b);
    const char *zero[] = {"pi.steady_anderson_depth=0"}, *arn[] = {"pi.steady_method=arnoldi"};
    CHECK(parse(piecewise_case, 1, zero, &a) == GP_OK);
    CHECK(parse(piecewise_case, 1, arn, &b) == GP_OK);
    CHECK(a.pi.steady_arnoldi == 1 && a.pi.steady_anderson_depth == 0);
    same_case(&a, &b);
    gp_case_free(&a);
    gp_case_free(&b);
    const char *deep[] = {"pi.steady_anderson_depth=101"}, *half[] = {"pi.steady_anderson_depth=2.5"};
    const char *none[] = {"pi.steady_anderson_max=0"};
    const char *both[] = {"pi.steady_method=arnoldi", "pi.steady_anderson_depth=5"};
    const char *both0[] = {"pi.steady_method=anderson", "pi.steady_anderson_depth=0"};
    const char *budget[] = {"pi.steady_method=arnoldi", "pi.steady_anderson_max=9"};
    expect_error("depth 101", piecewise_case, 1, deep, "pi.steady_anderson_depth", "[0, 100]");
    expect_error("depth 2.5", piecewise_case, 1, half, "pi.steady_anderson_depth", "whole");
    expect_error("max 0", piecewise_case, 1, none, "pi.steady_anderson_max", "range");
    expect_error("arnoldi + depth", piecewise_case, 2, both, "steady_anderson_depth", "arnoldi");
    expect_error("anderson + depth 0", piecewise_case, 2, both0, "steady_anderson_depth",
                 "anderson");
    expect_error("arnoldi + max", piecewise_case, 2, budget, "steady_anderson_max", "Arnoldi");
}

/* pi.spline.wall_rest: mean (default) or point, kept by the canonical text; others refused */
static void test_wall_rest_key(void) {
    const char *point[] = {"pi.spline.wall_rest=point"}, *mean[] = {"pi.spline.wall_rest=MEAN"};
    gp_case a, b;
    CHECK(parse(piecewise_case, 0, NULL, &a) == GP_OK);
    CHECK(a.pi.spline_wall_rest_point == 0);
    gp_case_free(&a);
    CHECK(parse(piecewise_case, 1, mean, &a) == GP_OK);
    CHECK(a.pi.spline_wall_rest_point == 0);
    gp_case_free(&a);
    CHECK(parse(piecewise_case, 1, point, &a) == GP_OK);
    CHECK(a.pi.spline_wall_rest_point == 1);
    CHECK(parse(a.text, 0, NULL, &b) == GP_OK);
    CHECK(b.pi.spline_wall_rest_point == 1);
    same_case(&a, &b);
    gp_case_free(&a);
    gp_case_free(&b);
    const char *bad[] = {"pi.spline.wall_rest=median"};
    expect_error("wall_rest median", piecewise_case, 1, bad, "pi.spline.wall_rest", "mean or point");
}

int main(void) {
    test_wall_rest_key();
    test_steady_keys();
    test_parse_time();
    test_scheme_names();
    test_values_and_defaults();
    test_case_insensitive();
    test_overrides();
    test_bad_input();
    test_canonical_text();
    test_continuation();
    test_fit_section();
    test_physical_section();
    return gp_test_finish("test_case");
}
