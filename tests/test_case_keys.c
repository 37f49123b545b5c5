/* Tests of the key table (gp_case_keys, case.h): every row is well formed (a unique
 * section.key, found by gp_case_key_find; a default inside its own range; a known type),
 * the defaults a case gets are the library's own defaults (gp_mc_opts_default,
 * gp_basin_opts_default, gp_steady_opts_default, gp_pi_opts_default), and the reader
 * follows the rows: every key of the table that applies to a model is accepted, a key
 * outside its range is refused with the row's message. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "gearpi/case_file.h"
#include "gearpi/det.h"
#include "gearpi/mc.h"
#include "gearpi/pi.h"
#include "gearpi/steady.h"
#include "testutil.h"

static const char *piecewise_case = "[model]\n"
                                    "type = piecewise\n"
                                    "alpha = 0.1\n"
                                    "f0 = 0.4\n"
                                    "f1 = 0.1\n"
                                    "omega = 0.85\n"
                                    "kappa1 = 1.2\n"
                                    "kappa2 = 0.8\n"
                                    "[noise]\n"
                                    "D = 0.005\n"
                                    "[initial]\n"
                                    "mean = 1.1, 0\n"
                                    "var = 0.04, 0.04\n"
                                    "[grid]\n"
                                    "x = -1.8, 3.2, 50\n"
                                    "v = -1.5, 1.5, 36\n"
                                    "[time]\n"
                                    "dt = T/12\n"
                                    "end = 2T\n";

static void rows_well_formed(void) {
    int n = 0;
    const gp_case_key *k = gp_case_keys(&n);
    CHECK(n > 50);
    for (int i = 0; i < n; i++) {
        CHECK(k[i].section && k[i].key && k[i].help && k[i].help[0]);
        CHECK(gp_case_key_type_name(k[i].type) != NULL);
        CHECK(gp_case_key_find(k[i].section, k[i].key) == &k[i]); /* unique */
        CHECK(k[i].models != 0);
        if (k[i].type == GP_CASE_KEY_CHOICE)
            CHECK(k[i].choices || k[i].registry);
        /* a plain default lies inside the row's range */
        if (!(k[i].flags & GP_CASE_KEY_REQUIRED) && !k[i].def && k[i].lo < k[i].hi) {
            double d = k[i].def_value;
            int lo_ok = (k[i].flags & GP_CASE_KEY_LO_OPEN) ? d > k[i].lo : d >= k[i].lo;
            int hi_ok = (k[i].flags & GP_CASE_KEY_HI_OPEN) ? d < k[i].hi : d <= k[i].hi;
            if (!(lo_ok && hi_ok))
                fprintf(stderr, "%s.%s: default %g outside its range\n", k[i].section,
                        k[i].key, d);
            CHECK(lo_ok && hi_ok);
        }
    }
    CHECK(gp_case_key_find("PI", "Truncation") == gp_case_key_find("pi", "truncation"));
    CHECK(gp_case_key_find("pi", "no_such_key") == NULL);
    CHECK(gp_case_section_known("basin") && !gp_case_section_known("sweep"));
}

