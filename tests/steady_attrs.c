/* Helper of tests/cli_steady_resume.sh (built by it, not a test itself): prints the
 * attributes of a gearpi result that describe a --steady start, one "name value" line each
 * (doubles with 17 significant digits, integers as they are): on the root group those whose
 * names begin with "steady", on /first_passage "quasi_stationary" and "qs_*" (docs/FORMAT.md).
 * Usage: steady_attrs RESULT.h5. Exit status 1 if the file cannot be read. HDF5 C API 1.10. */
#include <hdf5.h>
#include <stdio.h>
#include <string.h>

static herr_t show(hid_t loc, const char *name, const H5A_info_t *info, void *prefixes) {
    (void)info;
    const char *const *p = prefixes;
    int wanted = 0;
    for (int i = 0; p[i]; i++)
        wanted |= strncmp(name, p[i], strlen(p[i])) == 0;
    if (!wanted)
        return 0;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        return -1;
    hid_t t = H5Aget_type(a);
    herr_t st = -1;
    if (H5Tget_class(t) == H5T_FLOAT) {
        double v;
        st = H5Aread(a, H5T_NATIVE_DOUBLE, &v);
        if (st >= 0)
            printf("%s %.17g\n", name, v);
    } else if (H5Tget_class(t) == H5T_INTEGER) {
        long long v;
        st = H5Aread(a, H5T_NATIVE_LLONG, &v);
        if (st >= 0)
            printf("%s %lld\n", name, v);
    } else {
        printf("%s (not a number)\n", name);
        st = 0;
    }
    H5Tclose(t);
    H5Aclose(a);
    return st < 0 ? -1 : 0;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: steady_attrs RESULT.h5\n");
        return 2;
    }
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(argv[1], H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) {
        fprintf(stderr, "steady_attrs: cannot open %s\n", argv[1]);
        return 1;
    }
    const char *root[] = {"steady", NULL}, *fp[] = {"quasi_stationary", "qs_", NULL};
    int bad = H5Aiterate2(f, H5_INDEX_NAME, H5_ITER_INC, NULL, show, (void *)root) < 0;
    if (!bad && H5Lexists(f, "first_passage", H5P_DEFAULT) > 0) {
        hid_t g = H5Gopen2(f, "first_passage", H5P_DEFAULT);
        bad = g < 0 || H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_INC, NULL, show, (void *)fp) < 0;
        if (g >= 0)
            H5Gclose(g);
    }
    H5Fclose(f);
    return bad;
}
