/* gearpi case: the case keys from the key table (gp_case_keys, case.h) with their type,
 * default, range, models and help, as text or as the Markdown reference of
 * docs/CASEFILE.md; or the canonical text of a case after its overrides. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/commands.h"
#include "gearpi/case.h"

#define CMD "case"

static void usage(FILE *out) {
    fprintf(out,
            "usage: gearpi case --keys [--markdown]\n"
            "       gearpi case CASE [--set SECTION.KEY=VALUE]...\n"
            "\n"
            "--keys lists every case key: section.key, its type, its default (the library's),\n"
            "its range or choices, the models it applies to and one line of help. With\n"
            "--markdown, one table per section: the key reference of docs/CASEFILE.md.\n"
            "\n"
            "With a CASE, reads it, applies the overrides, checks everything and prints the\n"
            "canonical case text (as gearpi convert): every key with its effective value.\n"
            "\n"
            "options:\n"
            "      --keys         list the keys\n"
            "      --markdown     with --keys: Markdown tables\n"
            "      --set S.K=V    override a case key (repeatable)\n"
            "  -h, --help         this text\n");
}

/* name i of a choice row (its list or its registry) into buf; NULL past the end */
static const char *choice_at(const gp_case_key *k, int i, char *buf, size_t n) {
    if (k->registry)
        return k->registry(i);
    const char *p = k->choices;
    for (int j = 0; p && j < i; j++)
        if ((p = strchr(p, '|')) != NULL)
            p++;
    if (!p || !*p)
        return NULL;
    snprintf(buf, n, "%.*s", (int)strcspn(p, "|"), p);
    return buf;
}

static void shortest(double x, char *buf, size_t n) {
    for (int digits = 6; digits <= 17; digits++) {
        snprintf(buf, n, "%.*g", digits, x);
        double y;
        if (sscanf(buf, "%lf", &y) == 1 && y == x)
            return;
    }
}

static void default_text(const gp_case_key *k, char *buf, size_t n) {
    char name[64];
    if (k->flags & GP_CASE_KEY_REQUIRED)
        snprintf(buf, n, "required");
    else if (k->def)
        snprintf(buf, n, "%s", k->def);
    else if (k->type == GP_CASE_KEY_FLAG)
        snprintf(buf, n, "%s", k->def_value != 0 ? "on" : "off");
    else if (k->type == GP_CASE_KEY_CHOICE) {
        const char *c = choice_at(k, (int)k->def_value, name, sizeof name);
        snprintf(buf, n, "%s", c ? c : "");
    } else
        shortest(k->def_value, buf, n);
}

static void range_text(const gp_case_key *k, char *buf, size_t n) {
    buf[0] = '\0';
    if (k->type == GP_CASE_KEY_CHOICE) {
        char name[64];
        const char *c;
        for (int i = 0; (c = choice_at(k, i, name, sizeof name)) != NULL; i++)
            snprintf(buf + strlen(buf), n - strlen(buf), "%s%s", i ? " | " : "", c);
        return;
    }
    snprintf(buf, n, "%s", k->range ? k->range : "");
}

static void models_text(const gp_case_key *k, char *buf, size_t n) {
    buf[0] = '\0';
    const unsigned models = gp_case_key_models(k);
    const int count = gp_model_count() < 32 ? gp_model_count() : 32;
    const unsigned every = count == 32 ? 0xffffffffu : (1u << count) - 1u;
    if ((models & every) == every) {
        snprintf(buf, n, "all");
        return;
    }
    for (int t = 0; t < count; t++)
        if (models & (1u << t))
            snprintf(buf + strlen(buf), n - strlen(buf), "%s%s", buf[0] ? ", " : "",
                     gp_model_type_name((gp_model_type)t));
}

/* Markdown: '|' in a cell is escaped */
static void cell(FILE *out, const char *s) {
    fputs(" ", out);
    for (; *s; s++) {
        if (*s == '|')
            fputc('\\', out);
        fputc(*s, out);
    }
    fputs(" |", out);
}