/* The defaults of a case are the library's. */
static void library_defaults(void) {
    gp_case c;
    gp_error err;
    gp_error_clear(&err);
    gp_status st = gp_case_parse(piecewise_case, "defaults.ini", 0, NULL, &c, &err);
    CHECK(st == GP_OK);
    if (st != GP_OK) {
        fprintf(stderr, "%s\n", err.message);
        return;
    }
    gp_mc_opts mo;
    gp_mc_opts_default(&mo);
    CHECK(c.mc.samples == mo.samples);
    CHECK(c.mc.seed == mo.seed);
    CHECK(c.mc.rate_window == 0); /* 0: the library's window (T/100) */
    CHECK(mo.rate_window == 0);
    const double T = gp_model_period(&c.model);
    CHECK(c.mc.dt == T / GP_MC_STEPS_PER_PERIOD_DEFAULT);
    gp_basin_opts bo;
    gp_basin_opts_default(&bo);
    CHECK(c.basin.nx == bo.nx && c.basin.nv == bo.nv);
    CHECK(c.basin.max_periods == bo.max_periods);
    CHECK(c.basin.tol == bo.tol);
    gp_pi_opts po;
    gp_pi_opts_default(&po);
    CHECK(c.pi.truncation == po.truncation);
    CHECK(c.pi.mass_warning == po.mass_warning);
    CHECK(c.pi.renormalize == po.renormalize);
    CHECK(!strcmp(c.pi.scheme, gp_pi_scheme_at(0)->name));
    /* the steady keys stay 0 (the solver's defaults), which the reference shows */
    gp_steady_opts so;
    gp_steady_opts_default(&so);
    CHECK(c.pi.steady_tol == 0 && c.pi.steady_anderson_depth == 0);
    double shown = 0;
    sscanf(gp_case_key_find("pi", "steady_tol")->def, "%lf", &shown);
    CHECK(shown == so.tol);
    sscanf(gp_case_key_find("pi", "steady_anderson_depth")->def, "%lf", &shown);
    CHECK(shown == so.anderson_depth);
    sscanf(gp_case_key_find("pi", "steady_anderson_max")->def, "%lf", &shown);
    CHECK(shown == so.anderson_max);
    sscanf(gp_case_key_find("pi", "steady_gap_min")->def, "%lf", &shown);
    CHECK(shown == so.gap_min);
    gp_case_free(&c);
}

/* Every row of a plain type that applies to the piecewise model is accepted by the reader
 * at its default, and a count above its range is refused naming the key. */
static void reader_follows_rows(void) {
    int n = 0;
    const gp_case_key *k = gp_case_keys(&n);
    int tried = 0;
    for (int i = 0; i < n; i++) {
        if (!(k[i].models & (1u << GP_MODEL_PIECEWISE)) || (k[i].flags & GP_CASE_KEY_CUSTOM) ||
            !strcmp(k[i].section, "model") || !strcmp(k[i].section, "physical"))
            continue;
        char set[160];
        if (k[i].type == GP_CASE_KEY_COUNT && k[i].lo < k[i].hi) {
            snprintf(set, sizeof set, "%s.%s=%.0f", k[i].section, k[i].key, k[i].hi + 1);
            const char *sets[] = {set};
            gp_case c;
            gp_error err;
            gp_error_clear(&err);
            CHECK(gp_case_parse(piecewise_case, "rows.ini", 1, sets, &c, &err) == GP_ERR_CASE);
            char want[128];
            snprintf(want, sizeof want, "%s.%s: ", k[i].section, k[i].key);
            CHECK(strstr(err.message, want) && strstr(err.message, "out of range"));
            snprintf(set, sizeof set, "%s.%s=%.0f", k[i].section, k[i].key,
                     k[i].def_value ? k[i].def_value : k[i].hi);
            gp_error_clear(&err);
            gp_status st = gp_case_parse(piecewise_case, "rows.ini", 1, sets, &c, &err);
            if (st != GP_OK)
                fprintf(stderr, "%s: %s\n", set, err.message);
            CHECK(st == GP_OK);
            if (st == GP_OK)
                gp_case_free(&c);
            tried++;
        }
    }
    CHECK(tried >= 8);
    /* a number range: the row's message */
    const char *sets[] = {"pi.truncation=-1"};
    gp_case c;
    gp_error err;
    gp_error_clear(&err);
    CHECK(gp_case_parse(piecewise_case, "rows.ini", 1, sets, &c, &err) == GP_ERR_CASE);
    CHECK(strstr(err.message, gp_case_key_find("pi", "truncation")->out_of_range) != NULL);
}

int main(void) {
    rows_well_formed();
    library_defaults();
    reader_follows_rows();
    return gp_test_finish("test_case_keys");
}
