/* Helpers shared by the HDF5 writer and reader (see h5_impl.h). HDF5 C API 1.10:
 * H5Eget_auto2 / H5Eset_auto2, H5Ewalk2, H5Pset_fclose_degree. */
#include "io/h5_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <unistd.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const gp_h5_moment_columns[GP_H5_MOMENT_COLUMNS] = {
    "t", "mass", "mean_x", "mean_v", "var_x", "cov_xv", "var_v",
    "back_contact", "separated", "drive_contact"};

void gp_h5_quiet_begin(gp_h5_quiet *q) {
    q->func = NULL;
    q->data = NULL;
    H5Eget_auto2(H5E_DEFAULT, &q->func, &q->data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

void gp_h5_quiet_end(const gp_h5_quiet *q) { H5Eset_auto2(H5E_DEFAULT, q->func, q->data); }

typedef struct first_message {
    char *buf;
    size_t n;
} first_message;

static herr_t keep_first(unsigned n, const H5E_error2_t *e, void *data) {
    first_message *m = data;
    if (n == 0 && e->desc && e->desc[0])
        snprintf(m->buf, m->n, "%s", e->desc);
    return 0;
}

void gp_h5_take_message(char *buf, size_t n) {
    if (n == 0)
        return;
    buf[0] = '\0';
    first_message m = {buf, n};
    /* Walking upward starts with the most specific error, where it was detected. */
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_first, &m);
    H5Eclear2(H5E_DEFAULT);
}

hid_t gp_h5_file_access(void) {
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl < 0)
        return -1;
    if (H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) < 0) {
        H5Pclose(fapl);
        return -1;
    }
    return fapl;
}

int gp_h5_write_file(const char *path, const unsigned char *data, size_t n, int replace) {
    int fd = open(path, O_WRONLY | O_CREAT | (replace ? O_TRUNC : O_EXCL), 0666);
    if (fd < 0)
        return errno;
    int e = 0;
    while (n > 0 && !e) {
        ssize_t k = write(fd, data, n);
        if (k < 0 && errno != EINTR)
            e = errno;
        else if (k > 0) {
            data += k;
            n -= (size_t)k;
        }
    }
    if (!e && fsync(fd) < 0)
        e = errno;
    if (close(fd) < 0 && !e)
        e = errno;
    if (e)
        unlink(path);
    return e;
}

herr_t gp_h5_put_attr(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                      const hsize_t *dims, const void *value) {
    hid_t sp = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, NULL);
    hid_t a = sp < 0 ? -1 : H5Acreate2(loc, name, ftype, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = a < 0 ? -1 : H5Awrite(a, mtype, value);
    if (a >= 0 && H5Aclose(a) < 0)
        st = -1;
    if (sp >= 0)
        H5Sclose(sp);
    return st;
}

void gp_h5_fail(gp_h5_reader *rd, gp_status st, const char *fmt, ...) {
    if (rd->failed)
        return;
    char what[600], h5[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    gp_h5_take_message(h5, sizeof h5);
    rd->status = gp_error_set(rd->err, st, "cannot read %s'%s': %s%s%s%s", rd->what, rd->path, what,
                              h5[0] ? " (HDF5: " : "", h5, h5[0] ? ")" : "");
    rd->failed = 1;
}

gp_status gp_h5_read_file(const char *path, const char *what,
                          void (*read)(gp_h5_reader *rd, hid_t file, void *ctx), void *ctx,
                          size_t size, void (*release)(void *ctx), gp_error *err) {
    memset(ctx, 0, size);
    if (access(path, R_OK) != 0)
        return gp_error_set(err, GP_ERR_IO, "cannot read %s'%s': %s", what, path, strerror(errno));
    gp_h5_reader rd = {path, what, err, 0, GP_OK};
    gp_h5_quiet quiet;
    gp_h5_quiet_begin(&quiet);
    if (H5Fis_hdf5(path) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        gp_h5_fail(&rd, GP_ERR_IO, "not an HDF5 file");
    }
    hid_t fapl = rd.failed ? -1 : gp_h5_file_access();
    hid_t file = fapl < 0 ? -1 : H5Fopen(path, H5F_ACC_RDONLY, fapl);
    if (!rd.failed && file < 0)
        gp_h5_fail(&rd, GP_ERR_IO, "cannot open the file");
    if (file >= 0) {
        read(&rd, file, ctx);
        if (H5Fclose(file) < 0)
            gp_h5_fail(&rd, GP_ERR_IO, "closing the file");
    }
    if (fapl >= 0)
        H5Pclose(fapl);
    gp_h5_quiet_end(&quiet);
    if (rd.failed)
        release(ctx);
    return rd.failed ? rd.status : GP_OK;
}

char *gp_h5_read_fixed_string(hid_t a, hid_t d, hid_t mt, size_t size, int *nomem) {
    char *s = calloc(size + 1, 1);
    *nomem = !s;
    herr_t st = (mt < 0 || !s) ? -1 : H5Tset_size(mt, size + 1);
    if (st >= 0)
        st = H5Tset_strpad(mt, H5T_STR_NULLTERM);
    if (st >= 0)
        st = a >= 0 ? H5Aread(a, mt, s) : H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, s);
    if (st < 0) {
        free(s);
        s = NULL;
    }
    return s;
}