#define MAX_ROWS 512

/* The rows of the reference: the table's, with the models' own [model] keys (each key
 * once, sorted) around model.type. */
static int reference_rows(const gp_case_key **rows) {
    int n, m = 0;
    const gp_case_key *keys = gp_case_keys(&n);
    for (int i = 0; i < n && m < MAX_ROWS; i++) {
        if (strcmp(keys[i].section, "model") || strcmp(keys[i].key, "type")) {
            rows[m++] = &keys[i];
            continue;
        }
        const int first = m;
        rows[m++] = &keys[i];
        for (int t = 0; t < gp_model_count(); t++) {
            const gp_model_info *info = gp_model_info_at(t);
            for (int j = 0; j < info->n_keys && m < MAX_ROWS; j++) {
                int seen = 0;
                for (int q = first; q < m && !seen; q++)
                    seen = !strcmp(rows[q]->key, info->keys[j].key);
                if (!seen)
                    rows[m++] = &info->keys[j];
            }
        }
        for (int a = first + 1; a < m; a++) /* insertion sort by key */
            for (int q = a; q > first && strcmp(rows[q - 1]->key, rows[q]->key) > 0; q--) {
                const gp_case_key *t = rows[q];
                rows[q] = rows[q - 1];
                rows[q - 1] = t;
            }
    }
    return m;
}

static int print_keys(int markdown) {
    static const gp_case_key *keys[MAX_ROWS];
    const int n = reference_rows(keys);
    char def[128], range[256], models[64];
    for (int i = 0; i < n; i++) {
        const gp_case_key *k = keys[i];
        default_text(k, def, sizeof def);
        range_text(k, range, sizeof range);
        models_text(k, models, sizeof models);
        const char *type = gp_case_key_type_name(k->type);
        if (!markdown) {
            printf("%s.%s\n    %s; default %s%s%s; models: %s\n    %s\n", k->section, k->key,
                   type, def, range[0] ? "; " : "", range, models, k->help);
            continue;
        }
        if (i == 0 || strcmp(k->section, keys[i - 1]->section)) {
            printf("%s### [%s]\n\n", i ? "\n" : "", k->section);
            printf("| key | type | default | range | models | meaning |\n"
                   "|---|---|---|---|---|---|\n");
        }
        printf("| `%s` |", k->key);
        cell(stdout, type);
        cell(stdout, def);
        cell(stdout, range);
        cell(stdout, models);
        cell(stdout, k->help);
        printf("\n");
    }
    return fflush(stdout) != 0;
}

int gp_cmd_case(int argc, char **argv) {
    static const struct option longopts[] = {{"keys", no_argument, NULL, 'k'},
                                             {"markdown", no_argument, NULL, 'm'},
                                             {"set", required_argument, NULL, 's'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    gp_cli_sets sets = {0};
    int keys = 0, markdown = 0, opt, status;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        switch (opt) {
        case 'k':
            keys = 1;
            break;
        case 'm':
            markdown = 1;
            break;
        default:
            if (gp_cli_set_or_exit(opt, 's', optarg, &sets, usage, &status))
                return status;
        }
    }
    if (keys) {
        if (argc - optind != 0 || sets.n)
            return gp_cli_operands(CMD, argc - optind + sets.n, 0,
                                   "no case and no --set with --keys", usage);
        return print_keys(markdown);
    }
    if (markdown) {
        fprintf(stderr, "gearpi %s: --markdown goes with --keys\n", CMD);
        usage(stderr);
        return 2;
    }
    int rc = gp_cli_operands(CMD, argc - optind, 1, "one case file (or --keys)", usage);
    if (rc)
        return rc;
    gp_case c;
    if (gp_cli_load_case(CMD, argv[optind], &sets, &c))
        return 1;
    fputs(c.text, stdout);
    rc = fflush(stdout) != 0;
    gp_case_free(&c);
    return rc;
}