hid_t gp_h5_open_group(gp_h5_reader *rd, hid_t loc, const char *name, const char *shown) {
    if (rd->failed)
        return -1;
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) {
        gp_h5_fail(rd, GP_ERR_IO, "group %s is missing", shown);
        return -1;
    }
    hid_t g = H5Gopen2(loc, name, H5P_DEFAULT);
    if (g < 0)
        gp_h5_fail(rd, GP_ERR_IO, "cannot open group %s", shown);
    return g;
}

/* The close of each kind of id gp_h5_close_ids takes. */
static const struct {
    H5I_type_t kind;
    herr_t (*close)(hid_t);
} closers[] = {{H5I_DATATYPE, H5Tclose}, {H5I_DATASPACE, H5Sclose}, {H5I_DATASET, H5Dclose},
               {H5I_ATTR, H5Aclose},     {H5I_GROUP, H5Gclose},     {H5I_GENPROP_LST, H5Pclose}};

void gp_h5_close_ids(const hid_t *ids, int n) {
    for (int i = 0; i < n; i++) {
        H5I_type_t kind = ids[i] < 0 ? H5I_BADID : H5Iget_type(ids[i]);
        for (size_t k = 0; k < sizeof closers / sizeof closers[0]; k++)
            if (closers[k].kind == kind)
                closers[k].close(ids[i]);
    }
}

hid_t gp_h5_string_type(size_t size, H5T_cset_t cset) {
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t >= 0 && (H5Tset_size(t, size) < 0 || H5Tset_strpad(t, H5T_STR_NULLTERM) < 0 ||
                   (cset != H5T_CSET_ASCII && H5Tset_cset(t, cset) < 0))) {
        H5Tclose(t);
        t = -1;
    }
    return t;
}

herr_t gp_h5_put_dset(hid_t loc, const char *name, hid_t ftype, hid_t mtype, int rank,
                      const hsize_t *dims, hid_t dcpl, const void *data) {
    hsize_t count = 1;
    for (int i = 0; i < rank; i++)
        count *= dims[i];
    hid_t sp = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, NULL);
    hid_t d = sp < 0 ? -1 : H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    herr_t st = d < 0 ? -1 : 0;
    if (st == 0 && count > 0)
        st = H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    if (d >= 0 && H5Dclose(d) < 0)
        st = -1;
    if (sp >= 0)
        H5Sclose(sp);
    return st;
}

char *gp_h5_pack_strings(const char *const *s, size_t n, size_t *size) {
    *size = 1;
    for (size_t i = 0; i < n; i++)
        if (strlen(s[i]) + 1 > *size)
            *size = strlen(s[i]) + 1;
    char *buf = calloc(n, *size);
    for (size_t i = 0; buf && i < n; i++)
        memcpy(buf + i * *size, s[i], strlen(s[i]));
    return buf;
}

hid_t gp_h5_create_image(const char *name) {
    hid_t fapl = gp_h5_file_access();
    if (fapl >= 0 && H5Pset_fapl_core(fapl, (size_t)1 << 20, 0) < 0) {
        H5Pclose(fapl);
        fapl = -1;
    }
    hid_t file = fapl < 0 ? -1 : H5Fcreate(name, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (fapl >= 0)
        H5Pclose(fapl);
    return file;
}

char *gp_h5_temp_name(const char *path) {
    size_t len = strlen(path) + 32;
    char *tmp = malloc(len);
    if (tmp)
        snprintf(tmp, len, "%s.tmp.%ld", path, (long)getpid());
    return tmp;
}

gp_status gp_h5_put_image(const char *path, const char *tmp, const char *what,
                          const unsigned char *image, size_t size, gp_error *err) {
    int e = gp_h5_write_file(tmp, image, size, 0);
    if (e)
        return gp_error_set(err, GP_ERR_IO, "cannot write %s'%s': writing '%s': %s", what, path,
                            tmp, strerror(e));
    if (rename(tmp, path) < 0) {
        gp_status st =
            gp_error_set(err, GP_ERR_IO, "cannot write %s'%s': renaming '%s' onto it: %s", what,
                         path, tmp, strerror(errno));
        unlink(tmp);
        return st;
    }
    return GP_OK;
}
